#pragma once

// What the three strategies share: the common part of their state, parameter reading, seed
// allocation and the racing engine (used by `race` and by the final race of `cmaes`).

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "strategy/rng.h"
#include "strategy/strategy.h"

namespace swarmgrid::strategy::detail {

// The largest budget a method takes (750 times the paper's grid): it bounds what one batch
// can allocate.
inline constexpr int64_t kMaxBudget = 10'000'000;

struct Common {
  std::string method;
  nlohmann::json params;  // the method object with every default filled in
  Box box;
  SeedRange seeds;
  int64_t budget = 0;
  Rng rng;
  int64_t used = 0;          // simulations of completed batches
  uint64_t seeds_taken = 0;  // seeds handed out so far, from seeds.first on
  int64_t next_id = 0;       // the next candidate id
  int64_t batch_index = 0;   // the index of the next batch proposed
  bool finished = false;
  Batch pending;
  Incumbent best;
};

// Reads the keys every method has (name, budget, seed) and checks the box and the seed range.
Common make_common(const nlohmann::json& method, const Box& box, const SeedRange& seeds);
nlohmann::json common_to_json(const Common& common);
Common common_from_json(const nlohmann::json& json);

// Parameter reading with one-sentence errors; the value (or default) is written back into
// common.params so that state() shows every parameter in force.
int64_t int_param(Common& common, const char* key, int64_t fallback, int64_t min, int64_t max);
double real_param(Common& common, const char* key, double fallback, double min, double max);
// Rejects keys the method does not know.
void check_keys(const nlohmann::json& method, const std::vector<std::string>& known);

std::vector<uint64_t> take_seeds(Common& common, int64_t count);
// Sets common.pending as the next batch (index, ids given) and returns it.
void propose(Common& common, int64_t generation, std::string phase, std::vector<int64_t> ids,
             std::vector<std::vector<double>> candidates, std::vector<uint64_t> seeds);
// Throws std::invalid_argument unless `costs` fits the pending batch and every cost is finite
// and positive; counts the batch's simulations.
void accept_costs(Common& common, const Eigen::MatrixXd& costs);

// A race: candidates run block by block on common fresh seeds; the losers are eliminated.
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
bool propose_block(Race& race, Common& common, int64_t generation, const std::string& phase,
                   int64_t block_seeds);
// Appends the block's costs (already accepted) and, from first_test_blocks blocks on,
// eliminates with race_survivors.
void tell_block(Race& race, const Eigen::MatrixXd& costs, int64_t first_test_blocks,
                double confidence);
// Alive candidate indices, lowest mean cost first (ties: lower index).
std::vector<size_t> race_ranking(const Race& race);
Incumbent race_leader(const Race& race);
// The race for a summary: candidates, survivors (the count, and the best kSurvivorsShown with
// their mean cost and seeds so far), blocks, simulations used of its budget.
nlohmann::json race_summary(const Race& race);
// The part of every summary the common state gives: method, budget, used, finished, incumbent.
nlohmann::json common_summary(const Common& common);

nlohmann::json doubles_to_json(const std::vector<double>& v);
std::vector<double> doubles_from_json(const nlohmann::json& j);
nlohmann::json matrix_to_json(const Eigen::MatrixXd& m);
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j);
nlohmann::json vector_to_json(const Eigen::VectorXd& v);
Eigen::VectorXd vector_from_json(const nlohmann::json& j);

double mean_of_row(const Eigen::MatrixXd& costs, Eigen::Index row);

// The methods: a new one from its method object and the common part, or a restored one.
std::unique_ptr<Strategy> make_random(Common common, const nlohmann::json& method);
std::unique_ptr<Strategy> make_cmaes(Common common, const nlohmann::json& method);
std::unique_ptr<Strategy> make_race(Common common, const nlohmann::json& method);
std::unique_ptr<Strategy> restore_random(const nlohmann::json& state);
std::unique_ptr<Strategy> restore_cmaes(const nlohmann::json& state);
std::unique_ptr<Strategy> restore_race(const nlohmann::json& state);

}  // namespace swarmgrid::strategy::detail
