// Behaviour over many seeds: a 200 cm arena, no bollards, seeds 1–10,
// medians (the mean of the 5th and 6th of the 10 sorted values). The reference figures in the
// comments come from the reference simulator the task was specified with. The medians measured here
// are printed as "[measured]" lines.

#include <gtest/gtest.h>

#include <cstdio>
#include <thread>
#include <vector>

#include "sim/run.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::median;

struct Medians {
  double pc = 0, cost = 0, worst_pc = 1;
};

sim::Scenario arena200(int groups, int n, double duration, sim::Controller c) {
  sim::Scenario s;
  s.groups = groups, s.robots_per_group = n, s.arena = 200, s.duration = duration;
  s.bollards = false;
  s.controller = c;
  return s;
}

// Runs seeds 1..10 on two threads (the machine's cores); results do not depend on threads.
Medians run_seeds(const sim::Scenario& s, const char* name) {
  const int seeds = 10;
  std::vector<sim::RunResult> r(seeds);
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t) {
    pool.emplace_back([&, t] {
      for (int k = t; k < seeds; k += 2) r[k] = sim::run(s, static_cast<uint64_t>(k + 1));
    });
  }
  for (auto& th : pool) th.join();
  std::vector<double> pc, cost;
  Medians m;
  std::printf("[measured] %s:", name);
  for (const auto& x : r) {
    pc.push_back(x.final.pc), cost.push_back(x.cost);
    m.worst_pc = std::min(m.worst_pc, x.final.pc);
    std::printf(" %.3f", x.final.pc);
  }
  m.pc = median(pc), m.cost = median(cost);
  std::printf("\n[measured] %s: median pc %.4f (worst %.4f), median cost %.6g\n", name, m.pc,
              m.worst_pc, m.cost);
  return m;
}

sim::Controller paper() {
  return sim::Controller{};
}
sim::Controller with_i2(double vl2, double vr2) {
  sim::Controller c;
  c.vl2 = vl2, c.vr2 = vr2;
  return c;
}

// Reference: median 1.0, worst seed 0.97.
TEST(Behaviour, Paper3x10ClustersBy1200s) {
  const Medians m = run_seeds(arena200(3, 10, 1200, paper()), "3x10 paper, 1200 s");
  EXPECT_GE(m.pc, 0.9);
}

// Reference: median pc 0.30, cost 4.4× the paper controller's.
TEST(Behaviour, SpinOnI2FailsAndCostsMore) {
  const Medians p = run_seeds(arena200(3, 10, 1200, paper()), "3x10 paper, 1200 s");
  const Medians m = run_seeds(arena200(3, 10, 1200, with_i2(-1, 1)), "3x10 (vl2,vr2)=(-1,1)");
  std::printf("[measured] cost ratio (-1,1)/paper = %.3f\n", m.cost / p.cost);
  EXPECT_LE(m.pc, 0.6);
  EXPECT_GE(m.cost, 2.5 * p.cost);
}

// Reference: cost 3.5× the paper controller's.
TEST(Behaviour, StraightOnI2CostsMore) {
  const Medians p = run_seeds(arena200(3, 10, 1200, paper()), "3x10 paper, 1200 s");
  const Medians m = run_seeds(arena200(3, 10, 1200, with_i2(1, 1)), "3x10 (vl2,vr2)=(1,1)");
  std::printf("[measured] cost ratio (1,1)/paper = %.3f\n", m.cost / p.cost);
  EXPECT_GE(m.cost, 2 * p.cost);
}

// Reference: 1.0 on every seed.
TEST(Behaviour, OneGroupPaperClustersBy600s) {
  const Medians m = run_seeds(arena200(1, 20, 600, paper()), "1x20 paper, 600 s");
  EXPECT_GE(m.pc, 0.95);
}

// Reference: median 0.40.
TEST(Behaviour, OneGroupStraightAheadDoesNotCluster) {
  const Medians m =
      run_seeds(arena200(1, 20, 1200, simtest::constant_controller(1, 1)), "1x20 all +1, 1200 s");
  EXPECT_LE(m.pc, 0.6);
}

}  // namespace
