// A method search's convergence: the strategy's incumbent after every completed batch, with
// the results it had then.

#include "store/statement.h"
#include "store/store.h"

namespace swarmgrid {

using namespace store_sql;

std::vector<ConvergenceStep> Store::convergence_steps() {
  std::vector<ConvergenceStep> out;
  if (!spec_.method_search()) return out;
  // Step k's state was committed when batches 0 … k−1 had completed, so the incumbent's costs
  // at that step are its results from jobs of those batches, in job order.
  Statement steps(db_,
                  "SELECT step, simulations_used, best_candidate FROM strategy_states "
                  "WHERE step > 0 AND best_candidate IS NOT NULL ORDER BY step");
  Statement costs(db_,
                  "SELECT r.cost FROM jobs j JOIN results r ON r.job_id = j.id "
                  "WHERE j.candidate = ?1 AND j.batch < ?2 ORDER BY j.id");
  while (steps.step()) {
    ConvergenceStep s;
    s.step = steps.col_int(0);
    s.simulations_used = steps.col_int(1);
    s.best_candidate = steps.col_int(2);
    costs.reset();
    costs.bind(1, s.best_candidate).bind(2, s.step);
    while (costs.step()) s.costs.push_back(costs.col_double(0));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace swarmgrid
