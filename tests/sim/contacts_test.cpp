// Positional contacts (docs/design.md, "Contacts"): overlapping discs pushed apart along the line
// of centres by exactly the overlap, half each between robots, all of it onto the robot against a
// fixed bollard; one pass over pairs i < j, then bollards, then walls (centres clamped into [r,
// W−r]).

#include "sim/contacts.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::kPi;
using simtest::kR;

constexpr double kD = 2 * kR;  // 7.4 cm: contact distance of two robots

// ---- The per-pair arithmetic ---------------------------------------------------------------

TEST(ResolvePair, PushesApartByTheOverlapHalfEach) {
  // Centres 6 apart on x: overlap 1.4, each moves 0.7.
  double xi = 0, yi = 0, xj = 6, yj = 0;
  EXPECT_NEAR(sim::resolve_pair(xi, yi, xj, yj, kD), 0.7, 1e-12);
  EXPECT_NEAR(xi, -0.7, 1e-12);
  EXPECT_NEAR(xj, 6.7, 1e-12);
  EXPECT_EQ(yi, 0.0);
  EXPECT_EQ(yj, 0.0);
}

TEST(ResolvePair, DiagonalAlongTheLineOfCentres) {
  // Centres (0,0), (3,4): distance 5, overlap 2.4, each moves 1.2 along (0.6, 0.8).
  double xi = 0, yi = 0, xj = 3, yj = 4;
  EXPECT_NEAR(sim::resolve_pair(xi, yi, xj, yj, kD), 1.2, 1e-12);
  EXPECT_NEAR(xi, -0.72, 1e-12);
  EXPECT_NEAR(yi, -0.96, 1e-12);
  EXPECT_NEAR(xj, 3.72, 1e-12);
  EXPECT_NEAR(yj, 4.96, 1e-12);
  EXPECT_NEAR(std::hypot(xj - xi, yj - yi), kD, 1e-12);
}

TEST(ResolvePair, TouchingOrApartIsNoContact) {
  // Overlap means distance < 2r strictly: at exactly 7.4 nothing moves.
  double xi = 0, yi = 10, xj = kD, yj = 10;
  EXPECT_EQ(sim::resolve_pair(xi, yi, xj, yj, kD), 0.0);
  EXPECT_EQ(xi, 0.0);
  EXPECT_EQ(xj, kD);
  double a = 0, b = 0, c = 20, d = 0;
  EXPECT_EQ(sim::resolve_pair(a, b, c, d, kD), 0.0);
  EXPECT_EQ(a, 0.0);
  EXPECT_EQ(c, 20.0);
}

TEST(ResolvePair, CoincidentCentresSeparateAlongX) {
  double xi = 5, yi = 5, xj = 5, yj = 5;
  EXPECT_NEAR(sim::resolve_pair(xi, yi, xj, yj, kD), kR, 1e-12);
  EXPECT_NEAR(std::fabs(xj - xi), kD, 1e-12);
  EXPECT_NEAR(xi + xj, 10.0, 1e-12);
  EXPECT_EQ(yi, 5.0);
  EXPECT_EQ(yj, 5.0);
}

TEST(ResolveFixed, RobotTakesTheWholeOverlap) {
  // Robot at (10,0), bollard (14,0) radius 3.7: distance 4, overlap 3.4, robot moves to 6.6.
  const sim::Disc bollard{14, 0, kR, 0};
  double x = 10, y = 0;
  EXPECT_NEAR(sim::resolve_fixed(x, y, bollard, kR), 3.4, 1e-12);
  EXPECT_NEAR(x, 6.6, 1e-12);
  EXPECT_EQ(y, 0.0);
  // A larger bollard (radius 10): contact distance 13.7; robot at (14+5, 14+... ) diagonal.
  const sim::Disc big{0, 0, 10, 1};
  double u = 6, v = 8;  // distance 10, overlap 3.7, pushed to 13.7 along (0.6, 0.8)
  EXPECT_NEAR(sim::resolve_fixed(u, v, big, kR), 3.7, 1e-12);
  EXPECT_NEAR(u, 0.6 * 13.7, 1e-12);
  EXPECT_NEAR(v, 0.8 * 13.7, 1e-12);
  double p = 20, q = 0;  // apart: nothing
  EXPECT_EQ(sim::resolve_fixed(p, q, big, kR), 0.0);
  EXPECT_EQ(p, 20.0);
}

// ---- Whole sub-steps in a world --------------------------------------------------------------

class Contacts : public ::testing::TestWithParam<sim::Engine> {};

// Two robots head-on at full speed: each sub-step they close by 2·0.128 cm and are pushed back
// by 0.128 each, so once touching they stay exactly touching, symmetric about x = 110.
TEST_P(Contacts, HeadOnPairNeverOverlapsAndSharesEqually) {
  const sim::Pose poses[] = {{100, 100, 0.0}, {120, 100, kPi}};
  sim::World w(simtest::quiet_scenario(1, 2, 300), 1, poses, GetParam());
  w.set_wheels(0, 12.8, 12.8);
  w.set_wheels(1, 12.8, 12.8);
  int touching = 0;
  for (int k = 0; k < 300; ++k) {
    w.physics_substep();
    const double d = std::hypot(w.x()[1] - w.x()[0], w.y()[1] - w.y()[0]);
    ASSERT_GE(d, kD - 1e-9) << "sub-step " << k;
    ASSERT_NEAR(w.x()[0] + w.x()[1], 220.0, 1e-9) << "sub-step " << k;
    touching += d < kD + 1e-9;
  }
  // Contact from sub-step (20 − 7.4)/0.256 = 49.2, i.e. the 50th, to the end.
  EXPECT_EQ(touching, 300 - 49);
  EXPECT_NEAR(w.x()[0], 110 - kR, 1e-9);
}

// One robot pushes a stopped one: per sub-step the pusher advances s = 0.128 cm, and the overlap
// o = 7.4 − (xb − xa − s) is shared, o/2 each (equal masses): xa += s − o/2, xb += o/2.
TEST_P(Contacts, PusherAndPushedShareTheCorrection) {
  const sim::Pose poses[] = {{100, 100, 0.0}, {110, 100, 0.0}};
  sim::World w(simtest::quiet_scenario(1, 2, 300), 1, poses, GetParam());
  w.set_wheels(0, 12.8, 12.8);
  w.set_wheels(1, 0, 0);
  const double s = 12.8 * 0.01;
  int contacts = 0;
  for (int k = 0; k < 200; ++k) {
    const double xa = w.x()[0], xb = w.x()[1];
    w.physics_substep();
    const double o = std::max(0.0, kD - (xb - xa - s));
    contacts += o > 0;
    ASSERT_NEAR(w.x()[0], xa + s - o / 2, 1e-9) << "sub-step " << k;
    ASSERT_NEAR(w.x()[1], xb + o / 2, 1e-9) << "sub-step " << k;
    ASSERT_GE(w.x()[1] - w.x()[0], kD - 1e-9);
  }
  EXPECT_GT(contacts, 150);  // touching from sub-step 21 on: the pair then moves at 6.4 cm/s
}

// 144 robots on a 12×12 lattice (pitch 7.5 cm) in a 100 cm arena, all driving at full speed at
// the centre for 10 s: the crowd jams. Sequential positional resolution is exact for each pair,
// but a later pair pushes a robot back into an earlier neighbour, and every sub-step each robot
// pushes 0.128 cm further in, so overlaps remain after a sub-step and grow with the depth of the
// crowd. Measured (both engines, identical, and equal to the independent model below): largest
// overlap after any sub-step 1.051 cm (sub-step 97, when the jam first forms), 0.785 cm at the
// end. Bound checked: 1.5 cm (≈ 0.4 r). Robots also stay inside the walls.
constexpr double kJamOverlapBound = 1.5;
// The paper controller in a crowded small arena (measured 0.455 cm; bound 0.75 cm ≈ 0.2 r).
constexpr double kCrowdOverlapBound = 0.75;

TEST_P(Contacts, DenseCrowdOverlapStaysBounded) {
  const auto poses = simtest::inward_lattice(12, 7.5, 100.0);
  sim::World w(simtest::quiet_scenario(1, 144, 100.0), 1, poses, GetParam());
  for (int i = 0; i < w.robots(); ++i) w.set_wheels(i, 12.8, 12.8);
  double worst = 0, last = 0;
  int worst_k = -1;
  for (int k = 0; k < 1000; ++k) {
    w.physics_substep();
    last = simtest::max_overlap(w);
    if (last > worst) worst = last, worst_k = k;
    ASSERT_TRUE(simtest::all_inside(w)) << "sub-step " << k;
  }
  std::printf(
      "[measured] %s: crowd of 144, largest overlap after a sub-step %.4f cm (sub-step "
      "%d), at the end %.4f cm\n",
      GetParam() == sim::Engine::fast ? "fast" : "oracle", worst, worst_k, last);
  EXPECT_LT(worst, kJamOverlapBound);
  EXPECT_GT(worst, 0.5);  // the crowd really jammed
}

// The paper controller in a crowded small arena (3 × 25 robots in 90 cm, 40 % of the floor,
// placed at random) for 30 s.
TEST_P(Contacts, CrowdedPaperRunOverlapStaysBounded) {
  sim::Scenario s;
  s.groups = 3, s.robots_per_group = 25, s.arena = 90;
  sim::World w(s, 2, GetParam());
  double worst = 0;
  for (int step = 0; step < 300; ++step) {
    for (int k = 0; k < 10; ++k) {
      w.physics_substep();
      worst = std::max(worst, simtest::max_overlap(w));
      ASSERT_TRUE(simtest::all_inside(w));
    }
    w.sense();
    w.control();
  }
  std::printf("[measured] paper controller, 75 robots in 90 cm: largest overlap %.4f cm\n", worst);
  EXPECT_LT(worst, kCrowdOverlapBound);
}

// ---- One sub-step against an independent model ------------------------------------------------
// The model of docs/design.md written out here with libm and no simulator code: kinematics with the
// mid-step heading, one pass over pairs i < j in index order (coincident centres split along +x),
// then each robot against each bollard, then walls. From the world's own state before a sub-step,
// the world after it must agree to 1e-9 cm (only libm-vs-sim::trig rounding differs); a different
// pair order or an iterated solver would differ by up to the overlaps, i.e. millimetres.
struct RefState {
  std::vector<double> x, y, hc, hs, vl, vr;
};

RefState capture(const sim::World& w) {
  auto v = [](std::span<const double> s) { return std::vector<double>(s.begin(), s.end()); };
  return {v(w.x()),           v(w.y()),          v(w.heading_cos()),
          v(w.heading_sin()), v(w.wheel_left()), v(w.wheel_right())};
}

struct RefContacts {
  long pairs = 0, fixed = 0;  // contacts resolved: robot pairs, robot against bollard
};

void reference_substep(RefState& s, double W, const std::vector<sim::Disc>& bollards,
                       RefContacts& seen) {
  const double dt = 0.01;
  const size_t n = s.x.size();
  for (size_t i = 0; i < n; ++i) {
    const double v = (s.vl[i] + s.vr[i]) / 2, om = (s.vr[i] - s.vl[i]) / 5.1;
    const double th = std::atan2(s.hs[i], s.hc[i]), mid = th + om * dt / 2;
    s.x[i] += v * dt * std::cos(mid);
    s.y[i] += v * dt * std::sin(mid);
    s.hc[i] = std::cos(th + om * dt), s.hs[i] = std::sin(th + om * dt);
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i], d = std::hypot(dx, dy);
      if (d >= kD) continue;
      ++seen.pairs;
      const double ux = d > 0 ? dx / d : 1.0, uy = d > 0 ? dy / d : 0.0, h = (kD - d) / 2;
      s.x[i] -= ux * h, s.y[i] -= uy * h, s.x[j] += ux * h, s.y[j] += uy * h;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (const sim::Disc& b : bollards) {
      const double dx = s.x[i] - b.x, dy = s.y[i] - b.y, d = std::hypot(dx, dy);
      const double contact = kR + b.radius;
      if (d >= contact || d == 0) continue;
      ++seen.fixed;
      s.x[i] += dx / d * (contact - d), s.y[i] += dy / d * (contact - d);
    }
  }
  for (size_t i = 0; i < n; ++i) {
    s.x[i] = std::clamp(s.x[i], kR, W - kR);
    s.y[i] = std::clamp(s.y[i], kR, W - kR);
  }
}

// Runs `substeps` sub-steps (sense + control every 10 when `periods`), checking each.
double max_deviation(sim::World& w, int substeps, bool periods, RefContacts& seen) {
  double worst = 0;
  for (int k = 0; k < substeps; ++k) {
    RefState ref = capture(w);
    reference_substep(ref, w.scenario().arena, w.bollards(), seen);
    w.physics_substep();
    for (int i = 0; i < w.robots(); ++i) {
      worst = std::max({worst, std::fabs(w.x()[i] - ref.x[i]), std::fabs(w.y()[i] - ref.y[i])});
    }
    if (periods && k % 10 == 9) w.sense(), w.control();
  }
  return worst;
}

TEST_P(Contacts, SubstepMatchesIndependentModel) {
  const auto poses = simtest::inward_lattice(12, 7.5, 100.0);
  sim::World jam(simtest::quiet_scenario(1, 144, 100.0), 1, poses, GetParam());
  for (int i = 0; i < jam.robots(); ++i) jam.set_wheels(i, 12.8, 12.8);
  RefContacts jam_seen, crowd_seen;
  const double d_jam = max_deviation(jam, 300, false, jam_seen);

  sim::Scenario s;
  s.groups = 3, s.robots_per_group = 25, s.arena = 90, s.bollards = true;
  sim::World crowd(s, 2, GetParam());
  const double d_crowd = max_deviation(crowd, 1000, true, crowd_seen);
  std::printf(
      "[measured] deviation from the independent model: jam %.3g cm (%ld pair contacts), "
      "crowd with bollards %.3g cm (%ld pair, %ld bollard contacts)\n",
      d_jam, jam_seen.pairs, d_crowd, crowd_seen.pairs, crowd_seen.fixed);
  EXPECT_GT(jam_seen.pairs, 10000);
  EXPECT_GT(crowd_seen.fixed, 0);
  EXPECT_LT(d_jam, 1e-9);
  EXPECT_LT(d_crowd, 1e-9);
}

// Bollards: 3 groups, W = 200, centre (100,100), circle radius 0.4·200 = 80 cm; bollard k at
// angle 2πk/3: (180, 100), (60, 169.282), (60, 30.718). Five robots driven into bollard 0 never
// move it and end every sub-step outside it (the bollard pass comes after the pair pass).
TEST_P(Contacts, BollardNeverMoves) {
  sim::Scenario s = simtest::quiet_scenario(3, 2, 200);
  s.bollards = true;
  s.controller = sim::Controller{};  // the paper's, for the whole periods at the end
  std::vector<sim::Pose> poses;
  for (int k = 0; k < 5; ++k) {  // on a circle of radius 30 about bollard 0, facing it
    const double a = 2 * kPi * k / 5 + 0.3;
    poses.push_back({180 + 15 * std::cos(a), 100 + 15 * std::sin(a), a + kPi});
  }
  poses.push_back({20, 20, 0.0});
  sim::World w(s, 1, poses, GetParam());
  ASSERT_EQ(w.bollards().size(), 3u);
  const auto b0 = w.bollards();
  EXPECT_NEAR(b0[0].x, 180.0, 1e-9);
  EXPECT_NEAR(b0[0].y, 100.0, 1e-9);
  EXPECT_NEAR(b0[1].x, 60.0, 1e-9);
  EXPECT_NEAR(b0[1].y, 100 + 80 * std::sqrt(3.0) / 2, 1e-9);
  EXPECT_NEAR(b0[2].x, 60.0, 1e-9);
  EXPECT_NEAR(b0[2].y, 100 - 80 * std::sqrt(3.0) / 2, 1e-9);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(b0[k].group, k);
    EXPECT_EQ(b0[k].radius, kR);
  }
  for (int i = 0; i < 5; ++i) w.set_wheels(i, 12.8, 12.8);
  for (int k = 0; k < 500; ++k) {
    w.physics_substep();
    for (int b = 0; b < 3; ++b) {
      ASSERT_EQ(w.bollards()[b].x, b0[b].x);
      ASSERT_EQ(w.bollards()[b].y, b0[b].y);
    }
    for (int i = 0; i < 5; ++i) {
      ASSERT_GE(std::hypot(w.x()[i] - 180, w.y()[i] - 100), kD - 1e-9) << "sub-step " << k;
    }
  }
  // Whole periods with the paper controller as well.
  for (int k = 0; k < 200; ++k) w.step();
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(w.bollards()[b].x, b0[b].x);
    EXPECT_EQ(w.bollards()[b].y, b0[b].y);
  }
}

// Walls: a robot driven into a wall ends exactly touching it (centre r from the wall) and never
// beyond; driven into a corner it ends at (r, r).
TEST_P(Contacts, WallsAndCornersKeepRobotsInside) {
  const double W = 200;
  const sim::Pose poses[] = {{20, 100, kPi},              // at the wall x = 0
                             {100, W - 20, kPi / 2},      // at the wall y = W
                             {20, 20, -3 * kPi / 4},      // into the corner (0, 0)
                             {W - 30, W - 30, kPi / 4}};  // into the corner (W, W)
  sim::World w(simtest::quiet_scenario(1, 4, W), 1, poses, GetParam());
  for (int i = 0; i < 4; ++i) w.set_wheels(i, 12.8, 12.8);
  for (int k = 0; k < 500; ++k) {
    w.physics_substep();
    ASSERT_TRUE(simtest::all_inside(w)) << "sub-step " << k;
  }
  EXPECT_DOUBLE_EQ(w.x()[0], kR);
  EXPECT_NEAR(w.y()[0], 100, 1e-9);
  EXPECT_DOUBLE_EQ(w.y()[1], W - kR);
  EXPECT_NEAR(w.x()[1], 100, 1e-9);
  EXPECT_DOUBLE_EQ(w.x()[2], kR);
  EXPECT_DOUBLE_EQ(w.y()[2], kR);
  EXPECT_DOUBLE_EQ(w.x()[3], W - kR);
  EXPECT_DOUBLE_EQ(w.y()[3], W - kR);
}

// A robot squeezed between a pusher and the wall stays inside (walls come last).
TEST_P(Contacts, SqueezedAgainstTheWallStaysInside) {
  const sim::Pose poses[] = {{12, 100, 0.0}, {30, 100, kPi}};
  sim::World w(simtest::quiet_scenario(1, 2, 200), 1, poses, GetParam());
  w.set_wheels(0, 0, 0);
  w.set_wheels(1, 12.8, 12.8);
  for (int k = 0; k < 400; ++k) {
    w.physics_substep();
    ASSERT_TRUE(simtest::all_inside(w)) << "sub-step " << k;
  }
  EXPECT_DOUBLE_EQ(w.x()[0], kR);
  // Each sub-step the pusher advances s = 0.128 cm; with o the overlap before the pair pass, the
  // pass splits it (o/2 each) and the wall then returns the squeezed robot to x = r, leaving o/2.
  // Next o' = o/2 + s, so o -> 2s and the overlap left after a sub-step -> s = 0.128 cm.
  EXPECT_NEAR(kD - (w.x()[1] - w.x()[0]), 0.128, 1e-9);
}

// Coincident centres in the fast pass: the two-lane pass meets 0·∞ = NaN, reports it, and the
// sub-step is redone all-pairs from the positions it began with; the result must be the
// oracle's (which separates them along +x).
TEST(ContactsFastPath, CoincidentCentresGiveTheOraclesResult) {
  std::vector<sim::Pose> poses;
  for (int k = 0; k < 12; ++k) poses.push_back({40 + 7.0 * (k % 4), 40 + 7.0 * (k / 4), 0.3 * k});
  poses.push_back(poses[5]);  // robot 12 sits exactly on robot 5
  poses.push_back(poses[9]);  // robot 13 on robot 9
  sim::Scenario s = simtest::quiet_scenario(2, 7, 150);
  sim::World fast(s, 1, poses, sim::Engine::fast), oracle(s, 1, poses, sim::Engine::oracle);
  for (int k = 0; k < 30; ++k) {
    fast.physics_substep();
    oracle.physics_substep();
    ASSERT_TRUE(simtest::same_bits(fast.x(), oracle.x())) << "sub-step " << k;
    ASSERT_TRUE(simtest::same_bits(fast.y(), oracle.y())) << "sub-step " << k;
  }
  EXPECT_GT(fast.counters().contact_fallbacks, 0u);
  EXPECT_NE(fast.x()[5], fast.x()[12]);
}

// A crowd with an odd number of pairs in many levels, checked after every sub-step: levels are
// padded with a sentinel pair, which must never move a robot or count as a correction.
TEST(ContactsFastPath, PaddedLevelsGiveTheOraclesResult) {
  sim::Scenario s;
  s.groups = 3, s.robots_per_group = 17, s.arena = 80;  // 51 robots, 32 % of the floor
  sim::World fast(s, 9, sim::Engine::fast), oracle(s, 9, sim::Engine::oracle);
  for (int k = 0; k < 600; ++k) {
    fast.physics_substep();
    oracle.physics_substep();
    ASSERT_TRUE(simtest::same_bits(fast.x(), oracle.x())) << "sub-step " << k;
    ASSERT_TRUE(simtest::same_bits(fast.y(), oracle.y())) << "sub-step " << k;
    if (k % 10 == 9) fast.sense(), fast.control(), oracle.sense(), oracle.control();
  }
  EXPECT_GT(fast.counters().pair_list_rebuilds, 1u);
}

INSTANTIATE_TEST_SUITE_P(Engines, Contacts,
                         ::testing::Values(sim::Engine::fast, sim::Engine::oracle),
                         simtest::engine_name);

}  // namespace
