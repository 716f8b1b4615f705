// Simulator speed: one paper run, one 5 x 30 run with bollards, the paper's density at
// 75..600 robots, and the contact solve alone on recorded sub-steps of a clustered paper run.
//   build/bench/sim_bench --benchmark_counters_tabular=true
// Single-threaded; run it on an otherwise idle machine.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/contacts.h"
#include "sim/epuck.h"
#include "sim/run.h"
#include "sim/world.h"

namespace {

using swarmgrid::sim::Scenario;

// The paper's grid-search run: 3 groups x 25 robots, 450 cm, 2400 s, best controller.
void BM_PaperRun(benchmark::State& state) {
  const Scenario scenario;
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(swarmgrid::sim::run(scenario, seed++).cost);
  state.counters["s_per_run"] =
      benchmark::Counter(static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperRun)->Unit(benchmark::kMillisecond)->Iterations(5);

// The paper's Fig. 2 and validation's largest world: 5 groups x 30 robots with bollards, 2400 s.
void BM_BollardsRun(benchmark::State& state) {
  Scenario scenario;
  scenario.groups = 5;
  scenario.robots_per_group = 30;
  scenario.bollards = true;
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(swarmgrid::sim::run(scenario, seed++).cost);
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BollardsRun)->Unit(benchmark::kMillisecond)->Iterations(3);

// Robots at the paper's density (75 robots per 450 cm square): the side grows with √robots.
// Reports the cost per robot per simulated second, which should stay flat as robots grow.
void BM_Density(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  Scenario scenario;
  scenario.groups = 3;
  scenario.robots_per_group = robots / 3;
  scenario.arena = 450.0 * std::sqrt(robots / 75.0);
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(swarmgrid::sim::run(scenario, seed++).cost);
  state.counters["ns_per_robot_second"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * robots * scenario.duration * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Density)
    ->Arg(75)
    ->Arg(150)
    ->Arg(300)
    ->Arg(600)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

// The contact solve of one sub-step, on the inputs of 400 consecutive sub-steps of the paper
// run from t = 600 s (clustered), list rebuilds included as they fall. The inputs are the
// world's positions after each sub-step moved on by that robot's v·dt along its heading (the
// next sub-step's kinematics, near enough for timing). Reports ns per sub-step.
void BM_ContactSolve(benchmark::State& state) {
  namespace sim = swarmgrid::sim;
  const Scenario scenario;
  sim::World world(scenario, 1);
  for (int k = 0; k < 6000; ++k) world.step();
  const int n = world.robots(), steps = 400;
  std::vector<std::vector<double>> xs, ys;
  for (int k = 0; k < steps; ++k) {
    std::vector<double> x(world.x().begin(), world.x().end());
    std::vector<double> y(world.y().begin(), world.y().end());
    for (int i = 0; i < n; ++i) {
      const double v =
          0.5 * (world.wheel_left()[i] + world.wheel_right()[i]) * sim::epuck::kPhysicsDt;
      x[i] += v * world.heading_cos()[i];
      y[i] += v * world.heading_sin()[i];
    }
    xs.push_back(std::move(x));
    ys.push_back(std::move(y));
    world.physics_substep();
    if (k % sim::epuck::kPhysicsSubsteps == sim::epuck::kPhysicsSubsteps - 1) {
      world.sense();
      world.control();
    }
  }
  sim::ContactSolver solver;
  solver.init(n, scenario.arena, sim::epuck::kRadius);
  sim::Counters counters;
  std::vector<double> x(n), y(n);
  for (auto _ : state) {
    solver.invalidate();
    for (int k = 0; k < steps; ++k) {
      std::copy(xs[k].begin(), xs[k].end(), x.begin());
      std::copy(ys[k].begin(), ys[k].end(), y.begin());
      solver.solve(x, y, world.bollards(), true, counters);
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["ns_per_substep"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * steps * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ContactSolve)->Unit(benchmark::kMicrosecond)->Iterations(40);

}  // namespace

BENCHMARK_MAIN();
