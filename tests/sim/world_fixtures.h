#pragma once

// Small helpers shared by the simulator tests: hand-built scenarios and worlds, and plain
// all-pairs measurements of a world's state.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/epuck.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace simtest {

namespace sim = swarmgrid::sim;

inline constexpr double kR = sim::epuck::kRadius;  // 3.7 cm
inline constexpr double kPi = sim::epuck::kPi;

// A controller that drives (left, right) whatever the robot reads.
inline sim::Controller constant_controller(double left, double right) {
  sim::Controller c;
  c.vl0 = c.vl1 = c.vl2 = left;
  c.vr0 = c.vr1 = c.vr2 = right;
  return c;
}

// groups x n robots, noise off, wheels stopped unless the test sets them.
inline sim::Scenario quiet_scenario(int groups, int n, double arena) {
  sim::Scenario s;
  s.groups = groups;
  s.robots_per_group = n;
  s.arena = arena;
  s.motor_noise = 0.0;
  s.controller = constant_controller(0.0, 0.0);
  return s;
}

// Largest overlap 2r - |p_i - p_j| over all robot pairs (0 when no pair overlaps).
inline double max_overlap(const sim::World& w) {
  const auto x = w.x();
  const auto y = w.y();
  double worst = 0.0;
  for (int i = 0; i < w.robots(); ++i) {
    for (int j = i + 1; j < w.robots(); ++j) {
      const double d = std::hypot(x[i] - x[j], y[i] - y[j]);
      worst = std::max(worst, 2 * kR - d);
    }
  }
  return worst;
}

// True when every robot centre lies in [r, W - r] on both axes.
inline bool all_inside(const sim::World& w) {
  const double lo = kR, hi = w.scenario().arena - kR;
  for (int i = 0; i < w.robots(); ++i) {
    if (!(w.x()[i] >= lo && w.x()[i] <= hi && w.y()[i] >= lo && w.y()[i] <= hi)) return false;
  }
  return true;
}

template <typename T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

// A square lattice of side `side` x `side` robots, spacing `pitch`, centred in the arena, all
// heading at the arena centre (a robot exactly at the centre heads along +x).
inline std::vector<sim::Pose> inward_lattice(int side, double pitch, double arena) {
  std::vector<sim::Pose> poses;
  const double c = arena / 2;
  const double first = c - pitch * (side - 1) / 2.0;
  for (int a = 0; a < side; ++a) {
    for (int b = 0; b < side; ++b) {
      const double px = first + pitch * a, py = first + pitch * b;
      const double th = (px == c && py == c) ? 0.0 : std::atan2(c - py, c - px);
      poses.push_back({px, py, th});
    }
  }
  return poses;
}

// Test-name suffix for suites instantiated over both engines.
inline std::string engine_name(const ::testing::TestParamInfo<sim::Engine>& p) {
  return p.param == sim::Engine::fast ? "fast" : "oracle";
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace simtest
