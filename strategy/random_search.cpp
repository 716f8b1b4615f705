// `random`: uniform random candidates in the box, every one on the same seeds.

#include "strategy/method_params.h"
#include "strategy/methods.h"
#include "strategy/shared_state.h"

namespace swarmgrid::strategy::detail {

namespace {

using nlohmann::json;

class RandomSearch final : public Strategy {
 public:
  RandomSearch(SharedState common, std::vector<uint64_t> seeds)
      : c_(std::move(common)), seeds_(std::move(seeds)) {
    per_candidate_ = c_.params["seeds_per_candidate"].get<int64_t>();
    batch_ = c_.params["batch"].get<int64_t>();
  }

  void start() {
    if (seeds_.empty()) seeds_ = take_seeds(c_, per_candidate_);
    next();
  }

  const Batch* pending() const override { return c_.finished ? nullptr : &c_.pending; }

  void tell(const CostMatrix& costs) override {
    accept_costs(c_, costs);
    for (int64_t i = 0; i < costs.candidates; ++i) {
      const double mean = costs.mean(i);
      if (c_.best.id < 0 || mean < c_.best.mean_cost) {
        c_.best = {c_.pending.candidate_ids[i], c_.pending.candidates[i], costs.seeds, mean};
      }
    }
    next();
  }

  json state() const override {
    json j = shared_state_to_json(c_);
    std::vector<std::string> seeds;
    for (uint64_t s : seeds_) seeds.push_back(std::to_string(s));
    j["random"] = {{"seeds", seeds}};
    return j;
  }

  json summary() const override {
    json j = shared_summary(c_);
    j["phase"] = "random";
    j["generation"] = c_.batch_index;
    return j;
  }

  static std::unique_ptr<Strategy> restore(const json& j) {
    std::vector<uint64_t> seeds;
    for (const auto& s : j.at("random").at("seeds"))
      seeds.push_back(std::stoull(s.get<std::string>()));
    return std::make_unique<RandomSearch>(shared_state_from_json(j), std::move(seeds));
  }

  Incumbent best() const override { return c_.best; }
  int64_t simulations_used() const override { return c_.used; }
  int64_t budget() const override { return c_.budget; }
  std::string name() const override { return "random"; }

 private:
  void next() {
    const int64_t count = std::min(batch_, (c_.budget - c_.used) / per_candidate_);
    if (count < 1) {
      c_.finished = true;
      return;
    }
    std::vector<int64_t> ids;
    std::vector<std::vector<double>> xs;
    for (int64_t k = 0; k < count; ++k) {
      std::vector<double> x(c_.box.dim());
      for (int d = 0; d < c_.box.dim(); ++d) x[d] = c_.rng.uniform(c_.box.lo[d], c_.box.hi[d]);
      ids.push_back(c_.next_id++);
      xs.push_back(snap(c_.box, std::move(x)));
    }
    propose(c_, c_.batch_index, "random", std::move(ids), std::move(xs), seeds_);
  }

  SharedState c_;
  std::vector<uint64_t> seeds_;
  int64_t per_candidate_ = 0;
  int64_t batch_ = 0;
};

}  // namespace

std::unique_ptr<Strategy> make_random(SharedState common, const nlohmann::json& method) {
  check_keys(method, {"seeds_per_candidate", "batch"});
  const int64_t per = int_param(common.params, "seeds_per_candidate", 10, 1, 1000000);
  int_param(common.params, "batch", 20, 1, 100000);
  if (common.budget < per) {
    throw std::invalid_argument("method key budget must be at least seeds_per_candidate.");
  }
  auto s = std::make_unique<RandomSearch>(std::move(common), std::vector<uint64_t>{});
  s->start();
  return s;
}

std::unique_ptr<Strategy> restore_random(const nlohmann::json& state) {
  return RandomSearch::restore(state);
}

}  // namespace swarmgrid::strategy::detail
