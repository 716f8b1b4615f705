// Simulator speed: one paper run, one 5 x 30 run with bollards, and the paper's density at
// 75..600 robots.
//   build/bench/sim_bench --benchmark_counters_tabular=true
// Single-threaded; run it on an otherwise idle machine.
#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/run.h"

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

}  // namespace

BENCHMARK_MAIN();
