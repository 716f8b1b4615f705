#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "strategy/internal.h"
#include "strategy/stats.h"

namespace swarmgrid::strategy {

using nlohmann::json;

namespace detail {

namespace {

// Seeds and ids are written as decimal strings: exact in every JSON reader.
json u64_to_json(uint64_t v) {
  return std::to_string(v);
}
uint64_t u64_from_json(const json& j) {
  return std::stoull(j.get<std::string>());
}

json batch_to_json(const Batch& b) {
  json seeds = json::array();
  for (uint64_t s : b.seeds) seeds.push_back(u64_to_json(s));
  json candidates = json::array();
  for (const auto& c : b.candidates) candidates.push_back(doubles_to_json(c));
  return {{"index", b.index},       {"generation", b.generation}, {"phase", b.phase},
          {"ids", b.candidate_ids}, {"candidates", candidates},   {"seeds", seeds}};
}

Batch batch_from_json(const json& j) {
  Batch b;
  b.index = j.at("index").get<int64_t>();
  b.generation = j.at("generation").get<int64_t>();
  b.phase = j.at("phase").get<std::string>();
  b.candidate_ids = j.at("ids").get<std::vector<int64_t>>();
  for (const auto& c : j.at("candidates")) b.candidates.push_back(doubles_from_json(c));
  for (const auto& s : j.at("seeds")) b.seeds.push_back(u64_from_json(s));
  return b;
}

json incumbent_to_json(const Incumbent& in) {
  return {{"id", in.id},
          {"x", doubles_to_json(in.x)},
          {"seeds", in.seeds},
          {"mean_cost", in.mean_cost}};
}

Incumbent incumbent_from_json(const json& j) {
  Incumbent in;
  in.id = j.at("id").get<int64_t>();
  in.x = doubles_from_json(j.at("x"));
  in.seeds = j.at("seeds").get<int64_t>();
  in.mean_cost = j.at("mean_cost").get<double>();
  return in;
}

std::string hex(uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[i] = digits[v & 15];
  return s;
}

}  // namespace

json doubles_to_json(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) throw std::logic_error("a strategy state holds a non-finite number.");
  }
  return json(v);
}

std::vector<double> doubles_from_json(const json& j) {
  return j.get<std::vector<double>>();
}

json vector_to_json(const Eigen::VectorXd& v) {
  return doubles_to_json(std::vector<double>(v.data(), v.data() + v.size()));
}

Eigen::VectorXd vector_from_json(const json& j) {
  const std::vector<double> v = doubles_from_json(j);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

json matrix_to_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> row(m.cols());
    for (Eigen::Index j = 0; j < m.cols(); ++j) row[j] = m(i, j);
    rows.push_back(doubles_to_json(row));
  }
  return rows;
}

Eigen::MatrixXd matrix_from_json(const json& j) {
  const auto rows = static_cast<Eigen::Index>(j.size());
  const auto cols = rows == 0 ? Eigen::Index{0} : static_cast<Eigen::Index>(j[0].size());
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index k = 0; k < cols; ++k) m(i, k) = j[i][k].get<double>();
  }
  return m;
}

double mean_of_row(const Eigen::MatrixXd& costs, Eigen::Index row) {
  double sum = 0;
  for (Eigen::Index s = 0; s < costs.cols(); ++s) sum += costs(row, s);
  return sum / static_cast<double>(costs.cols());
}

void check_keys(const json& method, const std::vector<std::string>& known) {
  for (const auto& [key, value] : method.items()) {
    if (key == "name" || key == "budget" || key == "seed") continue;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw std::invalid_argument("method key " + key + " is not known to method " +
                                  method["name"].get<std::string>() + ".");
    }
  }
}

int64_t int_param(Common& common, const char* key, int64_t fallback, int64_t min, int64_t max) {
  int64_t value = fallback;
  if (common.params.contains(key)) {
    const json& j = common.params[key];
    if (!j.is_number_integer()) {
      throw std::invalid_argument(std::string("method key ") + key + " must be an integer.");
    }
    value = j.get<int64_t>();
  }
  if (value < min || value > max) {
    throw std::invalid_argument(std::string("method key ") + key + " must be between " +
                                std::to_string(min) + " and " + std::to_string(max) + ".");
  }
  common.params[key] = value;
  return value;
}

double real_param(Common& common, const char* key, double fallback, double min, double max) {
  double value = fallback;
  if (common.params.contains(key)) {
    const json& j = common.params[key];
    if (!j.is_number()) {
      throw std::invalid_argument(std::string("method key ") + key + " must be a number.");
    }
    value = j.get<double>();
  }
  if (!(value >= min && value <= max)) {
    throw std::invalid_argument(std::string("method key ") + key + " must be between " +
                                json(min).dump() + " and " + json(max).dump() + ".");
  }
  common.params[key] = value;
  return value;
}

Common make_common(const json& method, const Box& box, const SeedRange& seeds) {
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
  Common common;
  common.method = method["name"].get<std::string>();
  common.params = method;
  common.box = box;
  common.seeds = seeds;
  if (!method.contains("budget") || !method["budget"].is_number_integer() ||
      method["budget"].get<int64_t>() < 1 || method["budget"].get<int64_t>() > kMaxBudget) {
    throw std::invalid_argument(
        "method key budget must be a whole number of simulations from 1 to 10000000.");
  }
  common.budget = method["budget"].get<int64_t>();
  const int64_t seed = int_param(common, "seed", 1, 0, INT64_MAX);
  common.rng = make_rng(static_cast<uint64_t>(seed));
  if (seeds.count < static_cast<uint64_t>(common.budget)) {
    throw std::invalid_argument("the seed range holds " + std::to_string(seeds.count) +
                                " seeds, fewer than the budget of " +
                                std::to_string(common.budget) + " simulations.");
  }
  if (seeds.first > UINT64_MAX - seeds.count) {
    throw std::invalid_argument("the seed range runs past the largest 64-bit seed.");
  }
  return common;
}

json common_to_json(const Common& c) {
  json rng = json::array();
  for (uint64_t w : c.rng.s) rng.push_back(hex(w));
  return {{"method", c.method},
          {"params", c.params},
          {"box",
           {{"lo", doubles_to_json(c.box.lo)},
            {"hi", doubles_to_json(c.box.hi)},
            {"decimals", c.box.decimals}}},
          {"seed_range",
           {{"first", u64_to_json(c.seeds.first)}, {"count", u64_to_json(c.seeds.count)}}},
          {"budget", c.budget},
          {"rng", rng},
          {"used", c.used},
          {"seeds_taken", u64_to_json(c.seeds_taken)},
          {"next_id", c.next_id},
          {"batch_index", c.batch_index},
          {"finished", c.finished},
          {"pending", c.finished ? json(nullptr) : batch_to_json(c.pending)},
          {"best", incumbent_to_json(c.best)}};
}

Common common_from_json(const json& j) {
  Common c;
  c.method = j.at("method").get<std::string>();
  c.params = j.at("params");
  c.box.lo = doubles_from_json(j.at("box").at("lo"));
  c.box.hi = doubles_from_json(j.at("box").at("hi"));
  c.box.decimals = j.at("box").at("decimals").get<int>();
  c.seeds.first = u64_from_json(j.at("seed_range").at("first"));
  c.seeds.count = u64_from_json(j.at("seed_range").at("count"));
  c.budget = j.at("budget").get<int64_t>();
  const json& rng = j.at("rng");
  if (!rng.is_array() || rng.size() != 4) throw std::invalid_argument("bad rng in state.");
  for (size_t i = 0; i < 4; ++i) c.rng.s[i] = std::stoull(rng[i].get<std::string>(), nullptr, 16);
  c.used = j.at("used").get<int64_t>();
  c.seeds_taken = u64_from_json(j.at("seeds_taken"));
  c.next_id = j.at("next_id").get<int64_t>();
  c.batch_index = j.at("batch_index").get<int64_t>();
  c.finished = j.at("finished").get<bool>();
  if (!c.finished) c.pending = batch_from_json(j.at("pending"));
  c.best = incumbent_from_json(j.at("best"));
  return c;
}

std::vector<uint64_t> take_seeds(Common& common, int64_t count) {
  if (common.seeds_taken + static_cast<uint64_t>(count) > common.seeds.count) {
    throw std::logic_error("the strategy ran out of seeds (the range must hold the budget).");
  }
  std::vector<uint64_t> seeds(count);
  for (int64_t i = 0; i < count; ++i) seeds[i] = common.seeds.first + common.seeds_taken++;
  return seeds;
}

void propose(Common& common, int64_t generation, std::string phase, std::vector<int64_t> ids,
             std::vector<std::vector<double>> candidates, std::vector<uint64_t> seeds) {
  Batch& b = common.pending;
  b.index = common.batch_index++;
  b.generation = generation;
  b.phase = std::move(phase);
  b.candidate_ids = std::move(ids);
  b.candidates = std::move(candidates);
  b.seeds = std::move(seeds);
}

void accept_costs(Common& common, const Eigen::MatrixXd& costs) {
  if (common.finished) throw std::invalid_argument("the search is finished: no batch is pending.");
  const Batch& b = common.pending;
  if (costs.rows() != static_cast<Eigen::Index>(b.candidates.size()) ||
      costs.cols() != static_cast<Eigen::Index>(b.seeds.size())) {
    throw std::invalid_argument("batch " + std::to_string(b.index) + " needs a " +
                                std::to_string(b.candidates.size()) + " x " +
                                std::to_string(b.seeds.size()) + " cost matrix.");
  }
  for (Eigen::Index i = 0; i < costs.size(); ++i) {
    const double c = costs.data()[i];
    if (!(std::isfinite(c) && c > 0)) {
      throw std::invalid_argument(
          "costs must be finite and positive (the objective is ln of "
          "their mean).");
    }
  }
  common.used += b.jobs();
}

// ---- racing ---------------------------------------------------------------------------------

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

bool propose_block(Race& race, Common& common, int64_t generation, const std::string& phase,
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
  propose(common, generation, phase, std::move(ids), std::move(xs), take_seeds(common, fit));
  return true;
}

void tell_block(Race& race, const Eigen::MatrixXd& costs, int64_t first_test_blocks,
                double confidence) {
  std::vector<size_t> alive;
  for (size_t i = 0; i < race.ids.size(); ++i) {
    if (race.alive[i]) alive.push_back(i);
  }
  for (size_t a = 0; a < alive.size(); ++a) {
    for (Eigen::Index s = 0; s < costs.cols(); ++s) race.costs[alive[a]].push_back(costs(a, s));
  }
  race.used += costs.size();
  ++race.blocks;
  if (race.blocks < first_test_blocks || alive.size() < 2) return;
  const size_t rows = race.costs[alive[0]].size();
  Eigen::MatrixXd table(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(alive.size()));
  for (size_t a = 0; a < alive.size(); ++a) {
    for (size_t s = 0; s < rows; ++s) table(s, a) = race.costs[alive[a]][s];
  }
  const std::vector<bool> keep = race_survivors(table, confidence);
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

json common_summary(const Common& c) {
  return {{"method", c.method},
          {"budget", c.budget},
          {"used", c.used},
          {"finished", c.finished},
          {"best", c.best.id >= 0 ? incumbent_to_json(c.best) : json(nullptr)}};
}

}  // namespace detail

json state_summary(const json& state) {
  return restore_strategy(state)->summary();
}

}  // namespace swarmgrid::strategy
