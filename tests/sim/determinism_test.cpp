// Determinism (docs/design.md, "Determinism"): a job (scenario, controller, seed) gives
// bit-identical results; the duration never changes what happens earlier; threads running other
// jobs change nothing.

#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <vector>

#include "sim/run.h"
#include "sim/version.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Every field of two results, bit for bit.
void expect_identical(const sim::RunResult& a, const sim::RunResult& b, const char* what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(same(a.cost, b.cost)) << a.cost << " vs " << b.cost;
  EXPECT_TRUE(same(a.final.d, b.final.d));
  EXPECT_TRUE(same(a.final.u, b.final.u));
  EXPECT_TRUE(same(a.final.pc, b.final.pc));
  EXPECT_TRUE(same(a.final.d_groups, b.final.d_groups));
  EXPECT_TRUE(same(a.final.u_groups, b.final.u_groups));
  EXPECT_TRUE(same(a.final.pc_groups, b.final.pc_groups));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.sim_version, b.sim_version);
  ASSERT_EQ(a.series.size(), b.series.size());
  for (size_t k = 0; k < a.series.size(); ++k) {
    EXPECT_TRUE(same(a.series[k].t, b.series[k].t) && same(a.series[k].d, b.series[k].d) &&
                same(a.series[k].u, b.series[k].u) && same(a.series[k].pc, b.series[k].pc) &&
                same(a.series[k].pc_groups, b.series[k].pc_groups))
        << "series row " << k;
  }
  EXPECT_EQ(a.counters.pair_list_rebuilds, b.counters.pair_list_rebuilds);
  EXPECT_EQ(a.counters.contact_fallbacks, b.counters.contact_fallbacks);
  EXPECT_EQ(a.counters.pair_list_overflows, b.counters.pair_list_overflows);
  EXPECT_EQ(a.counters.sensor_exact_tests, b.counters.sensor_exact_tests);
}

sim::Scenario small_scenario() {  // 3 × 10 in 200 cm, 300 s: a quick but busy job
  sim::Scenario s;
  s.groups = 3, s.robots_per_group = 10, s.arena = 200, s.duration = 300;
  return s;
}

TEST(Determinism, SameSeedIdenticalResult) {
  const sim::Scenario paper;  // the paper's run: 3 × 25, 450 cm, 2400 s
  sim::RunOptions opt;
  opt.series_every = 10;
  const sim::RunResult a = sim::run(paper, 1, opt), b = sim::run(paper, 1, opt);
  expect_identical(a, b, "paper run, seed 1");
  EXPECT_EQ(a.steps, 24000);
  EXPECT_EQ(a.seed, 1u);
  EXPECT_EQ(a.sim_version, sim::kSimVersion);
  EXPECT_EQ(a.series.size(), 241u);
  // A different seed is a different job.
  const sim::RunResult c = sim::run(small_scenario(), 1), d = sim::run(small_scenario(), 2);
  EXPECT_FALSE(same(c.cost, d.cost));
}

TEST(Determinism, EnginesGiveTheSameResult) {
  sim::RunOptions fast, oracle;
  fast.series_every = oracle.series_every = 10;
  oracle.engine = sim::Engine::oracle;
  sim::RunResult a = sim::run(small_scenario(), 4, fast), b = sim::run(small_scenario(), 4, oracle);
  b.counters = a.counters;  // the slow-path counters belong to the fast engine only
  expect_identical(a, b, "fast vs oracle");
}

// The 1200 s run is the first half of the 2400 s run: same series rows up to 1200 s, the same
// state at 1200 s; the cost of the first half can be rebuilt from nothing but that prefix.
TEST(Determinism, ShorterRunIsAPrefix) {
  sim::Scenario s1200, s2400;
  s1200.duration = 1200;
  sim::RunOptions opt;
  opt.series_every = 10;
  const sim::RunResult a = sim::run(s1200, 3, opt), b = sim::run(s2400, 3, opt);
  ASSERT_EQ(a.series.size(), 121u);
  ASSERT_EQ(b.series.size(), 241u);
  for (size_t k = 0; k < a.series.size(); ++k) {
    ASSERT_TRUE(same(a.series[k].d, b.series[k].d) && same(a.series[k].u, b.series[k].u) &&
                same(a.series[k].pc, b.series[k].pc) &&
                same(a.series[k].pc_groups, b.series[k].pc_groups))
        << "row " << k << " (t = " << a.series[k].t << ")";
  }
  EXPECT_TRUE(same(a.final.d, b.series[120].d));
  EXPECT_TRUE(same(a.final.u, b.series[120].u));
  EXPECT_TRUE(same(a.final.pc, b.series[120].pc));
  // The worlds themselves (a smaller job): the state after 6000 steps does not depend on the
  // duration asked for.
  sim::Scenario w600 = small_scenario(), w1200 = small_scenario();
  w600.duration = 600, w1200.duration = 1200;
  sim::World w1(w600, 3), w2(w1200, 3);
  for (int k = 0; k < 6000; ++k) w1.step(), w2.step();
  EXPECT_TRUE(simtest::same_bits(w1.x(), w2.x()));
  EXPECT_TRUE(simtest::same_bits(w1.y(), w2.y()));
  EXPECT_TRUE(simtest::same_bits(w1.heading_cos(), w2.heading_cos()));
  EXPECT_TRUE(simtest::same_bits(w1.readings(), w2.readings()));
  const sim::RunResult r600 = sim::run(w600, 3);
  const sim::Snapshot s = sim::snapshot(w1);
  EXPECT_TRUE(same(s.d, r600.final.d));
  EXPECT_TRUE(same(s.pc, r600.final.pc));
}

// The placement stream is separate from the motor-noise stream: the initial poses do not depend
// on the noise level, the controller or the duration, only on (arena, counts, seed).
TEST(Determinism, PlacementDoesNotDependOnNoiseOrController) {
  sim::Scenario a = small_scenario(), b = small_scenario();
  b.motor_noise = 0.0;
  b.controller = simtest::constant_controller(1, 1);
  b.duration = 2400;
  const sim::World wa(a, 8), wb(b, 8);
  EXPECT_TRUE(simtest::same_bits(wa.x(), wb.x()));
  EXPECT_TRUE(simtest::same_bits(wa.y(), wb.y()));
  EXPECT_TRUE(simtest::same_bits(wa.heading_cos(), wb.heading_cos()));
  const sim::World wc(a, 9);
  EXPECT_FALSE(simtest::same_bits(wa.x(), wc.x()));
}

// Results do not depend on how many simulations run at once: 8 jobs run one by one, then on 2
// and 8 threads at once (each thread runs whole jobs), must agree bit for bit.
TEST(Determinism, IndependentOfParallelThreads) {
  const sim::Scenario s = small_scenario();
  sim::RunOptions opt;
  opt.series_every = 30;
  const int jobs = 8;
  std::vector<sim::RunResult> serial(jobs);
  for (int k = 0; k < jobs; ++k) serial[k] = sim::run(s, static_cast<uint64_t>(k + 1), opt);
  for (int threads : {2, 8}) {
    std::vector<sim::RunResult> par(jobs);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (int k = t; k < jobs; k += threads)
          par[k] = sim::run(s, static_cast<uint64_t>(k + 1), opt);
      });
    }
    for (auto& th : pool) th.join();
    for (int k = 0; k < jobs; ++k) {
      const std::string what = std::to_string(threads) + " threads, job " + std::to_string(k);
      expect_identical(serial[k], par[k], what.c_str());
    }
  }
}

}  // namespace
