// Fast path vs oracle: broad-phase contacts and the grid-walking sensor must give the
// same state as plain all-pairs contacts and the every-disc sensor, bit for bit, every step.

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "sim/rng.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::same_bits;

// Steps both worlds in lockstep and compares the whole state after every step.
void lockstep(sim::World& fast, sim::World& oracle, int steps, const char* what) {
  SCOPED_TRACE(what);
  for (int k = 1; k <= steps; ++k) {
    fast.step();
    oracle.step();
    ASSERT_TRUE(same_bits(fast.x(), oracle.x())) << "x differs after step " << k;
    ASSERT_TRUE(same_bits(fast.y(), oracle.y())) << "y differs after step " << k;
    ASSERT_TRUE(same_bits(fast.heading_cos(), oracle.heading_cos())) << "heading, step " << k;
    ASSERT_TRUE(same_bits(fast.heading_sin(), oracle.heading_sin())) << "heading, step " << k;
    ASSERT_TRUE(same_bits(fast.readings(), oracle.readings())) << "readings, step " << k;
    ASSERT_TRUE(same_bits(fast.wheel_left(), oracle.wheel_left())) << "wheels, step " << k;
    ASSERT_TRUE(same_bits(fast.wheel_right(), oracle.wheel_right())) << "wheels, step " << k;
  }
  const sim::Counters& c = fast.counters();
  std::printf(
      "[measured] %s: %d steps, rebuilds=%llu fallbacks=%llu overflows=%llu "
      "sensor_exact_tests=%llu\n",
      what, steps, static_cast<unsigned long long>(c.pair_list_rebuilds),
      static_cast<unsigned long long>(c.contact_fallbacks),
      static_cast<unsigned long long>(c.pair_list_overflows),
      static_cast<unsigned long long>(c.sensor_exact_tests));
}

TEST(Oracle, PaperRun) {
  const sim::Scenario paper;
  sim::World fast(paper, 1, sim::Engine::fast), oracle(paper, 1, sim::Engine::oracle);
  ASSERT_TRUE(same_bits(fast.x(), oracle.x()));  // placement is shared
  ASSERT_TRUE(same_bits(fast.readings(), oracle.readings()));
  lockstep(fast, oracle, 3000, "paper run, seed 1");
  EXPECT_GT(fast.counters().pair_list_rebuilds, 0u);
}

TEST(Oracle, PaperRunWithBollards) {
  sim::Scenario s;
  s.bollards = true;
  s.groups = 5, s.robots_per_group = 15;
  sim::World fast(s, 2, sim::Engine::fast), oracle(s, 2, sim::Engine::oracle);
  lockstep(fast, oracle, 2000, "5 x 15 with bollards, seed 2");
}

// A jammed crowd: 324 robots on an 18 × 18 lattice (pitch 7.45 cm, 0.05 cm gaps) in a 140 cm
// arena, everyone driving at the centre at full speed. Movement bounds grow fast, so the pair
// list must be rebuilt many times.
TEST(Oracle, JammedCrowdRebuilds) {
  sim::Scenario s = simtest::quiet_scenario(3, 108, 140);
  s.controller = simtest::constant_controller(1, 1);
  const auto poses = simtest::inward_lattice(18, 7.45, 140);
  sim::World fast(s, 1, poses, sim::Engine::fast), oracle(s, 1, poses, sim::Engine::oracle);
  lockstep(fast, oracle, 300, "jammed crowd of 324");
  EXPECT_GT(fast.counters().pair_list_rebuilds, 5u);
}

// Heavily overlapping starts: 200 robots dropped at random in a 70 cm arena (overlapping by
// centimetres), paper controller. The first sub-steps move robots by several cm in one pass, more
// than the 2 cm margin, which forces the all-pairs fallback.
TEST(Oracle, OverlappingCrowdFallsBack) {
  sim::Scenario s;
  s.groups = 2, s.robots_per_group = 100, s.arena = 70;
  std::vector<sim::Pose> poses;
  sim::Rng rng(77, sim::Stream::placement);
  for (int i = 0; i < 200; ++i)
    poses.push_back({rng.uniform(3.7, 66.3), rng.uniform(3.7, 66.3), rng.uniform(-3.14, 3.14)});
  sim::World fast(s, 6, poses, sim::Engine::fast), oracle(s, 6, poses, sim::Engine::oracle);
  lockstep(fast, oracle, 300, "overlapping crowd of 200");
  EXPECT_GT(fast.counters().contact_fallbacks, 0u);
  EXPECT_GT(fast.counters().pair_list_rebuilds, 0u);
}

// Several ordinary seeds and sizes, including the large sparse world where the sensor's grid walk
// goes far.
TEST(Oracle, AssortedScenarios) {
  struct Case {
    int groups, n;
    double arena;
    bool bollards;
    uint64_t seed;
    int steps;
  } cases[] = {{3, 10, 200, false, 3, 2000},
               {1, 20, 200, false, 4, 2000},
               {4, 75, 900, true, 5, 150},
               {3, 40, 150, false, 6, 500}};
  for (const Case& c : cases) {
    sim::Scenario s;
    s.groups = c.groups, s.robots_per_group = c.n, s.arena = c.arena, s.bollards = c.bollards;
    sim::World fast(s, c.seed, sim::Engine::fast), oracle(s, c.seed, sim::Engine::oracle);
    const std::string what = std::to_string(c.groups) + "x" + std::to_string(c.n) + " in " +
                             std::to_string(static_cast<int>(c.arena)) + " cm";
    lockstep(fast, oracle, c.steps, what.c_str());
  }
}

}  // namespace
