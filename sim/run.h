#pragma once

#include <cstdint>
#include <string>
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

// The one rule that every metric of a result is a finite number (JSON has no NaN or infinity,
// and one infinite cost would poison every mean): the metrics are cost, d, u, pc, the per-group
// values, and each series row's d, u, pc and per-group pc. Returns where the first one that is
// not finite sits, named as the wire names it ("field 'cost'", "field 'd_groups' value 1",
// "series row 3 field 'pc'", "series row 3 field 'pc_groups' value 0"), or an empty string when
// all are finite. The worker checks it before sending, the coordinator at its door, and the
// store as its last guard before writing.
std::string non_finite_metric(const RunResult& result);

}  // namespace swarmgrid::sim
