#include "sim/run.h"

#include <cmath>
#include <string>
#include <utility>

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

namespace {

std::string non_finite_in(const std::string& where, const std::vector<double>& values) {
  for (size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) return where + " value " + std::to_string(k);
  }
  return {};
}

}  // namespace

std::string non_finite_metric(const RunResult& result) {
  const Snapshot& f = result.final;
  for (const auto& [name, value] : {std::pair{"cost", result.cost}, std::pair{"d", f.d},
                                    std::pair{"u", f.u}, std::pair{"pc", f.pc}}) {
    if (!std::isfinite(value)) return std::string("field '") + name + "'";
  }
  for (const auto& [name, values] :
       {std::pair{"d_groups", &f.d_groups}, std::pair{"u_groups", &f.u_groups},
        std::pair{"pc_groups", &f.pc_groups}}) {
    std::string where = non_finite_in(std::string("field '") + name + "'", *values);
    if (!where.empty()) return where;
  }
  for (size_t k = 0; k < result.series.size(); ++k) {
    const SeriesRow& row = result.series[k];
    const std::string field = "series row " + std::to_string(k) + " field '";
    for (const auto& [name, value] :
         {std::pair{"d", row.d}, std::pair{"u", row.u}, std::pair{"pc", row.pc}}) {
      if (!std::isfinite(value)) return field + name + "'";
    }
    std::string where = non_finite_in(field + "pc_groups'", row.pc_groups);
    if (!where.empty()) return where;
  }
  return {};
}

}  // namespace swarmgrid::sim
