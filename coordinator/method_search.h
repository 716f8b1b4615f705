#pragma once

// A method search inside the coordinator: it owns the strategy (strategy/strategy.h), turns each
// batch the strategy proposes into jobs, collects the costs of the batch being run in job order
// whatever order they arrive in, and, when the batch is complete, tells the strategy and
// returns the next step for the store. The store holds the strategy's state after every
// completed batch (strategy_states), so a coordinator restarted on the file, even after kill -9,
// rebuilds the strategy from the last stored state and the stored costs of that batch, and goes
// on with exactly the proposals an undisturbed run makes.

#include <cstdint>
#include <memory>
#include <optional>

#include "store/store.h"
#include "strategy/strategy.h"

namespace swarmgrid::coordinator {

class MethodSearch {
 public:
  // From a store of a method search (before it moves to the writer thread): the last stored
  // step and its batch's stored costs, or a new strategy when the store has no step yet. Keeps
  // no reference to the store, which then moves to the writer.
  explicit MethodSearch(Store& store);

  // The step to commit at start: the first batch of a new search, or the next one when the
  // stored batch was already complete (the coordinator stopped between its last result and
  // the next step). `next_job` is the store id of the next new job.
  std::optional<StrategyStep> start(int64_t next_job);
  // A result of job `job` (a store id); the next step when it completes the batch.
  std::optional<StrategyStep> record(int64_t job, double cost, int64_t next_job);

  bool finished() const { return strategy_->pending() == nullptr; }
  const strategy::Strategy& strategy() const { return *strategy_; }

 private:
  std::optional<StrategyStep> advance(int64_t next_job);
  StrategyStep make_step(int64_t next_job, int64_t known_candidates);

  std::unique_ptr<strategy::Strategy> strategy_;
  bool stored_ = false;    // the current step is in the store
  int64_t step_ = 0;       // completed batches
  int64_t first_job_ = 0;  // store id of the pending batch's first job
  strategy::BatchResults results_;
};

}  // namespace swarmgrid::coordinator
