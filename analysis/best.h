#pragma once

// The best candidates of a search: `swarmgrid query best`.

#include <cstdint>
#include <optional>

#include "analysis/table.h"
#include "sim/scenario.h"
#include "store/store.h"

namespace swarmgrid {

// The best candidates, lowest mean cost first, at most `top` rows (0: all), only those with at
// least `min_n` results. A method search gives one row per candidate: candidate, the space's
// columns, generation, phase, n, mean_cost, ln_mean_cost, sem_cost (null when n = 1) and
// strategy_best (1 for the strategy's current answer, the candidate its last stored state
// names; 0 otherwise). A grid gives its cells the same way (candidate, generation and phase
// null; strategy_best 0). A method search's costs are summed in job order, so its figures do
// not depend on the order results were committed in.
Table query_best(Store& store, int64_t top, int64_t min_n = 1);

// A method search's answer (the strategy_best candidate) as the controller its jobs run: the
// base scenario's controller with the candidate's values. Unset before the first completed
// batch.
std::optional<sim::Controller> method_best_controller(Store& store);

}  // namespace swarmgrid
