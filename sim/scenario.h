#pragma once

#include <cstdint>
#include <string>

#include "sim/epuck.h"

namespace swarmgrid::sim {

// The reactive controller: reading I = i drives the wheels with (vl_i, vr_i), normalised to
// [-1, 1]. Defaults are the paper's best controller (-0.7, -1.0, 1.0, -1.0, -0.7, -1.0).
struct Controller {
  double vl0 = -0.7, vr0 = -1.0;
  double vl1 = 1.0, vr1 = -1.0;
  double vl2 = -0.7, vr2 = -1.0;

  double left(int reading) const { return reading == 0 ? vl0 : reading == 1 ? vl1 : vl2; }
  double right(int reading) const { return reading == 0 ? vr0 : reading == 1 ? vr1 : vr2; }
  friend bool operator==(const Controller&, const Controller&) = default;
};

// Everything that defines a world except the seed. Defaults are the paper's grid-search
// scenario: 3 groups x 25 e-pucks in a 450 cm square arena for 2400 s, no bollards.
struct Scenario {
  int groups = 3;
  int robots_per_group = 25;
  double arena = 450.0;      // side of the square arena, cm
  double duration = 2400.0;  // simulated seconds; a whole number of control periods
  bool bollards = false;     // one fixed disc per group on a circle about the centre
  double bollard_radius = epuck::kRadius;
  double bollard_circle = 0.4;  // radius of the bollards' circle as a fraction of the side
  double motor_noise = 0.05;    // wheel speed factor uniform in [1 - noise, 1 + noise)
  double footprint = 1.0;       // camera pixel half-width in units of Δ; 0 = an ideal ray
  Controller controller;

  int robots() const { return groups * robots_per_group; }
  // Control steps T = duration / 0.1, rounded to the nearest whole step.
  int64_t steps() const;
  friend bool operator==(const Scenario&, const Scenario&) = default;
};

// Empty when the scenario can be simulated, otherwise one sentence naming the bad field.
std::string validate(const Scenario& scenario);

}  // namespace swarmgrid::sim
