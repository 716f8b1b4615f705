#pragma once

#include <cstdint>

#include "numeric/rng.h"

// A job's random streams: the project's generator (numeric/rng.h) seeded from (seed, stream),
// so that, e.g., drawing more motor noise never shifts the initial placement.
namespace swarmgrid::sim {

enum class Stream : uint64_t { placement = 1, motor_noise = 2 };

class Rng : public numeric::Rng {
 public:
  Rng(uint64_t seed, Stream stream)
      : numeric::Rng(seed ^ (static_cast<uint64_t>(stream) * 0xD1B54A32D192ED03ull)) {}
};

}  // namespace swarmgrid::sim
