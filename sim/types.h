#pragma once

#include <cstdint>

// Plain data shared by the parts of the simulator (contacts, sensor, world), in a header of
// its own so that no sim header needs another's.
namespace swarmgrid::sim {

// A fixed disc (bollard) or a robot seen by the sensor.
struct Disc {
  double x = 0, y = 0, radius = 0;
  int group = 0;
};

// How often the fast paths took their slow branches; tests use them to prove a path ran.
struct Counters {
  uint64_t pair_list_rebuilds = 0;
  uint64_t contact_fallbacks = 0;  // sub-steps redone all-pairs: a bound let an unlisted pair touch
  uint64_t pair_list_overflows = 0;
  uint64_t sensor_exact_tests = 0;  // discs that passed the angular prefilter
};

}  // namespace swarmgrid::sim
