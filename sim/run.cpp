#include "sim/run.h"

#include <cmath>
#include <string>

#include "sim/version.h"

namespace swarmgrid::sim {

RunResult run(const Scenario& scenario, uint64_t seed, const RunOptions& options) {
  int64_t every = 0;  // series interval in control steps
  if (options.series_every != 0) {
    const double steps = options.series_every / epuck::kControlPeriod;
    every = std::llround(steps);
    if (!(options.series_every > 0) || every < 1 ||
        std::fabs(steps - static_cast<double>(every)) > 1e-6)
      throw ScenarioError("the series interval must be a positive whole number of 0.1 s periods.");
  }
  World world(scenario, seed, options.engine);
  DiameterTracker diameter;
  diameter.init(scenario.groups, scenario.robots_per_group);

  RunResult result;
  result.seed = seed;
  result.sim_version = kSimVersion;
  result.steps = scenario.steps();
  auto sample = [&] {
    const Snapshot s = snapshot(world);
    result.series.push_back({world.time(), s.d, s.u, s.pc, s.pc_groups});
  };
  if (every > 0) {
    result.series.reserve(static_cast<size_t>(result.steps / every + 1));
    sample();
  }
  double cost = 0;  // U = Σ_{t=1..T} t·d(t), d taken after the physics of step t
  for (int64_t t = 1; t <= result.steps; ++t) {
    world.step();
    cost += static_cast<double>(t) * diameter.total(world.x(), world.y());
    if (every > 0 && t % every == 0) sample();
  }
  result.cost = cost;
  result.final = snapshot(world);
  result.counters = world.counters();
  return result;
}

}  // namespace swarmgrid::sim
