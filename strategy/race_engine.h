#pragma once

// The racing engine of `race` and of the final race of `cmaes`: candidates run block by block
// on common fresh seeds, and after each block numeric::race_survivors (Friedman's test, or
// Wilcoxon's with two left) eliminates the ones that are worse.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "strategy/shared_state.h"

namespace swarmgrid::strategy::detail {

struct Race {
  std::vector<int64_t> ids;
  std::vector<std::vector<double>> xs;
  std::vector<std::vector<double>> sds;  // sampling sd per candidate (race strategy), or empty
  std::vector<char> alive;
  std::vector<std::vector<double>> costs;  // per candidate, one per race seed while alive
  int64_t blocks = 0;
  int64_t budget = 0;  // simulations this race may use
  int64_t used = 0;
};
nlohmann::json race_to_json(const Race& race);
Race race_from_json(const nlohmann::json& json);
int64_t alive_count(const Race& race);
// Proposes the next block: min(block_seeds, (budget - used) / alive) seeds; false (nothing
// proposed) when not even one seed fits.
bool propose_block(Race& race, SharedState& state, int64_t generation, const std::string& phase,
                   int64_t block_seeds);
// Appends the block's costs (already accepted) and, from first_test_blocks blocks on,
// eliminates with numeric::race_survivors.
void tell_block(Race& race, const CostMatrix& costs, int64_t first_test_blocks, double confidence);
// Alive candidate indices, lowest mean cost first (ties: lower index).
std::vector<size_t> race_ranking(const Race& race);
Incumbent race_leader(const Race& race);
// The race for a summary: candidates, survivors (the count, and the best kSurvivorsShown with
// their mean cost and seeds so far), blocks, simulations used of its budget.
nlohmann::json race_summary(const Race& race);

}  // namespace swarmgrid::strategy::detail
