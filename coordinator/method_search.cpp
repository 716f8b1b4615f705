#include "coordinator/method_search.h"

#include <stdexcept>

namespace swarmgrid::coordinator {

MethodSearch::MethodSearch(Store& store) {
  if (const std::optional<StepRow> last = store.last_step()) {
    strategy_ = strategy::restore_strategy(last->state);
    stored_ = true;
    step_ = last->step;
    first_job_ = last->first_job;
    if (const strategy::Batch* batch = strategy_->pending()) {
      if (batch->jobs() != last->jobs) {
        throw std::runtime_error(store.path() + ": step " + std::to_string(step_) +
                                 " stores a batch of " + std::to_string(last->jobs) +
                                 " jobs but its state proposes " + std::to_string(batch->jobs()) +
                                 ".");
      }
      results_ = strategy::start_results(*batch);
      for (const auto& [job, cost] : store.costs(first_job_, last->jobs)) {
        strategy::record(results_, job - first_job_, cost);
      }
    }
    return;
  }
  const swarmgrid::MethodSearch& search = *store.spec().method_search();
  strategy_ = strategy::make_strategy(search.method, search_box(search),
                                      strategy::SeedRange{search.seed_first, search.seed_count});
}

std::optional<StrategyStep> MethodSearch::start(int64_t next_job) {
  if (!stored_) {
    stored_ = true;
    StrategyStep step = make_step(next_job, 0);
    first_job_ = next_job;
    if (const strategy::Batch* batch = strategy_->pending()) {
      results_ = strategy::start_results(*batch);
    }
    return step;
  }
  if (!finished() && strategy::complete(results_)) return advance(next_job);
  return std::nullopt;
}

std::optional<StrategyStep> MethodSearch::record(int64_t job, double cost, int64_t next_job) {
  if (finished() || job < first_job_ || job >= first_job_ + strategy_->pending()->jobs()) {
    // Not a job of the pending batch: a result that came back again after a restart.
    return std::nullopt;
  }
  strategy::record(results_, job - first_job_, cost);
  if (!strategy::complete(results_)) return std::nullopt;
  return advance(next_job);
}

std::optional<StrategyStep> MethodSearch::advance(int64_t next_job) {
  const auto known = strategy_->state().at("next_id").get<int64_t>();
  strategy_->tell(strategy::cost_matrix(results_));
  ++step_;
  first_job_ = next_job;
  if (const strategy::Batch* batch = strategy_->pending()) {
    results_ = strategy::start_results(*batch);
  } else {
    results_ = {};
  }
  return make_step(next_job, known);
}

StrategyStep MethodSearch::make_step(int64_t next_job, int64_t known_candidates) {
  StrategyStep step;
  step.step = step_;
  step.state = strategy_->state();
  step.finished = finished();
  step.simulations_used = strategy_->simulations_used();
  step.best_candidate = strategy_->best().id;
  const strategy::Batch* batch = strategy_->pending();
  if (!batch) return step;
  std::vector<std::vector<Value>> values;
  for (const auto& x : batch->candidates) {
    std::vector<Value> v;
    for (double coordinate : x) v.push_back(Value::of(Decimal::from_double(coordinate)));
    values.push_back(std::move(v));
  }
  for (size_t c = 0; c < batch->candidates.size(); ++c) {
    if (batch->candidate_ids[c] < known_candidates) continue;  // already stored (a race's elite)
    step.candidates.push_back(
        {batch->candidate_ids[c], step_, batch->generation, batch->phase, values[c]});
  }
  int64_t id = next_job;
  for (size_t c = 0; c < batch->candidates.size(); ++c) {
    for (uint64_t seed : batch->seeds) {
      step.jobs.push_back(Job{id++, values[c], seed});
      step.job_candidates.push_back(batch->candidate_ids[c]);
    }
  }
  return step;
}

}  // namespace swarmgrid::coordinator
