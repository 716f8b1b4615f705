// Motor noise (docs/design.md, "Noise"): each control period each wheel's speed (command × 12.8) is
// multiplied by an independent factor uniform in [0.95, 1.05), then clamped to ±12.8; drawn left
// then right, robots in index order, from the job's motor-noise stream, and held for the period's
// sub-steps.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/rng.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;

// Commands chosen so that no factor in [0.95, 1.05) can reach the clamp (|c| ≤ 0.8 < 1/1.05).
sim::Controller mixed_controller() {
  sim::Controller c;
  c.vl0 = 0.5, c.vr0 = -0.3, c.vl1 = 0.8, c.vr1 = -0.6, c.vl2 = -0.4, c.vr2 = 0.7;
  return c;
}

TEST(Noise, FactorsAreUniformInRangeWithMeanOne) {
  sim::Scenario s;  // default noise 0.05
  s.groups = 3, s.robots_per_group = 20, s.arena = 300, s.controller = mixed_controller();
  sim::World w(s, 7);
  std::vector<double> f;
  for (int step = 0; step < 2000; ++step) {
    w.step();
    for (int i = 0; i < w.robots(); ++i) {
      const int r = w.readings()[i];
      f.push_back(w.wheel_left()[i] / (12.8 * s.controller.left(r)));
      f.push_back(w.wheel_right()[i] / (12.8 * s.controller.right(r)));
    }
  }
  // 240,000 factors: mean 1 with standard error 0.1/sqrt(12·240000) = 5.9e-5 (tolerance 5e-4);
  // variance 0.1²/12 = 8.333e-4 (tolerance 5 %).
  double sum = 0, sum2 = 0, lo = 2, hi = 0, corr = 0;
  for (size_t k = 0; k < f.size(); ++k) {
    sum += f[k], sum2 += f[k] * f[k];
    lo = std::min(lo, f[k]), hi = std::max(hi, f[k]);
    if (k % 2 == 1) corr += (f[k - 1] - 1) * (f[k] - 1);  // left·right of one robot
  }
  const double n = static_cast<double>(f.size());
  const double mean = sum / n, var = sum2 / n - mean * mean;
  corr = corr / (n / 2) / var;
  std::printf(
      "[measured] %zu factors: min=%.6f max=%.6f mean=%.6f var=%.4g (uniform: 8.333e-4) "
      "left/right correlation=%.4f\n",
      f.size(), lo, hi, mean, var, corr);
  EXPECT_GE(lo, 0.95 * (1 - 1e-12));
  EXPECT_LT(hi, 1.05 * (1 + 1e-12));
  EXPECT_LT(lo, 0.9502);  // the whole range is used
  EXPECT_GT(hi, 1.0498);
  EXPECT_NEAR(mean, 1.0, 5e-4);
  EXPECT_NEAR(var, 0.01 / 12, 0.05 * 0.01 / 12);
  EXPECT_LT(std::fabs(corr), 0.02);  // independent per wheel (sigma ~ 0.003)
}

TEST(Noise, FullCommandsNeverExceedMaxSpeed) {
  sim::Scenario s;
  s.groups = 3, s.robots_per_group = 20, s.arena = 300;
  s.controller.vl0 = 1, s.controller.vr0 = -1, s.controller.vl1 = -1, s.controller.vr1 = 1;
  s.controller.vl2 = 1, s.controller.vr2 = 1;
  sim::World w(s, 9);
  long at_max = 0, total = 0;
  double hi = 0, lo = 13;
  for (int step = 0; step < 1000; ++step) {
    w.step();
    for (int i = 0; i < w.robots(); ++i) {
      for (double v : {w.wheel_left()[i], w.wheel_right()[i]}) {
        ASSERT_LE(std::fabs(v), 12.8) << "step " << step << " robot " << i;
        hi = std::max(hi, std::fabs(v)), lo = std::min(lo, std::fabs(v));
        at_max += std::fabs(v) == 12.8;
        ++total;
      }
    }
  }
  // A factor ≥ 1 (half of them) is clamped to exactly 12.8; the rest lie in [12.16, 12.8).
  const double frac = static_cast<double>(at_max) / static_cast<double>(total);
  std::printf("[measured] |speed| in [%.4f, %.4f], clamped fraction %.4f of %ld\n", lo, hi, frac,
              total);
  EXPECT_NEAR(frac, 0.5, 0.01);
  EXPECT_GE(lo, 0.95 * 12.8 * (1 - 1e-12));
  EXPECT_LT(lo, 0.951 * 12.8);
}

// The exact draw order of docs/design.md ("Noise"): once per control period per wheel, left then
// right, robots in index order, factor = uniform in [1 − noise, 1 + noise) from Rng(seed,
// motor_noise); the world's construction sets the wheels once (t = 0) and every step() once more.
TEST(Noise, DrawOrderFollowsDesign) {
  sim::Scenario s = simtest::quiet_scenario(1, 3, 400);
  s.motor_noise = 0.05;
  s.controller = simtest::constant_controller(0.5, -0.3);
  const sim::Pose poses[] = {{100, 100, 0.0}, {200, 300, 1.0}, {300, 150, -2.0}};
  const uint64_t seed = 12345;
  sim::World w(s, seed, poses);
  sim::Rng rng(seed, sim::Stream::motor_noise);
  for (int period = 0; period < 50; ++period) {
    if (period > 0) w.step();
    for (int i = 0; i < 3; ++i) {
      const double fl = rng.uniform(0.95, 1.05), fr = rng.uniform(0.95, 1.05);
      ASSERT_NEAR(w.wheel_left()[i], 0.5 * 12.8 * fl, 1e-12)
          << "period " << period << " robot " << i;
      ASSERT_NEAR(w.wheel_right()[i], -0.3 * 12.8 * fr, 1e-12)
          << "period " << period << " robot " << i;
    }
  }
}

// The speeds drawn by control() hold through the period's physics sub-steps.
TEST(Noise, HeldForTheWholePeriod) {
  sim::Scenario s;
  s.groups = 1, s.robots_per_group = 10, s.arena = 200, s.controller = mixed_controller();
  sim::World w(s, 3);
  for (int period = 0; period < 20; ++period) {
    const std::vector<double> l(w.wheel_left().begin(), w.wheel_left().end());
    const std::vector<double> r(w.wheel_right().begin(), w.wheel_right().end());
    for (int k = 0; k < 10; ++k) {
      w.physics_substep();
      for (int i = 0; i < w.robots(); ++i) {
        ASSERT_EQ(w.wheel_left()[i], l[i]);
        ASSERT_EQ(w.wheel_right()[i], r[i]);
      }
    }
    w.sense();
    w.control();
    int changed = 0;
    for (int i = 0; i < w.robots(); ++i) changed += w.wheel_left()[i] != l[i];
    EXPECT_GT(changed, 0) << "fresh noise every period";
  }
}

// Noise 0 gives the commands exactly ×12.8.
TEST(Noise, ZeroNoiseGivesExactCommands) {
  sim::Scenario s;
  s.groups = 2, s.robots_per_group = 10, s.arena = 200, s.motor_noise = 0;
  s.controller = mixed_controller();
  sim::World w(s, 4);
  for (int step = 0; step < 100; ++step) {
    w.step();
    for (int i = 0; i < w.robots(); ++i) {
      const int r = w.readings()[i];
      ASSERT_DOUBLE_EQ(w.wheel_left()[i], 12.8 * s.controller.left(r));
      ASSERT_DOUBLE_EQ(w.wheel_right()[i], 12.8 * s.controller.right(r));
    }
  }
}

}  // namespace
