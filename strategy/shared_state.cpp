#include "strategy/shared_state.h"

#include <cmath>
#include <stdexcept>

#include "strategy/method_params.h"
#include "strategy/state_json.h"

namespace swarmgrid::strategy::detail {

using nlohmann::json;

SharedState make_shared_state(const json& method, const Box& box, const SeedRange& seeds) {
  if (!method.is_object()) throw std::invalid_argument("method must be a JSON object.");
  if (!method.contains("name") || !method["name"].is_string()) {
    throw std::invalid_argument("method key name must be a string (cmaes, race or random).");
  }
  if (box.dim() < 1 || box.hi.size() != box.lo.size()) {
    throw std::invalid_argument("the search space must have at least one dimension.");
  }
  for (int i = 0; i < box.dim(); ++i) {
    if (!(std::isfinite(box.lo[i]) && std::isfinite(box.hi[i]) && box.lo[i] < box.hi[i])) {
      throw std::invalid_argument("space[" + std::to_string(i) + "] needs finite min < max.");
    }
  }
  if (box.decimals < -1 || box.decimals > 15) {
    throw std::invalid_argument("the search space's decimals must be between 0 and 15.");
  }
  SharedState state;
  state.method = method["name"].get<std::string>();
  state.params = method;
  state.box = box;
  state.seeds = seeds;
  if (!method.contains("budget") || !method["budget"].is_number_integer() ||
      method["budget"].get<int64_t>() < 1 || method["budget"].get<int64_t>() > kMaxBudget) {
    throw std::invalid_argument(
        "method key budget must be a whole number of simulations from 1 to 10000000.");
  }
  state.budget = method["budget"].get<int64_t>();
  const int64_t seed = int_param(state.params, "seed", 1, 0, INT64_MAX);
  state.rng = numeric::Rng(static_cast<uint64_t>(seed));
  if (seeds.count < static_cast<uint64_t>(state.budget)) {
    throw std::invalid_argument("the seed range holds " + std::to_string(seeds.count) +
                                " seeds, fewer than the budget of " + std::to_string(state.budget) +
                                " simulations.");
  }
  if (seeds.first > UINT64_MAX - seeds.count) {
    throw std::invalid_argument("the seed range runs past the largest 64-bit seed.");
  }
  return state;
}

json shared_state_to_json(const SharedState& c) {
  return {{"method", c.method},
          {"params", c.params},
          {"box",
           {{"lo", doubles_to_json(c.box.lo)},
            {"hi", doubles_to_json(c.box.hi)},
            {"decimals", c.box.decimals}}},
          {"seed_range",
           {{"first", u64_to_json(c.seeds.first)}, {"count", u64_to_json(c.seeds.count)}}},
          {"budget", c.budget},
          {"rng", rng_to_json(c.rng)},
          {"used", c.used},
          {"seeds_taken", u64_to_json(c.seeds_taken)},
          {"next_id", c.next_id},
          {"batch_index", c.batch_index},
          {"finished", c.finished},
          {"pending", c.finished ? json(nullptr) : batch_to_json(c.pending)},
          {"best", incumbent_to_json(c.best)}};
}

SharedState shared_state_from_json(const json& j) {
  SharedState c;
  c.method = j.at("method").get<std::string>();
  c.params = j.at("params");
  c.box.lo = doubles_from_json(j.at("box").at("lo"));
  c.box.hi = doubles_from_json(j.at("box").at("hi"));
  c.box.decimals = j.at("box").at("decimals").get<int>();
  c.seeds.first = u64_from_json(j.at("seed_range").at("first"));
  c.seeds.count = u64_from_json(j.at("seed_range").at("count"));
  c.budget = j.at("budget").get<int64_t>();
  c.rng = rng_from_json(j.at("rng"));
  c.used = j.at("used").get<int64_t>();
  c.seeds_taken = u64_from_json(j.at("seeds_taken"));
  c.next_id = j.at("next_id").get<int64_t>();
  c.batch_index = j.at("batch_index").get<int64_t>();
  c.finished = j.at("finished").get<bool>();
  if (!c.finished) c.pending = batch_from_json(j.at("pending"));
  c.best = incumbent_from_json(j.at("best"));
  return c;
}

json shared_summary(const SharedState& c) {
  return {{"method", c.method},
          {"budget", c.budget},
          {"used", c.used},
          {"finished", c.finished},
          {"best", c.best.id >= 0 ? incumbent_to_json(c.best) : json(nullptr)}};
}

std::vector<uint64_t> take_seeds(SharedState& state, int64_t count) {
  if (state.seeds_taken + static_cast<uint64_t>(count) > state.seeds.count) {
    throw std::logic_error("the strategy ran out of seeds (the range must hold the budget).");
  }
  std::vector<uint64_t> seeds(count);
  for (int64_t i = 0; i < count; ++i) seeds[i] = state.seeds.first + state.seeds_taken++;
  return seeds;
}

void propose(SharedState& state, int64_t generation, std::string phase, std::vector<int64_t> ids,
             std::vector<std::vector<double>> candidates, std::vector<uint64_t> seeds) {
  Batch& b = state.pending;
  b.index = state.batch_index++;
  b.generation = generation;
  b.phase = std::move(phase);
  b.candidate_ids = std::move(ids);
  b.candidates = std::move(candidates);
  b.seeds = std::move(seeds);
}

void accept_costs(SharedState& state, const CostMatrix& costs) {
  if (state.finished) throw std::invalid_argument("the search is finished: no batch is pending.");
  const Batch& b = state.pending;
  if (costs.candidates != static_cast<int64_t>(b.candidates.size()) ||
      costs.seeds != static_cast<int64_t>(b.seeds.size()) ||
      costs.costs.size() != b.candidates.size() * b.seeds.size()) {
    throw std::invalid_argument("batch " + std::to_string(b.index) + " needs a " +
                                std::to_string(b.candidates.size()) + " x " +
                                std::to_string(b.seeds.size()) + " cost matrix.");
  }
  for (double c : costs.costs) {
    if (!(std::isfinite(c) && c > 0)) {
      throw std::invalid_argument(
          "costs must be finite and positive (the objective is ln of their mean).");
    }
  }
  state.used += b.jobs();
}

}  // namespace swarmgrid::strategy::detail
