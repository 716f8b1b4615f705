#pragma once

// The part of the state every method has: its parameters, box, seed range and budget, its
// generator, the counters of simulations, seeds, candidate ids and batches, the pending batch
// and the incumbent; and the steps every method takes with it (read a method object, hand out
// seeds, propose a batch, accept a batch's costs, write and read it as JSON).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "numeric/rng.h"
#include "strategy/strategy.h"

namespace swarmgrid::strategy::detail {

// The largest budget a method takes (750 times the paper's grid): it bounds what one batch
// can allocate.
inline constexpr int64_t kMaxBudget = 10'000'000;

struct SharedState {
  std::string method;
  nlohmann::json params;  // the method object with every default filled in
  Box box;
  SeedRange seeds;
  int64_t budget = 0;
  numeric::Rng rng{0};       // seeded from the method's "seed" by make_shared_state
  int64_t used = 0;          // simulations of completed batches
  uint64_t seeds_taken = 0;  // seeds handed out so far, from seeds.first on
  int64_t next_id = 0;       // the next candidate id
  int64_t batch_index = 0;   // the index of the next batch proposed
  bool finished = false;
  Batch pending;
  Incumbent best;
};

// Reads the keys every method has (name, budget, seed) and checks the box and the seed range.
SharedState make_shared_state(const nlohmann::json& method, const Box& box, const SeedRange& seeds);
nlohmann::json shared_state_to_json(const SharedState& state);
SharedState shared_state_from_json(const nlohmann::json& json);
// The part of every summary the shared state gives: method, budget, used, finished, incumbent.
nlohmann::json shared_summary(const SharedState& state);

std::vector<uint64_t> take_seeds(SharedState& state, int64_t count);
// Sets state.pending as the next batch (index, ids given).
void propose(SharedState& state, int64_t generation, std::string phase, std::vector<int64_t> ids,
             std::vector<std::vector<double>> candidates, std::vector<uint64_t> seeds);
// Throws std::invalid_argument unless `costs` fits the pending batch and every cost is finite
// and positive; counts the batch's simulations.
void accept_costs(SharedState& state, const CostMatrix& costs);

}  // namespace swarmgrid::strategy::detail
