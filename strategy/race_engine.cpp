#include "strategy/race_engine.h"

#include <algorithm>
#include <numeric>

#include "numeric/stats.h"
#include "strategy/state_json.h"

namespace swarmgrid::strategy::detail {

using nlohmann::json;

json race_to_json(const Race& r) {
  json xs = json::array(), sds = json::array(), costs = json::array();
  for (const auto& x : r.xs) xs.push_back(doubles_to_json(x));
  for (const auto& s : r.sds) sds.push_back(doubles_to_json(s));
  for (const auto& c : r.costs) costs.push_back(doubles_to_json(c));
  std::vector<int> alive(r.alive.begin(), r.alive.end());
  return {{"ids", r.ids},   {"xs", xs},           {"sds", sds},         {"alive", alive},
          {"costs", costs}, {"blocks", r.blocks}, {"budget", r.budget}, {"used", r.used}};
}

Race race_from_json(const json& j) {
  Race r;
  r.ids = j.at("ids").get<std::vector<int64_t>>();
  for (const auto& x : j.at("xs")) r.xs.push_back(doubles_from_json(x));
  for (const auto& s : j.at("sds")) r.sds.push_back(doubles_from_json(s));
  for (int a : j.at("alive").get<std::vector<int>>()) r.alive.push_back(static_cast<char>(a));
  for (const auto& c : j.at("costs")) r.costs.push_back(doubles_from_json(c));
  r.blocks = j.at("blocks").get<int64_t>();
  r.budget = j.at("budget").get<int64_t>();
  r.used = j.at("used").get<int64_t>();
  return r;
}

int64_t alive_count(const Race& race) {
  return std::count(race.alive.begin(), race.alive.end(), char{1});
}

bool propose_block(Race& race, SharedState& state, int64_t generation, const std::string& phase,
                   int64_t block_seeds) {
  const int64_t alive = alive_count(race);
  if (alive == 0) return false;
  const int64_t fit = std::min(block_seeds, (race.budget - race.used) / alive);
  if (fit < 1) return false;
  std::vector<int64_t> ids;
  std::vector<std::vector<double>> xs;
  for (size_t i = 0; i < race.ids.size(); ++i) {
    if (!race.alive[i]) continue;
    ids.push_back(race.ids[i]);
    xs.push_back(race.xs[i]);
  }
  propose(state, generation, phase, std::move(ids), std::move(xs), take_seeds(state, fit));
  return true;
}

void tell_block(Race& race, const CostMatrix& costs, int64_t first_test_blocks, double confidence) {
  std::vector<size_t> alive;
  for (size_t i = 0; i < race.ids.size(); ++i) {
    if (race.alive[i]) alive.push_back(i);
  }
  for (size_t a = 0; a < alive.size(); ++a) {
    for (int64_t s = 0; s < costs.seeds; ++s) {
      race.costs[alive[a]].push_back(costs(static_cast<int64_t>(a), s));
    }
  }
  race.used += static_cast<int64_t>(costs.costs.size());
  ++race.blocks;
  if (race.blocks < first_test_blocks || alive.size() < 2) return;
  numeric::BlockTable table;
  table.blocks = race.costs[alive[0]].size();
  table.treatments = alive.size();
  table.values.resize(table.blocks * table.treatments);
  for (size_t a = 0; a < alive.size(); ++a) {
    for (size_t s = 0; s < table.blocks; ++s) {
      table.values[s * table.treatments + a] = race.costs[alive[a]][s];
    }
  }
  const std::vector<bool> keep = numeric::race_survivors(table, confidence);
  for (size_t a = 0; a < alive.size(); ++a) {
    if (!keep[a]) race.alive[alive[a]] = 0;
  }
}

std::vector<size_t> race_ranking(const Race& race) {
  std::vector<size_t> alive;
  std::vector<double> mean(race.ids.size(), 0.0);
  for (size_t i = 0; i < race.ids.size(); ++i) {
    if (!race.alive[i]) continue;
    alive.push_back(i);
    const auto& c = race.costs[i];
    mean[i] =
        c.empty() ? 0.0 : std::accumulate(c.begin(), c.end(), 0.0) / static_cast<double>(c.size());
  }
  std::stable_sort(alive.begin(), alive.end(),
                   [&](size_t a, size_t b) { return mean[a] < mean[b]; });
  return alive;
}

Incumbent race_leader(const Race& race) {
  const std::vector<size_t> ranking = race_ranking(race);
  Incumbent in;
  if (ranking.empty() || race.costs[ranking[0]].empty()) return in;
  const size_t i = ranking[0];
  const auto& c = race.costs[i];
  in.id = race.ids[i];
  in.x = race.xs[i];
  in.seeds = static_cast<int64_t>(c.size());
  in.mean_cost = std::accumulate(c.begin(), c.end(), 0.0) / static_cast<double>(c.size());
  return in;
}

json race_summary(const Race& race) {
  const std::vector<size_t> ranking = race_ranking(race);
  json survivors = json::array();
  for (size_t r = 0; r < ranking.size() && static_cast<int64_t>(r) < kSurvivorsShown; ++r) {
    const auto& c = race.costs[ranking[r]];
    const double mean =
        c.empty() ? 0 : std::accumulate(c.begin(), c.end(), 0.0) / static_cast<double>(c.size());
    survivors.push_back({{"id", race.ids[ranking[r]]},
                         {"seeds", static_cast<int64_t>(c.size())},
                         {"mean_cost", c.empty() ? json(nullptr) : json(mean)}});
  }
  return {{"candidates", static_cast<int64_t>(race.ids.size())},
          {"alive", alive_count(race)},
          {"survivors", std::move(survivors)},
          {"blocks", race.blocks},
          {"used", race.used},
          {"budget", race.budget}};
}

}  // namespace swarmgrid::strategy::detail
