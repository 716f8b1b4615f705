// Differential drive with noise off (docs/design.md, "Kinematics"): v = (vl + vr)/2, ω = (vr −
// vl)/5.1, the position advances by v·dt along the mid-step heading θ + ω·dt/2, then θ += ω·dt.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/epuck.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::kPi;

constexpr double kDt = 0.01;  // physics sub-step

sim::World one_robot(sim::Pose pose, sim::Engine engine, sim::Controller controller = {}) {
  sim::Scenario s = simtest::quiet_scenario(1, 1, 1000.0);  // big arena: no wall in reach
  s.controller = controller;
  s.motor_noise = 0.0;
  return sim::World(s, 1, std::span<const sim::Pose>(&pose, 1), engine);
}

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

class Kinematics : public ::testing::TestWithParam<sim::Engine> {};

// Paper wheels (-0.7, -1.0) normalised: vl = -8.96, vr = -12.8 cm/s.
//   v = (-8.96 - 12.8)/2 = -10.88 cm/s,  ω = (-12.8 + 8.96)/5.1 = -3.84/5.1 = -0.752941 rad/s,
//   R = |v/ω| = 10.88·5.1/3.84 = 14.45 cm exactly,  period 2π/|ω| = 2π·5.1/3.84 = 8.3449 s
//   = 834.49 sub-steps.
// Continuous motion: p(t) = p0 + (v/ω)(sin θ − sin θ0, cos θ0 − cos θ), so the centre is
// c = p0 + (v/ω)(−sin θ0, cos θ0). The sub-steps are chords of length |v|dt turning by ω·dt, whose
// vertices lie on a circle of radius R·(ωdt/2)/sin(ωdt/2) = R·(1 + 2.4e-6), 3.4e-5 cm above R.
// Closest return to the start: sub-step 834, 0.486 sub-steps short of a turn, at distance
// 2R·sin(0.486·|ω|dt/2) = 0.053 cm (835 is 0.056 cm away).
TEST_P(Kinematics, PaperWheelsTraceTheCircle) {
  const double th0 = 0.4, x0 = 500, y0 = 500;
  sim::World w = one_robot({x0, y0, th0}, GetParam(), simtest::constant_controller(0, 0));
  w.set_wheels(0, -0.7 * 12.8, -1.0 * 12.8);
  EXPECT_DOUBLE_EQ(w.wheel_left()[0], -8.96);
  EXPECT_DOUBLE_EQ(w.wheel_right()[0], -12.8);

  const double v = -10.88, omega = -3.84 / 5.1, R = v / omega;
  EXPECT_NEAR(R, 14.45, 1e-12);
  const double period = 2 * kPi / std::fabs(omega);
  EXPECT_NEAR(period, 8.35, 0.01);
  const double cx = x0 - R * std::sin(th0), cy = y0 + R * std::cos(th0);

  double rmin = 1e9, rmax = 0, far = 0, best = 1e9;
  int best_k = -1;
  for (int k = 1; k <= 1000; ++k) {
    w.physics_substep();
    const double r = std::hypot(w.x()[0] - cx, w.y()[0] - cy);
    rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    const double back = std::hypot(w.x()[0] - x0, w.y()[0] - y0);
    far = std::max(far, back);
    if (k > 500 && back < best) best = back, best_k = k;
    if (k == 834) {
      EXPECT_NEAR(w.heading(0), wrap(th0 + 834 * omega * kDt), 1e-9);
    }
  }
  std::printf(
      "[measured] radius in [%.6f, %.6f] cm, diameter %.5f cm, return at sub-step %d "
      "(%.2f s) within %.4f cm\n",
      rmin, rmax, far, best_k, best_k * kDt, best);
  EXPECT_NEAR(rmin, 14.45, 1e-3);
  EXPECT_NEAR(rmax, 14.45, 1e-3);
  EXPECT_NEAR(far, 2 * 14.45, 2e-3);  // farthest point from the start: across the diameter
  EXPECT_EQ(best_k, 834);             // period 8.34 s + 0.49 sub-step = 8.345 s
  EXPECT_NEAR(best, 0.053, 0.002);
}

// The first sub-steps follow the mid-step rule exactly (the start-of-step heading would be
// off by |v|dt·sin(θ)·|ω|dt/2 ≈ 1.6e-4 cm per sub-step here, far outside the tolerance).
TEST_P(Kinematics, MidStepHeading) {
  const double th0 = 0.4, x0 = 500, y0 = 500;
  sim::World w = one_robot({x0, y0, th0}, GetParam(), simtest::constant_controller(0, 0));
  w.set_wheels(0, -8.96, -12.8);
  const double v = (-8.96 - 12.8) / 2, omega = (-12.8 + 8.96) / 5.1;
  double x = x0, y = y0, th = th0;
  for (int k = 1; k <= 20; ++k) {
    w.physics_substep();
    const double mid = th + omega * kDt / 2;
    x += v * kDt * std::cos(mid);
    y += v * kDt * std::sin(mid);
    th += omega * kDt;
    ASSERT_NEAR(w.x()[0], x, 1e-12) << "sub-step " << k;
    ASSERT_NEAR(w.y()[0], y, 1e-12) << "sub-step " << k;
    ASSERT_NEAR(w.heading(0), th, 1e-12) << "sub-step " << k;
    ASSERT_NEAR(w.heading_cos()[0], std::cos(th), 1e-12);
    ASSERT_NEAR(w.heading_sin()[0], std::sin(th), 1e-12);
  }
}

// The same circle when the controller drives it through step() (one robot only ever reads 0):
// 10 sub-steps per control period, the controller's wheels ×12.8.
TEST_P(Kinematics, ControllerDrivesTheSameCircle) {
  const double th0 = -2.0, x0 = 300, y0 = 600;
  sim::World a = one_robot({x0, y0, th0}, GetParam(), sim::Controller{});  // paper: I=0 → (-0.7,-1)
  sim::World b = one_robot({x0, y0, th0}, GetParam(), simtest::constant_controller(0, 0));
  b.set_wheels(0, -0.7 * 12.8, -1.0 * 12.8);
  for (int k = 1; k <= 84; ++k) {
    a.step();
    for (int s = 0; s < 10; ++s) b.physics_substep();
    ASSERT_EQ(a.readings()[0], 0);
    ASSERT_NEAR(a.x()[0], b.x()[0], 1e-9) << "step " << k;
    ASSERT_NEAR(a.y()[0], b.y()[0], 1e-9) << "step " << k;
  }
  EXPECT_EQ(a.step_index(), 84);
  EXPECT_NEAR(a.time(), 8.4, 1e-12);
  const double R = 14.45, cx = x0 - R * std::sin(th0), cy = y0 + R * std::cos(th0);
  EXPECT_NEAR(std::hypot(a.x()[0] - cx, a.y()[0] - cy), R, 1e-3);
}

// Equal wheels v (normalised) go straight at 12.8·v cm/s with the heading unchanged.
TEST_P(Kinematics, EqualWheelsGoStraight) {
  for (double v : {1.0, 0.5, -0.3}) {
    const double th0 = 0.3, x0 = 500, y0 = 500;
    sim::World w = one_robot({x0, y0, th0}, GetParam(), simtest::constant_controller(v, v));
    const double c0 = w.heading_cos()[0], s0 = w.heading_sin()[0];
    for (int k = 0; k < 10; ++k) w.step();  // 1 s
    const double dx = w.x()[0] - x0, dy = w.y()[0] - y0;
    // 12.8·v cm in 1 s along θ0: e.g. v = 0.5 gives 6.4 cm.
    EXPECT_NEAR(dx, 12.8 * v * std::cos(th0), 1e-9) << "v=" << v;
    EXPECT_NEAR(dy, 12.8 * v * std::sin(th0), 1e-9) << "v=" << v;
    EXPECT_NEAR(w.heading_cos()[0], c0, 1e-15);
    EXPECT_NEAR(w.heading_sin()[0], s0, 1e-15);
    EXPECT_NEAR(w.heading(0), th0, 1e-12);
  }
  // Full speed for 10 s: 128 cm.
  sim::World w = one_robot({100, 500, 0.0}, GetParam(), simtest::constant_controller(1, 1));
  for (int k = 0; k < 100; ++k) w.step();
  EXPECT_NEAR(w.x()[0], 228.0, 1e-9);
  EXPECT_NEAR(w.y()[0], 500.0, 1e-9);
}

// Spinning on the spot (vl = -vr): v = 0, the centre stays put, ω = 2·12.8/5.1 = 5.0196 rad/s.
TEST_P(Kinematics, OppositeWheelsSpinInPlace) {
  sim::World w = one_robot({500, 500, 0.0}, GetParam(), simtest::constant_controller(-1, 1));
  w.step();
  EXPECT_EQ(w.x()[0], 500.0);
  EXPECT_EQ(w.y()[0], 500.0);
  EXPECT_NEAR(w.heading(0), 0.1 * 25.6 / 5.1, 1e-12);  // 0.50196 rad after one period
}

INSTANTIATE_TEST_SUITE_P(Engines, Kinematics,
                         ::testing::Values(sim::Engine::fast, sim::Engine::oracle),
                         simtest::engine_name);

}  // namespace
