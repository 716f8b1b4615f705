// `race`: iterated racing in the manner of irace (López-Ibáñez et al. 2016); see strategy.h.

#include <algorithm>
#include <bit>
#include <cmath>

#include "numeric/portable_math.h"
#include "strategy/method_params.h"
#include "strategy/methods.h"
#include "strategy/race_engine.h"
#include "strategy/state_json.h"

namespace swarmgrid::strategy::detail {

namespace {

using nlohmann::json;

struct Elite {
  int64_t id;
  std::vector<double> x;
  std::vector<double> sd;
};

// At most this many candidates start a race (irace has no cap; this one only bounds memory).
constexpr int64_t kMaxRaceCandidates = 100'000;

class IteratedRace final : public Strategy {
 public:
  explicit IteratedRace(SharedState common) : c_(std::move(common)) {
    block_ = c_.params["block"].get<int64_t>();
    first_test_blocks_ = c_.params["first_test_blocks"].get<int64_t>();
    confidence_ = c_.params["confidence"].get<double>();
    iterations_ = c_.params["iterations"].get<int64_t>();
    min_survivors_ = c_.params["min_survivors"].get<int64_t>();
  }

  const Batch* pending() const override { return c_.finished ? nullptr : &c_.pending; }

  void tell(const CostMatrix& costs) override {
    accept_costs(c_, costs);
    tell_block(race_, costs, first_test_blocks_, confidence_);
    c_.best = race_leader(race_);
    if (alive_count(race_) > min_survivors_ &&
        propose_block(race_, c_, iteration_, "race", block_)) {
      return;
    }
    elites_.clear();
    const std::vector<size_t> ranking = race_ranking(race_);
    for (size_t r = 0; r < ranking.size() && static_cast<int64_t>(r) < min_survivors_; ++r) {
      const size_t i = ranking[r];
      elites_.push_back({race_.ids[i], race_.xs[i], race_.sds[i]});
    }
    start_iteration(iteration_ + 1);
  }

  json state() const override {
    json j = shared_state_to_json(c_);
    json elites = json::array();
    for (const Elite& e : elites_) {
      elites.push_back({{"id", e.id}, {"x", doubles_to_json(e.x)}, {"sd", doubles_to_json(e.sd)}});
    }
    j["race"] = {{"iteration", iteration_}, {"race", race_to_json(race_)}, {"elites", elites}};
    return j;
  }

  json summary() const override {
    json j = shared_summary(c_);
    json elites = json::array();
    for (const Elite& e : elites_) elites.push_back(e.id);
    j["phase"] = "race";
    j["generation"] = iteration_;
    j["race"] = race_summary(race_);
    j["elites"] = std::move(elites);
    return j;
  }

  static std::unique_ptr<Strategy> restore(const json& j) {
    auto s = std::make_unique<IteratedRace>(shared_state_from_json(j));
    const json& r = j.at("race");
    s->iteration_ = r.at("iteration").get<int64_t>();
    s->race_ = race_from_json(r.at("race"));
    for (const auto& e : r.at("elites")) {
      s->elites_.push_back(
          {e.at("id").get<int64_t>(), doubles_from_json(e.at("x")), doubles_from_json(e.at("sd"))});
    }
    return s;
  }

  Incumbent best() const override { return c_.best; }
  int64_t simulations_used() const override { return c_.used; }
  int64_t budget() const override { return c_.budget; }
  std::string name() const override { return "race"; }

  void start_iteration(int64_t j) {
    iteration_ = j;
    // Past the planned iterations every further race gets all that is left (irace, too, goes on
    // while the budget allows a race with at least one new candidate).
    const int64_t share = (c_.budget - c_.used) / std::max<int64_t>(1, iterations_ - j + 1);
    const int64_t first_test = block_ * first_test_blocks_;
    const int64_t wanted =
        std::min(kMaxRaceCandidates, share / (first_test + block_ * std::min<int64_t>(5, j)));
    const auto n_elites = static_cast<int64_t>(elites_.size());
    const int64_t n_new = std::max<int64_t>(0, wanted - n_elites);
    if (n_new < 1) {
      c_.finished = true;
      return;
    }
    race_ = Race{};
    race_.budget = share;
    for (const Elite& e : elites_) add(e.id, e.x, e.sd);
    const int n = c_.box.dim();
    for (int64_t k = 0; k < n_new; ++k) {
      if (elites_.empty()) {
        std::vector<double> x(n), sd(n);
        for (int d = 0; d < n; ++d) {
          x[d] = c_.rng.uniform(c_.box.lo[d], c_.box.hi[d]);
          sd[d] = (c_.box.hi[d] - c_.box.lo[d]) / 2;
        }
        add(c_.next_id++, snap(c_.box, x), sd);
        continue;
      }
      // Parent by rank: weight E - r + 1 for rank r = 1..E (irace §3.2).
      const double total = static_cast<double>(n_elites * (n_elites + 1) / 2);
      double pick = c_.rng.uniform() * total;
      size_t parent = 0;
      for (; parent + 1 < elites_.size(); ++parent) {
        pick -= static_cast<double>(n_elites - static_cast<int64_t>(parent));
        if (pick < 0) break;
      }
      const Elite& p = elites_[parent];
      const double shrink = numeric::pow(1.0 / static_cast<double>(n_new), 1.0 / n);
      std::vector<double> x(n), sd(n);
      for (int d = 0; d < n; ++d) {
        sd[d] = p.sd[d] * shrink;
        x[d] = truncated_normal(p.x[d], sd[d], c_.box.lo[d], c_.box.hi[d]);
      }
      add(c_.next_id++, snap(c_.box, x), sd);
    }
    if (race_.ids.size() < 2 || !propose_block(race_, c_, iteration_, "race", block_)) {
      c_.finished = true;
    }
  }

 private:
  void add(int64_t id, const std::vector<double>& x, const std::vector<double>& sd) {
    race_.ids.push_back(id);
    race_.xs.push_back(x);
    race_.sds.push_back(sd);
    race_.alive.push_back(1);
    race_.costs.emplace_back();
  }

  // A normal deviate truncated to [lo, hi] by resampling (exact; the mean lies in the box, so
  // at least about a third of the draws are accepted). Clamped after 1000 misses, which the
  // acceptance rate makes practically impossible.
  double truncated_normal(double mean, double sd, double lo, double hi) {
    for (int tries = 0; tries < 1000; ++tries) {
      const double v = mean + sd * c_.rng.normal();
      if (v >= lo && v <= hi) return v;
    }
    return std::clamp(mean, lo, hi);
  }

  SharedState c_;
  int64_t block_ = 0;
  int64_t first_test_blocks_ = 0;
  double confidence_ = 0;
  int64_t iterations_ = 0;
  int64_t min_survivors_ = 0;
  int64_t iteration_ = 0;
  Race race_;
  std::vector<Elite> elites_;
};

}  // namespace

std::unique_ptr<Strategy> make_race(SharedState common, const nlohmann::json& method) {
  check_keys(method, {"block", "first_test_blocks", "confidence", "iterations", "min_survivors"});
  const int n = common.box.dim();
  // floor(2 + log2 n), in integers.
  const auto log_default = static_cast<int64_t>(1 + std::bit_width(static_cast<unsigned>(n)));
  const int64_t block = int_param(common.params, "block", 5, 1, 1000000);
  const int64_t first = int_param(common.params, "first_test_blocks", 1, 1, 1000000);
  real_param(common.params, "confidence", 0.95, 0.5, 0.999999);
  const int64_t iterations = int_param(common.params, "iterations", log_default, 1, 1000000);
  int_param(common.params, "min_survivors", log_default, 1, 1000000);
  const int64_t needed = iterations * 2 * block * (first + 1);
  if (common.budget < needed) {
    throw std::invalid_argument("method key budget must allow a first race of two candidates (" +
                                std::to_string(needed) + " simulations).");
  }
  auto s = std::make_unique<IteratedRace>(std::move(common));
  s->start_iteration(1);
  return s;
}

std::unique_ptr<Strategy> restore_race(const nlohmann::json& state) {
  return IteratedRace::restore(state);
}

}  // namespace swarmgrid::strategy::detail
