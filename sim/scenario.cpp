#include "sim/scenario.h"

#include <charconv>
#include <cmath>
#include <string>

namespace swarmgrid::sim {

int64_t Scenario::steps() const {
  return static_cast<int64_t>(std::llround(duration / epuck::kControlPeriod));
}

namespace {

// Shortest text that reads back as the same double, so a message shows the value as given.
std::string number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

}  // namespace

std::string validate(const Scenario& sc) {
  if (sc.groups < 1 || sc.groups > 100)
    return "groups must be a whole number from 1 to 100, not " + std::to_string(sc.groups) + ".";
  if (sc.robots_per_group < 1 || sc.robots_per_group > 100000)
    return "robots_per_group must be a whole number from 1 to 100000, not " +
           std::to_string(sc.robots_per_group) + ".";
  if (!std::isfinite(sc.arena) || sc.arena <= 2 * epuck::kRadius || sc.arena > 1e6)
    return "arena must be a side in cm larger than one robot diameter (7.4) and at most 1e6, not " +
           number(sc.arena) + ".";
  if (!std::isfinite(sc.duration) || sc.duration <= 0 || sc.duration > 1e7)
    return "duration must be a positive number of seconds of at most 1e7, not " +
           number(sc.duration) + ".";
  if (std::fabs(sc.duration / epuck::kControlPeriod - static_cast<double>(sc.steps())) > 1e-6)
    return "duration must be a whole number of 0.1 s control periods, not " + number(sc.duration) +
           ".";
  // The bollards' size and place must fit the arena only when there are bollards: without
  // them the two values are never read, and a small arena is fine.
  if (sc.bollards && (!std::isfinite(sc.bollard_radius) || sc.bollard_radius <= 0 ||
                      sc.bollard_radius > sc.arena / 4))
    return "bollard_radius must be positive and at most a quarter of the arena side, not " +
           number(sc.bollard_radius) + ".";
  if (sc.bollards && (!std::isfinite(sc.bollard_circle) || sc.bollard_circle < 0 ||
                      sc.bollard_circle * sc.arena + sc.bollard_radius > sc.arena / 2))
    return "bollard_circle must be a fraction of the arena side from 0 to (0.5 - "
           "bollard_radius / arena), so that the bollards lie inside the arena, not " +
           number(sc.bollard_circle) + ".";
  if (!std::isfinite(sc.motor_noise) || sc.motor_noise < 0 || sc.motor_noise >= 1)
    return "motor_noise must be in [0, 1), not " + number(sc.motor_noise) + ".";
  if (!std::isfinite(sc.footprint) || sc.footprint < 0 || sc.footprint > 10)
    return "footprint must be from 0 (an ideal ray) to 10 pixel pitches, not " +
           number(sc.footprint) + ".";
  const double wheels[6] = {sc.controller.vl0, sc.controller.vr0, sc.controller.vl1,
                            sc.controller.vr1, sc.controller.vl2, sc.controller.vr2};
  const char* names[6] = {"vl0", "vr0", "vl1", "vr1", "vl2", "vr2"};
  for (int k = 0; k < 6; ++k) {
    if (!(wheels[k] >= -1.0 && wheels[k] <= 1.0))
      return std::string("controller.") + names[k] + " must be in [-1, 1], not " +
             number(wheels[k]) + ".";
  }
  return {};
}

}  // namespace swarmgrid::sim
