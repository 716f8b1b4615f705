#pragma once

#include <cstdint>
#include <vector>

#include "sim/metrics.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace swarmgrid::sim {

struct SeriesRow {
  double t = 0;  // simulated seconds
  double d = 0, u = 0, pc = 0;
  std::vector<double> pc_groups;
};

struct RunOptions {
  double series_every = 0;  // simulated seconds between series rows (t = 0 included); 0: none
  Engine engine = Engine::fast;
};

// What one job produces. cost is U = Σ_{t=1..T} t·d(t); d, u, pc and the per-group values are
// taken at the end of the run.
struct RunResult {
  double cost = 0;
  Snapshot final;
  int64_t steps = 0;
  uint64_t seed = 0;
  int sim_version = 0;
  std::vector<SeriesRow> series;
  Counters counters;
};

// Runs one job to its end. Throws ScenarioError for a scenario that cannot be built.
RunResult run(const Scenario& scenario, uint64_t seed, const RunOptions& options = {});

}  // namespace swarmgrid::sim
