// `cmaes`: CMA-ES after Hansen 2016 ("The CMA Evolution Strategy: A Tutorial",
// arXiv:1604.00772), default parameters of its Table 1, with the adaptive bound penalty of
// Hansen, Niederberger, Guzzella & Koumoutsakos 2009 (IEEE TEC 13(1), 180-197) and a final race;
// see strategy.h for the parameters. The search runs in the box scaled to [0, 1]^n.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "numeric/portable_math.h"
#include "strategy/method_params.h"
#include "strategy/methods.h"
#include "strategy/race_engine.h"
#include "strategy/state_json.h"

namespace swarmgrid::strategy::detail {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

json vector_to_json(const VectorXd& v) {
  return doubles_to_json(std::vector<double>(v.data(), v.data() + v.size()));
}

VectorXd vector_from_json(const json& j) {
  const std::vector<double> v = doubles_from_json(j);
  return Eigen::Map<const VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

json matrix_to_json(const MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> row(m.cols());
    for (Eigen::Index j = 0; j < m.cols(); ++j) row[j] = m(i, j);
    rows.push_back(doubles_to_json(row));
  }
  return rows;
}

MatrixXd matrix_from_json(const json& j) {
  const auto rows = static_cast<Eigen::Index>(j.size());
  const auto cols = rows == 0 ? Eigen::Index{0} : static_cast<Eigen::Index>(j[0].size());
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index k = 0; k < cols; ++k) m(i, k) = j[i][k].get<double>();
  }
  return m;
}

// Table 1 of the tutorial for dimension n and population size lambda.
struct Constants {
  int n = 0;
  int lambda = 0;
  int mu = 0;
  std::vector<double> w;  // lambda weights, the last lambda - mu negative
  double mu_eff = 0;
  double c_sigma = 0, d_sigma = 0, c_c = 0, c_1 = 0, c_mu = 0, c_m = 1;
  double chi_n = 0;  // E||N(0, I)||
};

Constants derive(int n, int lambda) {
  Constants k;
  k.n = n;
  k.lambda = lambda;
  k.mu = lambda / 2;
  const double nd = n;
  std::vector<double> raw(lambda);
  for (int i = 0; i < lambda; ++i)
    raw[i] = numeric::log((lambda + 1) / 2.0) - numeric::log(i + 1.0);
  double pos = 0, pos2 = 0, neg = 0, neg2 = 0;
  for (int i = 0; i < lambda; ++i) {
    if (i < k.mu)
      pos += raw[i], pos2 += raw[i] * raw[i];
    else
      neg += raw[i], neg2 += raw[i] * raw[i];
  }
  k.mu_eff = pos * pos / pos2;
  const double mu_eff_minus = neg2 > 0 ? neg * neg / neg2 : 0.0;
  const double alpha_cov = 2;
  k.c_sigma = (k.mu_eff + 2) / (nd + k.mu_eff + 5);
  k.d_sigma = 1 + 2 * std::max(0.0, std::sqrt((k.mu_eff - 1) / (nd + 1)) - 1) + k.c_sigma;
  k.c_c = (4 + k.mu_eff / nd) / (nd + 4 + 2 * k.mu_eff / nd);
  k.c_1 = alpha_cov / ((nd + 1.3) * (nd + 1.3) + k.mu_eff);
  k.c_mu = std::min(1 - k.c_1, alpha_cov * (k.mu_eff - 2 + 1 / k.mu_eff) /
                                   ((nd + 2) * (nd + 2) + alpha_cov * k.mu_eff / 2));
  const double alpha_mu = 1 + k.c_1 / k.c_mu;
  const double alpha_mu_eff = 1 + 2 * mu_eff_minus / (k.mu_eff + 2);
  const double alpha_posdef = (1 - k.c_1 - k.c_mu) / (nd * k.c_mu);
  const double neg_scale = std::min({alpha_mu, alpha_mu_eff, alpha_posdef});
  k.w.resize(lambda);
  for (int i = 0; i < lambda; ++i) {
    k.w[i] = raw[i] >= 0 ? raw[i] / pos : raw[i] * neg_scale / -neg;
  }
  k.chi_n = std::sqrt(nd) * (1 - 1 / (4 * nd) + 1 / (21 * nd * nd));
  return k;
}

// The type-7 (linear interpolation) sample quantile of sorted values.
double quantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1) * p;
  const auto lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

struct Top {
  int64_t id;
  std::vector<double> x;
  double f;
};

class Cmaes final : public Strategy {
 public:
  explicit Cmaes(SharedState common) : c_(std::move(common)) {
    const json& p = c_.params;
    k_ = derive(c_.box.dim(), static_cast<int>(p["lambda"].get<int64_t>()));
    sigma0_ = p["sigma0"].get<double>();
    seeds_min_ = p["seeds_min"].get<int64_t>();
    seeds_max_ = p["seeds_max"].get<int64_t>();
    race_candidates_ = p["final_race_candidates"].get<int64_t>();
    race_block_ = p["final_race_block"].get<int64_t>();
    confidence_ = p["confidence"].get<double>();
    reserve_ = static_cast<int64_t>(
        std::floor(p["final_race_fraction"].get<double>() * static_cast<double>(c_.budget)));
  }

  void start(const VectorXd& x0_unit) {
    const int n = k_.n;
    m_ = x0_unit;
    m_prev_ = x0_unit;
    sigma_ = sigma0_;
    C_ = MatrixXd::Identity(n, n);
    ps_ = VectorXd::Zero(n);
    pc_ = VectorXd::Zero(n);
    gamma_ = VectorXd::Zero(n);
    next_generation();
  }

  const Batch* pending() const override { return c_.finished ? nullptr : &c_.pending; }

  void tell(const CostMatrix& costs) override {
    accept_costs(c_, costs);
    if (phase_ == "final race") {
      tell_block(race_, costs, 1, confidence_);
      c_.best = race_leader(race_);
      if (alive_count(race_) < 2 || !propose_block(race_, c_, generation_, phase_, race_block_)) {
        c_.finished = true;
      }
      return;
    }
    update(costs);
    next_generation();
  }

  json state() const override {
    json j = shared_state_to_json(c_);
    json tops = json::array();
    for (const Top& t : tops_)
      tops.push_back({{"id", t.id}, {"x", doubles_to_json(t.x)}, {"f", t.f}});
    j["cmaes"] = {{"phase", phase_},
                  {"generation", generation_},
                  {"mean", vector_to_json(m_)},
                  {"previous_mean", vector_to_json(m_prev_)},
                  {"sigma", sigma_},
                  {"covariance", matrix_to_json(C_)},
                  {"p_sigma", vector_to_json(ps_)},
                  {"p_c", vector_to_json(pc_)},
                  {"bound_weights", vector_to_json(gamma_)},
                  {"bound_weights_set", gamma_set_},
                  {"fitness_spread_history", doubles_to_json(dfit_)},
                  {"samples", matrix_to_json(samples_)},
                  {"tops", tops},
                  {"race", race_to_json(race_)}};
    return j;
  }

  // The distribution in the space's own units where a reader expects them: the mean as a point
  // of the box (not clamped: where the strategy centres its samples), and each field's standard
  // deviation σ·√C_ii·(hi − lo); σ, C's diagonal and its eigenvalues as the strategy holds them,
  // in the unit cube.
  json summary() const override {
    json j = shared_summary(c_);
    const int n = static_cast<int>(m_.size());
    std::vector<double> mean(n), sd(n), diagonal(n);
    for (int d = 0; d < n; ++d) {
      const double width = c_.box.hi[d] - c_.box.lo[d];
      mean[d] = c_.box.lo[d] + width * m_[d];
      diagonal[d] = C_(d, d);
      sd[d] = sigma_ * std::sqrt(C_(d, d)) * width;
    }
    std::vector<double> eigenvalues;
    if (n > 0) {
      const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(C_, Eigen::EigenvaluesOnly);
      for (int d = 0; d < n; ++d) eigenvalues.push_back(eig.eigenvalues()[d]);  // ascending
    }
    j["phase"] = phase_;
    j["generation"] = generation_;
    j["mean"] = doubles_to_json(mean);
    j["sigma"] = sigma_;
    j["sd"] = doubles_to_json(sd);
    j["covariance_diagonal"] = doubles_to_json(diagonal);
    j["eigenvalues"] = doubles_to_json(eigenvalues);
    j["race"] = phase_ == "final race" ? race_summary(race_) : json(nullptr);
    return j;
  }

  static std::unique_ptr<Strategy> restore(const json& j) {
    auto s = std::make_unique<Cmaes>(shared_state_from_json(j));
    const json& q = j.at("cmaes");
    s->phase_ = q.at("phase").get<std::string>();
    s->generation_ = q.at("generation").get<int64_t>();
    s->m_ = vector_from_json(q.at("mean"));
    s->m_prev_ = vector_from_json(q.at("previous_mean"));
    s->sigma_ = q.at("sigma").get<double>();
    s->C_ = matrix_from_json(q.at("covariance"));
    s->ps_ = vector_from_json(q.at("p_sigma"));
    s->pc_ = vector_from_json(q.at("p_c"));
    s->gamma_ = vector_from_json(q.at("bound_weights"));
    s->gamma_set_ = q.at("bound_weights_set").get<bool>();
    s->dfit_ = doubles_from_json(q.at("fitness_spread_history"));
    s->samples_ = matrix_from_json(q.at("samples"));
    for (const auto& t : q.at("tops")) {
      s->tops_.push_back(
          {t.at("id").get<int64_t>(), doubles_from_json(t.at("x")), t.at("f").get<double>()});
    }
    s->race_ = race_from_json(q.at("race"));
    return s;
  }

  Incumbent best() const override { return c_.best; }
  int64_t simulations_used() const override { return c_.used; }
  int64_t budget() const override { return c_.budget; }
  std::string name() const override { return "cmaes"; }

 private:
  std::vector<double> to_box(const VectorXd& u) const {
    std::vector<double> x(k_.n);
    for (int d = 0; d < k_.n; ++d) {
      x[d] = c_.box.lo[d] + (c_.box.hi[d] - c_.box.lo[d]) * std::clamp(u[d], 0.0, 1.0);
    }
    return snap(c_.box, std::move(x));
  }

  int64_t seeds_per_candidate() const {
    const double spread = sigma_ * std::sqrt(C_.diagonal().maxCoeff());
    const double wanted = std::ceil(static_cast<double>(seeds_min_) * sigma0_ / spread);
    if (!(wanted < static_cast<double>(seeds_max_))) return seeds_max_;  // also NaN, inf
    return std::max(seeds_min_, static_cast<int64_t>(wanted));
  }

  // B and D of C = B diag(D^2) B^T.
  void eigen(MatrixXd& B, VectorXd& D) const {
    Eigen::SelfAdjointEigenSolver<MatrixXd> solver(C_);
    B = solver.eigenvectors();
    D = solver.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  }

  void next_generation() {
    const int64_t s = seeds_per_candidate();
    if (c_.used + k_.lambda * s > c_.budget - reserve_) {
      start_final_race();
      return;
    }
    MatrixXd B;
    VectorXd D;
    eigen(B, D);
    samples_.resize(k_.lambda, k_.n);
    std::vector<int64_t> ids;
    std::vector<std::vector<double>> xs;
    for (int i = 0; i < k_.lambda; ++i) {
      VectorXd z(k_.n);
      for (int d = 0; d < k_.n; ++d) z[d] = c_.rng.normal();
      const VectorXd u = m_ + sigma_ * (B * D.cwiseProduct(z));
      samples_.row(i) = u.transpose();
      ids.push_back(c_.next_id++);
      xs.push_back(to_box(u));
    }
    propose(c_, generation_, "generation", std::move(ids), std::move(xs), take_seeds(c_, s));
  }

  void start_final_race() {
    phase_ = "final race";
    race_ = Race{};
    race_.budget = c_.budget - c_.used;
    auto add = [&](int64_t id, std::vector<double> x) {
      race_.ids.push_back(id);
      race_.xs.push_back(std::move(x));
      race_.sds.emplace_back();
      race_.alive.push_back(1);
      race_.costs.emplace_back();
    };
    if (race_candidates_ >= 2) {
      add(c_.next_id++, to_box(m_));
      for (const Top& t : tops_) add(t.id, t.x);
    }
    if (race_.ids.size() < 2 || !propose_block(race_, c_, generation_, phase_, race_block_)) {
      c_.finished = true;
    }
  }

  // One generation of the tutorial's update, ranking by the penalised objective.
  void update(const CostMatrix& costs) {
    const int n = k_.n;
    const int lambda = k_.lambda;
    std::vector<double> f(lambda);
    for (int i = 0; i < lambda; ++i) f[i] = numeric::log(costs.mean(i));

    // The generation's best as a final-race entrant and as the incumbent meanwhile.
    const auto best_i = static_cast<size_t>(std::min_element(f.begin(), f.end()) - f.begin());
    tops_.push_back({c_.pending.candidate_ids[best_i], c_.pending.candidates[best_i], f[best_i]});
    while (static_cast<int64_t>(tops_.size()) > std::max<int64_t>(0, race_candidates_ - 1)) {
      tops_.erase(tops_.begin());
    }
    const double best_mean = costs.mean(static_cast<int64_t>(best_i));
    if (c_.best.id < 0 || best_mean < c_.best.mean_cost) {
      c_.best = {c_.pending.candidate_ids[best_i], c_.pending.candidates[best_i], costs.seeds,
                 best_mean};
    }

    const std::vector<double> penalised = bound_penalised(f);
    std::vector<int> order(lambda);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return penalised[a] < penalised[b]; });

    MatrixXd B;
    VectorXd D;
    eigen(B, D);
    const MatrixXd c_inv_sqrt = B * D.cwiseInverse().asDiagonal() * B.transpose();
    std::vector<VectorXd> y(lambda);
    for (int i = 0; i < lambda; ++i) y[i] = (samples_.row(order[i]).transpose() - m_) / sigma_;
    VectorXd y_w = VectorXd::Zero(n);
    for (int i = 0; i < k_.mu; ++i) y_w += k_.w[i] * y[i];

    m_prev_ = m_;
    m_ = m_ + k_.c_m * sigma_ * y_w;
    ps_ = (1 - k_.c_sigma) * ps_ +
          std::sqrt(k_.c_sigma * (2 - k_.c_sigma) * k_.mu_eff) * (c_inv_sqrt * y_w);
    const double ps_norm = ps_.norm();
    const double decay =
        1 - numeric::pow(1 - k_.c_sigma, 2.0 * static_cast<double>(generation_ + 1));
    const bool h_sigma = ps_norm / std::sqrt(decay) < (1.4 + 2.0 / (n + 1)) * k_.chi_n;
    pc_ = (1 - k_.c_c) * pc_ + (h_sigma ? std::sqrt(k_.c_c * (2 - k_.c_c) * k_.mu_eff) : 0.0) * y_w;
    double w_sum = 0;
    MatrixXd rank_mu = MatrixXd::Zero(n, n);
    for (int i = 0; i < lambda; ++i) {
      w_sum += k_.w[i];
      double w = k_.w[i];
      if (w < 0) w *= n / (c_inv_sqrt * y[i]).squaredNorm();
      rank_mu += w * y[i] * y[i].transpose();
    }
    const double delta_h = h_sigma ? 0.0 : k_.c_c * (2 - k_.c_c);
    C_ = (1 + k_.c_1 * delta_h - k_.c_1 - k_.c_mu * w_sum) * C_ + k_.c_1 * pc_ * pc_.transpose() +
         k_.c_mu * rank_mu;
    C_ = (0.5 * (C_ + C_.transpose())).eval();
    sigma_ *= numeric::exp((k_.c_sigma / k_.d_sigma) * (ps_norm / k_.chi_n - 1));
    ++generation_;
  }

  // Hansen et al. 2009's boundary handling: the objective of the projected (simulated) point
  // plus sum_i gamma_i (u_feasible - u)_i^2 / xi_i, the weights gamma set from the spread of
  // the objective once the mean leaves the box and raised while it moves further out.
  std::vector<double> bound_penalised(const std::vector<double>& f) {
    const int n = k_.n;
    const int lambda = k_.lambda;
    const VectorXd diag = C_.diagonal();
    const double diag_mean = diag.mean();
    std::vector<double> sorted = f;
    std::sort(sorted.begin(), sorted.end());
    const double spread =
        (quantile(sorted, 0.75) - quantile(sorted, 0.25)) / n / diag_mean / (sigma_ * sigma_);
    if (std::isfinite(spread) && spread > 0) {
      dfit_.push_back(spread);
      const auto keep = static_cast<size_t>(20 + std::ceil(3.0 * n / lambda));
      while (dfit_.size() > keep) dfit_.erase(dfit_.begin());
    }
    bool outside = false;
    for (int d = 0; d < n; ++d) outside = outside || m_[d] < 0 || m_[d] > 1;
    if (outside && !gamma_set_ && !dfit_.empty()) {
      std::vector<double> h = dfit_;
      std::sort(h.begin(), h.end());
      const double median = quantile(h, 0.5);
      for (int d = 0; d < n; ++d) gamma_[d] = 2.0002 * median / (diag[d] / diag_mean);
      gamma_set_ = true;
    }
    if (outside) {
      const double factor = numeric::pow(1.2, std::min(1.0, k_.mu_eff / (10.0 * n)));
      const double reach = 3 * std::max(1.0, std::sqrt(static_cast<double>(n)) / k_.mu_eff);
      for (int d = 0; d < n; ++d) {
        const double off = m_[d] - std::clamp(m_[d], 0.0, 1.0);
        const double moved = m_[d] - m_prev_[d];
        if (off != 0 && std::fabs(off) > reach * sigma_ * std::sqrt(diag[d]) &&
            (off > 0) == (moved > 0) && moved != 0) {
          gamma_[d] *= factor;
        }
      }
    }
    double log_mean = 0;
    for (int d = 0; d < n; ++d) log_mean += numeric::log(diag[d]) / n;
    std::vector<double> out(lambda);
    for (int i = 0; i < lambda; ++i) {
      double penalty = 0;
      for (int d = 0; d < n; ++d) {
        const double u = samples_(i, d);
        const double gap = std::clamp(u, 0.0, 1.0) - u;
        const double xi = numeric::exp(0.9 * (numeric::log(diag[d]) - log_mean));
        penalty += gamma_[d] / xi * gap * gap;
      }
      out[i] = f[i] + penalty;
    }
    return out;
  }

  SharedState c_;
  Constants k_;
  double sigma0_ = 0;
  int64_t seeds_min_ = 0, seeds_max_ = 0, race_candidates_ = 0, race_block_ = 0, reserve_ = 0;
  double confidence_ = 0;

  std::string phase_ = "generation";
  int64_t generation_ = 0;
  VectorXd m_, m_prev_, ps_, pc_, gamma_;
  double sigma_ = 0;
  MatrixXd C_;
  bool gamma_set_ = false;
  std::vector<double> dfit_;
  MatrixXd samples_;  // the pending generation's samples in unit coordinates, before projection
  std::vector<Top> tops_;
  Race race_;
};

}  // namespace

std::unique_ptr<Strategy> make_cmaes(SharedState common, const nlohmann::json& method) {
  check_keys(method, {"x0", "sigma0", "lambda", "seeds_min", "seeds_max", "final_race_fraction",
                      "final_race_candidates", "final_race_block", "confidence"});
  const int n = common.box.dim();
  const auto lambda_default = static_cast<int64_t>(4 + std::floor(3 * numeric::log(n)));
  const int64_t lambda = int_param(common.params, "lambda", lambda_default, 2, 10000);
  real_param(common.params, "sigma0", 0.25, 1e-6, 10);
  const int64_t seeds_min = int_param(common.params, "seeds_min", 5, 1, 1000000);
  int_param(common.params, "seeds_max", std::max<int64_t>(30, seeds_min), seeds_min, 1000000);
  real_param(common.params, "final_race_fraction", 0.15, 0, 0.9);
  int_param(common.params, "final_race_candidates", 10, 1, 1000);
  int_param(common.params, "final_race_block", 5, 1, 1000000);
  real_param(common.params, "confidence", 0.95, 0.5, 0.999999);
  VectorXd x0(n);
  if (common.params.contains("x0")) {
    const json& j = common.params["x0"];
    if (!j.is_array() || j.size() != static_cast<size_t>(n)) {
      throw std::invalid_argument("method key x0 must be a list of " + std::to_string(n) +
                                  " numbers.");
    }
    for (int d = 0; d < n; ++d) {
      if (!j[d].is_number()) throw std::invalid_argument("method key x0 must hold numbers.");
      const double v = j[d].get<double>();
      if (!(v >= common.box.lo[d] && v <= common.box.hi[d])) {
        throw std::invalid_argument("method key x0[" + std::to_string(d) +
                                    "] is outside the space.");
      }
      x0[d] = (v - common.box.lo[d]) / (common.box.hi[d] - common.box.lo[d]);
    }
  } else {
    x0.setConstant(0.5);
    std::vector<double> centre(n);
    for (int d = 0; d < n; ++d) centre[d] = 0.5 * (common.box.lo[d] + common.box.hi[d]);
    common.params["x0"] = centre;
  }
  if (common.budget < lambda * seeds_min) {
    throw std::invalid_argument(
        "method key budget must allow one generation (lambda x "
        "seeds_min simulations).");
  }
  auto s = std::make_unique<Cmaes>(std::move(common));
  s->start(x0);
  return s;
}

std::unique_ptr<Strategy> restore_cmaes(const nlohmann::json& state) {
  return Cmaes::restore(state);
}

}  // namespace swarmgrid::strategy::detail
