// The paper's metrics (docs/design.md, "Metrics"): d(t) = Σ_groups diameter, U = Σ_{t=1..T} t·d(t),
// u = 1/(4 r0²) Σ ‖p_i − centroid of its group‖², pc = Σ_k lc_k / r with links < 4 r0.

#include "sim/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sim/rng.h"
#include "sim/run.h"
#include "sim/version.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::kPi;
using simtest::kR;

constexpr double kLink = 4 * kR;  // 14.8 cm

TEST(Metrics, DiameterSecondMomentByHand) {
  const std::vector<double> x = {0, 3, 1, 10}, y = {0, 4, 1, 10};
  // First three points: farthest pair (0,0)-(3,4) = 5.
  EXPECT_DOUBLE_EQ(sim::group_diameter_all_pairs(x, y, 0, 3), 5.0);
  // Points 1..3: (3,4),(1,1),(10,10): farthest (1,1)-(10,10) = 9√2.
  EXPECT_DOUBLE_EQ(sim::group_diameter_all_pairs(x, y, 1, 3), 9 * std::sqrt(2.0));
  EXPECT_EQ(sim::group_diameter_all_pairs(x, y, 2, 1), 0.0);  // one robot: 0
  // (0,0), (2,0) with r0 = 1: centroid (1,0), Σ‖·‖² = 2, u = 2/4 = 0.5.
  const std::vector<double> a = {0, 2}, b = {0, 0};
  EXPECT_DOUBLE_EQ(sim::group_second_moment(a, b, 0, 2, 1.0), 0.5);
  // The same with r0 = 3.7: 2 / (4·13.69) = 0.036523...
  EXPECT_NEAR(sim::group_second_moment(a, b, 0, 2, kR), 2 / (4 * 13.69), 1e-15);
  // Four corners of a 10 cm square about (5,5): Σ = 4·50 = 200, r0 = 1: u = 50.
  const std::vector<double> sx = {0, 10, 0, 10}, sy = {0, 0, 10, 10};
  EXPECT_NEAR(sim::group_second_moment(sx, sy, 0, 4, 1.0), 50.0, 1e-12);
}

// Chains along x with links just under / just over 4 r0 = 14.8 cm (strict: < 4 r0 links).
TEST(Metrics, LargestClusterChains) {
  const double under = kLink - 1e-6, over = kLink + 1e-6;
  std::vector<double> x, y(6, 0.0);
  for (int k = 0; k < 6; ++k) x.push_back(k * under);
  EXPECT_EQ(sim::largest_cluster(x, y, 0, 6, kLink), 6);
  for (int k = 0; k < 6; ++k) x[k] = k * over;
  EXPECT_EQ(sim::largest_cluster(x, y, 0, 6, kLink), 1);
  // Links u,u,o,u,o: components {0,1,2}, {3,4}, {5} → 3.
  const double gaps[] = {under, under, over, under, over};
  x[0] = 0;
  for (int k = 1; k < 6; ++k) x[k] = x[k - 1] + gaps[k - 1];
  EXPECT_EQ(sim::largest_cluster(x, y, 0, 6, kLink), 3);
  EXPECT_EQ(sim::largest_cluster(x, y, 3, 3, kLink), 2);  // robots 3..5 only: {3,4}, {5}
  // Connectivity is transitive, not pairwise: a chain of 6 under-links spans 74 cm.
  // A star: centre plus 4 arms at 14 cm (linked through the centre only: arms are 19.8 or 28 cm
  // apart), and 2 points 40 cm out: 5.
  const std::vector<double> px = {0, 14, -14, 0, 0, 40, -40}, py = {0, 0, 0, 14, -14, 40, 40};
  EXPECT_EQ(sim::largest_cluster(px, py, 0, 7, kLink), 5);
}

// snapshot() on a hand-built world: group 0 a chain of 5 links just under 4 r0 (lc = 5);
// group 1 two links under, one over, one under (components 3 and 2: lc = 3), laid 7.5 cm above
// group 0 so that cross-group neighbours are closer than 4 r0 (they must not link).
// pc = (5 + 3)/10 = 0.8, pc_groups = {1, 0.6}.
TEST(Metrics, SnapshotOfHandBuiltWorld) {
  const double under = kLink - 1e-6, over = kLink + 1e-6;
  std::vector<sim::Pose> poses;
  for (int k = 0; k < 5; ++k) poses.push_back({20 + k * under, 50, 0.0});
  const double g1[] = {0, under, 2 * under, 2 * under + over, 3 * under + over};
  for (double dx : g1) poses.push_back({20 + dx, 57.5, 0.0});
  sim::World w(simtest::quiet_scenario(2, 5, 200), 1, poses);
  const sim::Snapshot s = sim::snapshot(w);
  EXPECT_DOUBLE_EQ(s.pc, 0.8);
  ASSERT_EQ(s.pc_groups.size(), 2u);
  EXPECT_DOUBLE_EQ(s.pc_groups[0], 1.0);
  EXPECT_DOUBLE_EQ(s.pc_groups[1], 0.6);
  // d: group 0 spans 4·under, group 1 spans 3·under + over.
  ASSERT_EQ(s.d_groups.size(), 2u);
  EXPECT_NEAR(s.d_groups[0], 4 * under, 1e-9);
  EXPECT_NEAR(s.d_groups[1], 3 * under + over, 1e-9);
  EXPECT_NEAR(s.d, 7 * under + over, 1e-9);
  // u: group 0 offsets from its centroid are (−2,−1,0,1,2)·under → Σ = 10·under²; group 1
  // centroid at (0 + u + 2u + (2u+o) + (3u+o))/5 = (8u + 2o)/5.
  const double c1 = (8 * under + 2 * over) / 5;
  double s1 = 0;
  for (double dx : g1) s1 += (dx - c1) * (dx - c1);
  const double u0 = 10 * under * under / (4 * kR * kR), u1 = s1 / (4 * kR * kR);
  ASSERT_EQ(s.u_groups.size(), 2u);
  EXPECT_NEAR(s.u_groups[0], u0, 1e-9);
  EXPECT_NEAR(s.u_groups[1], u1, 1e-9);
  EXPECT_NEAR(s.u, u0 + u1, 1e-9);
}

// U over a few steps by hand: two robots of one group back to back 20 cm apart drive away from
// each other at 12.8 cm/s (noise off): each moves 1.28 cm per period, so d(t) = 20 + 2.56 t.
// Over T = 5 steps U = Σ t(20 + 2.56 t) = 20·15 + 2.56·55 = 300 + 140.8 = 440.8.
// At t = 5: d = 32.8, u = 2·(16.4)²/(4·3.7²) = 537.92/54.76 = 9.8232, pc = 1/2 (20 > 14.8).
TEST(Metrics, CostOverAFewStepsByHand) {
  const sim::Pose poses[] = {{100, 100, kPi}, {120, 100, 0.0}};
  sim::Scenario sc = simtest::quiet_scenario(1, 2, 400);
  sc.controller = simtest::constant_controller(1, 1);
  sim::World w(sc, 1, poses);
  sim::DiameterTracker tracker;
  tracker.init(1, 2);
  const sim::Snapshot s0 = sim::snapshot(w);
  EXPECT_NEAR(s0.d, 20.0, 1e-12);
  EXPECT_DOUBLE_EQ(s0.pc, 0.5);
  double U = 0;
  for (int t = 1; t <= 5; ++t) {
    w.step();
    const double d = tracker.total(w.x(), w.y());
    EXPECT_NEAR(d, 20 + 2.56 * t, 1e-9) << "t=" << t;
    U += t * d;
  }
  EXPECT_NEAR(U, 440.8, 1e-8);
  const sim::Snapshot s = sim::snapshot(w);
  EXPECT_NEAR(s.d, 32.8, 1e-9);
  EXPECT_NEAR(s.u, 537.92 / 54.76, 1e-9);
  EXPECT_DOUBLE_EQ(s.pc, 0.5);
}

// sim::run sums U = Σ_{t=1..T} t·d(t) with d taken after each step's physics (d(0) excluded).
// Robots that never move (controller all zeros, noise off) keep d(t) = d(0), so with T = 50
// U = d(0)·50·51/2 = 1275·d(0).
TEST(Metrics, RunCostOfStillRobots) {
  sim::Scenario sc = simtest::quiet_scenario(3, 4, 100);
  sc.duration = 5.0;
  EXPECT_EQ(sc.steps(), 50);
  const sim::World w(sc, 3);
  const double d0 = sim::snapshot(w).d;
  const sim::RunResult r = sim::run(sc, 3);
  EXPECT_EQ(r.steps, 50);
  EXPECT_NEAR(r.cost, 1275 * d0, 1e-9 * r.cost);
  EXPECT_DOUBLE_EQ(r.final.d, d0);
}

// sim::run against a replay of the same job in a World (the paper controller, noise on):
// cost, final snapshot and series rows agree with sums and snapshots taken here.
TEST(Metrics, RunMatchesReplay) {
  sim::Scenario sc;
  sc.groups = 2, sc.robots_per_group = 8, sc.arena = 150, sc.duration = 60.0;
  sim::RunOptions opt;
  opt.series_every = 10.0;
  const sim::RunResult r = sim::run(sc, 5, opt);
  sim::World w(sc, 5);
  double U = 0;
  std::vector<sim::Snapshot> rows = {sim::snapshot(w)};
  for (int64_t t = 1; t <= sc.steps(); ++t) {
    w.step();
    double d = 0;
    for (int k = 0; k < sc.groups; ++k)
      d +=
          sim::group_diameter_all_pairs(w.x(), w.y(), k * sc.robots_per_group, sc.robots_per_group);
    U += static_cast<double>(t) * d;
    if (t % 100 == 0) rows.push_back(sim::snapshot(w));
  }
  EXPECT_EQ(r.steps, 600);
  EXPECT_EQ(r.seed, 5u);
  EXPECT_EQ(r.sim_version, sim::kSimVersion);
  EXPECT_NEAR(r.cost, U, 1e-12 * U);
  const sim::Snapshot fin = sim::snapshot(w);
  EXPECT_EQ(r.final.d, fin.d);
  EXPECT_EQ(r.final.u, fin.u);
  EXPECT_EQ(r.final.pc, fin.pc);
  EXPECT_EQ(r.final.pc_groups, fin.pc_groups);
  EXPECT_EQ(r.final.u_groups, fin.u_groups);
  ASSERT_EQ(r.series.size(), 7u);  // t = 0, 10, ..., 60
  for (size_t k = 0; k < r.series.size(); ++k) {
    EXPECT_NEAR(r.series[k].t, 10.0 * static_cast<double>(k), 1e-9);
    EXPECT_EQ(r.series[k].d, rows[k].d) << "row " << k;
    EXPECT_EQ(r.series[k].u, rows[k].u) << "row " << k;
    EXPECT_EQ(r.series[k].pc, rows[k].pc) << "row " << k;
    EXPECT_EQ(r.series[k].pc_groups, rows[k].pc_groups) << "row " << k;
  }
  // Per-group u sums to u; pc is the robot-weighted mean of pc_groups (equal group sizes).
  double us = 0, pcs = 0;
  for (int k = 0; k < 2; ++k) us += fin.u_groups[k], pcs += fin.pc_groups[k];
  EXPECT_NEAR(fin.u, us, 1e-12 * fin.u);
  EXPECT_NEAR(fin.pc, pcs / 2, 1e-15);
}

TEST(Metrics, StepsRoundToNearest) {
  sim::Scenario sc;
  EXPECT_EQ(sc.steps(), 24000);
  sc.duration = 0.3;  // 0.3/0.1 = 2.9999999999999996 in doubles: still 3 steps
  EXPECT_EQ(sc.steps(), 3);
  sc.duration = 1200;
  EXPECT_EQ(sc.steps(), 12000);
}

// DiameterTracker gives exactly the all-pairs values, on points that move a little each call
// (its sorted order is reused), on fresh random sets, and on degenerate sets.
TEST(DiameterTracker, IdenticalToAllPairs) {
  const int G = 3, N = 25;
  sim::DiameterTracker tr;
  tr.init(G, N);
  sim::Rng rng(99, sim::Stream::placement);
  std::vector<double> x(G * N), y(G * N);
  auto check = [&](const char* what, int round) {
    double total = 0;
    for (int k = 0; k < G; ++k) {
      const double ref = sim::group_diameter_all_pairs(x, y, k * N, N);
      ASSERT_EQ(tr.group(x, y, k), ref) << what << " round " << round << " group " << k;
      total += ref;
    }
    ASSERT_EQ(tr.total(x, y), total) << what << " round " << round;
  };
  for (int i = 0; i < G * N; ++i) x[i] = rng.uniform(0, 450), y[i] = rng.uniform(0, 450);
  for (int round = 0; round < 2000; ++round) {  // small moves, like robots between steps
    for (int i = 0; i < G * N; ++i) x[i] += rng.uniform(-1.3, 1.3), y[i] += rng.uniform(-1.3, 1.3);
    check("moving", round);
  }
  for (int round = 0; round < 500; ++round) {  // fresh sets in small and large boxes
    const double side = round % 2 ? 30.0 : 450.0;
    for (int i = 0; i < G * N; ++i) x[i] = rng.uniform(0, side), y[i] = rng.uniform(0, side);
    check("fresh", round);
  }
  // Degenerate: collinear, duplicated, all equal, vertical line, grid (many collinear hull points).
  for (int i = 0; i < G * N; ++i) x[i] = 3.0 * (i % N), y[i] = 2.0 * (i % N);
  check("collinear", 0);
  for (int i = 0; i < G * N; ++i) x[i] = (i % 3) * 10.0, y[i] = 5.0;
  check("duplicates", 0);
  for (int i = 0; i < G * N; ++i) x[i] = 7.0, y[i] = 7.0;
  check("all equal", 0);
  for (int i = 0; i < G * N; ++i) x[i] = 1.0, y[i] = (i * 7) % 25;
  check("vertical", 0);
  for (int i = 0; i < G * N; ++i) x[i] = (i % 5) * 7.4, y[i] = ((i / 5) % 5) * 7.4;
  check("grid", 0);
}

TEST(DiameterTracker, SmallGroups) {
  for (int n : {1, 2, 3}) {
    sim::DiameterTracker tr;
    tr.init(2, n);
    sim::Rng rng(static_cast<uint64_t>(n), sim::Stream::placement);
    std::vector<double> x(2 * n), y(2 * n);
    for (int round = 0; round < 200; ++round) {
      for (int i = 0; i < 2 * n; ++i) x[i] = rng.uniform(0, 100), y[i] = rng.uniform(0, 100);
      double ref = 0;
      for (int k = 0; k < 2; ++k) ref += sim::group_diameter_all_pairs(x, y, k * n, n);
      ASSERT_EQ(tr.total(x, y), ref) << "n=" << n;
    }
  }
}

// The one finiteness rule over a real run: empty while every metric is finite, and the first
// spoiled metric named as the wire names it, for each kind of metric.
TEST(NonFiniteMetric, NamesTheFirstSpoiledMetric) {
  sim::Scenario sc = simtest::quiet_scenario(2, 3, 100);
  sc.duration = 2;
  sim::RunOptions options;
  options.series_every = 1;
  const sim::RunResult real = sim::run(sc, 5, options);
  ASSERT_EQ(real.series.size(), 3u);
  EXPECT_EQ(sim::non_finite_metric(real), "");
  const double nan = std::nan(""), inf = INFINITY;
  const std::vector<std::pair<void (*)(sim::RunResult&, double), std::string>> cases = {
      {[](sim::RunResult& r, double v) { r.cost = v; }, "field 'cost'"},
      {[](sim::RunResult& r, double v) { r.final.u = v; }, "field 'u'"},
      {[](sim::RunResult& r, double v) { r.final.pc = v; }, "field 'pc'"},
      {[](sim::RunResult& r, double v) { r.final.d_groups[1] = v; }, "field 'd_groups' value 1"},
      {[](sim::RunResult& r, double v) { r.final.pc_groups[0] = v; }, "field 'pc_groups' value 0"},
      {[](sim::RunResult& r, double v) { r.series[2].d = v; }, "series row 2 field 'd'"},
      {[](sim::RunResult& r, double v) { r.series[1].pc_groups[1] = v; },
       "series row 1 field 'pc_groups' value 1"},
      // Two spoiled: the first in the order cost, d, u, pc, groups, series is named.
      {[](sim::RunResult& r, double v) { r.series[0].u = v, r.final.d = v; }, "field 'd'"},
  };
  for (const auto& [spoil, where] : cases) {
    for (double bad : {nan, inf, -inf}) {
      sim::RunResult r = real;
      spoil(r, bad);
      EXPECT_EQ(sim::non_finite_metric(r), where) << bad;
    }
  }
}

}  // namespace
