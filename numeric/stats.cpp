#include "numeric/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "numeric/portable_math.h"
#include "numeric/rng.h"

namespace swarmgrid::numeric {

namespace {

constexpr double kEps = 1e-16;
constexpr double kTiny = 1e-300;
constexpr int kMaxIterations = 10000;

// NR §6.2 gser: P(a, x) = e^-x x^a / Gamma(a) * sum x^n / (a (a+1) ... (a+n)).
double gamma_p_series(double a, double x) {
  double ap = a;
  double term = 1.0 / a;
  double sum = term;
  for (int i = 0; i < kMaxIterations; ++i) {
    ap += 1.0;
    term *= x / ap;
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kEps) break;
  }
  return sum * numeric::exp(-x + a * numeric::log(x) - numeric::log_gamma(a));
}

// NR §6.2 gcf: Q(a, x) by the continued fraction, evaluated with the modified Lentz method.
double gamma_q_fraction(double a, double x) {
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < kMaxIterations; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return numeric::exp(-x + a * numeric::log(x) - numeric::log_gamma(a)) * h;
}

// NR §6.4 betacf: the continued fraction of I_x(a, b), modified Lentz.
double beta_fraction(double a, double b, double x) {
  const double qab = a + b;
  const double qap = a + 1.0;
  const double qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < kMaxIterations; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

double normal_cdf(double x) {
  return 0.5 * numeric::erfc(-x / std::sqrt(2.0));
}

double regularized_gamma_p(double a, double x) {
  if (!(a > 0) || x < 0) throw std::invalid_argument("regularized_gamma_p needs a > 0, x >= 0.");
  if (x == 0) return 0;
  if (x < a + 1.0) return gamma_p_series(a, x);
  return 1.0 - gamma_q_fraction(a, x);
}

double regularized_beta(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || x < 0 || x > 1) {
    throw std::invalid_argument("regularized_beta needs a, b > 0 and 0 <= x <= 1.");
  }
  if (x == 0 || x == 1) return x;
  const double front =
      numeric::exp(numeric::log_gamma(a + b) - numeric::log_gamma(a) - numeric::log_gamma(b) +
                   a * numeric::log(x) + b * numeric::log1p(-x));
  // The fraction converges fast for x < (a + 1) / (a + b + 2); use the symmetry otherwise.
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

double chi_square_sf(double x, double k) {
  if (x <= 0) return 1.0;
  const double a = 0.5 * k;
  const double half = 0.5 * x;
  if (half < a + 1.0) return 1.0 - gamma_p_series(a, half);
  return gamma_q_fraction(a, half);
}

double student_t_cdf(double t, double df) {
  if (!(df > 0)) throw std::invalid_argument("student_t_cdf needs df > 0.");
  const double tail = 0.5 * regularized_beta(0.5 * df, 0.5, df / (df + t * t));
  return t >= 0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double df) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("student_t_quantile needs 0 < p < 1.");
  double lo = -1.0;
  double hi = 1.0;
  while (student_t_cdf(lo, df) > p) lo *= 2.0;
  while (student_t_cdf(hi, df) < p) hi *= 2.0;
  while (hi - lo > 1e-12 * std::max(1.0, std::fabs(lo))) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<double> mid_ranks(std::span<const double> values) {
  const size_t n = values.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(n);
  for (size_t i = 0; i < n;) {
    size_t j = i + 1;
    while (j < n && values[order[j]] == values[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 .. j
    for (size_t m = i; m < j; ++m) ranks[order[m]] = rank;
    i = j;
  }
  return ranks;
}

FriedmanResult friedman_test(const BlockTable& data) {
  const size_t b = data.blocks;
  const size_t k = data.treatments;
  FriedmanResult result;
  result.rank_sums.assign(k, 0.0);
  if (b < 1 || k < 2) return result;
  double tie_sum = 0;  // sum over blocks and tie groups of t^3 - t
  for (size_t i = 0; i < b; ++i) {
    std::vector<double> row(k);
    for (size_t j = 0; j < k; ++j) row[j] = data(i, j);
    const std::vector<double> ranks = mid_ranks(row);
    for (size_t j = 0; j < k; ++j) {
      result.rank_sums[j] += ranks[j];
      result.sum_squared_ranks += ranks[j] * ranks[j];
    }
    std::sort(row.begin(), row.end());
    for (size_t j = 0; j < k;) {
      size_t m = j + 1;
      while (m < k && row[m] == row[j]) ++m;
      const double t = static_cast<double>(m - j);
      tie_sum += t * t * t - t;
      j = m;
    }
  }
  const double bd = static_cast<double>(b);
  const double kd = static_cast<double>(k);
  double spread = 0;
  for (double r : result.rank_sums) spread += (r - bd * (kd + 1) / 2) * (r - bd * (kd + 1) / 2);
  const double denominator = bd * kd * (kd + 1) - tie_sum / (kd - 1);
  if (denominator <= 0) return result;  // every block entirely tied: no evidence
  result.statistic = 12.0 * spread / denominator;
  result.p_value = chi_square_sf(result.statistic, kd - 1);
  return result;
}

std::vector<bool> race_survivors(const BlockTable& data, double confidence) {
  const size_t b = data.blocks;
  const size_t k = data.treatments;
  std::vector<bool> keep(k, true);
  if (k < 2 || b < 2) return keep;
  const double alpha = 1.0 - confidence;
  if (k == 2) {
    std::vector<double> x(b), y(b);
    for (size_t i = 0; i < b; ++i) x[i] = data(i, 0), y[i] = data(i, 1);
    const WilcoxonResult w = wilcoxon_signed_rank(x, y);
    if (w.p_value < alpha) keep[w.w_plus > w.w_minus ? 0 : 1] = false;
    return keep;
  }
  const FriedmanResult f = friedman_test(data);
  if (!(f.p_value < alpha)) return keep;
  const double bd = static_cast<double>(b);
  const double df = (bd - 1) * static_cast<double>(k - 1);
  double sum_r2 = 0;
  for (double r : f.rank_sums) sum_r2 += r * r;
  const double spread = std::max(0.0, 2.0 * (bd * f.sum_squared_ranks - sum_r2) / df);
  const double critical = student_t_quantile(1.0 - alpha / 2, df) * std::sqrt(spread);
  const double best = *std::min_element(f.rank_sums.begin(), f.rank_sums.end());
  for (size_t j = 0; j < k; ++j) keep[j] = f.rank_sums[j] - best <= critical;
  return keep;
}

WilcoxonResult wilcoxon_signed_rank(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) throw std::invalid_argument("wilcoxon_signed_rank needs paired data.");
  std::vector<double> d;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i] != y[i]) d.push_back(x[i] - y[i]);
  }
  WilcoxonResult result;
  result.n = static_cast<int64_t>(d.size());
  if (d.empty()) return result;
  std::vector<double> magnitude(d.size());
  for (size_t i = 0; i < d.size(); ++i) magnitude[i] = std::fabs(d[i]);
  const std::vector<double> ranks = mid_ranks(magnitude);
  for (size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? result.w_plus : result.w_minus) += ranks[i];

  std::vector<double> sorted = magnitude;
  std::sort(sorted.begin(), sorted.end());
  double tie_sum = 0;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i + 1;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    tie_sum += t * t * t - t;
    i = j;
  }
  const int64_t n = result.n;
  if (n <= 50 && tie_sum == 0) {
    // counts[s] = number of subsets of {1..n} whose sum is s: the null distribution of W+.
    const int64_t max_sum = n * (n + 1) / 2;
    std::vector<uint64_t> counts(max_sum + 1, 0);
    counts[0] = 1;
    for (int64_t r = 1; r <= n; ++r) {
      for (int64_t s = max_sum; s >= r; --s) counts[s] += counts[s - r];
    }
    const auto smaller = static_cast<int64_t>(std::min(result.w_plus, result.w_minus));
    long double tail = 0;
    for (int64_t s = 0; s <= smaller; ++s) tail += static_cast<long double>(counts[s]);
    const long double total = std::ldexp(1.0L, static_cast<int>(n));
    result.p_value = static_cast<double>(std::min(1.0L, 2.0L * tail / total));
    result.exact = true;
    return result;
  }
  const double nd = static_cast<double>(n);
  const double centre = nd * (nd + 1) / 4;
  const double sigma = std::sqrt(nd * (nd + 1) * (2 * nd + 1) / 24 - tie_sum / 48);
  const double offset = result.w_plus - centre;
  if (sigma <= 0) return result;
  const double correction = offset > 0 ? 0.5 : (offset < 0 ? -0.5 : 0.0);
  const double z = (offset - correction) / sigma;
  result.p_value = std::min(1.0, 2.0 * std::min(normal_cdf(z), normal_cdf(-z)));
  return result;
}

RatioInterval bootstrap_ratio_of_means(std::span<const double> numerator,
                                       std::span<const double> denominator, int resamples,
                                       uint64_t seed, double level) {
  const size_t n = numerator.size();
  if (n == 0 || denominator.size() != n) {
    throw std::invalid_argument("bootstrap_ratio_of_means needs two non-empty paired samples.");
  }
  if (resamples < 1 || !(level > 0 && level < 1)) {
    throw std::invalid_argument("bootstrap_ratio_of_means needs resamples >= 1, 0 < level < 1.");
  }
  auto ratio_of = [&](auto index) {
    double top = 0;
    double bottom = 0;
    for (size_t i = 0; i < n; ++i) {
      const size_t j = index(i);
      top += numerator[j];
      bottom += denominator[j];
    }
    return top / bottom;
  };
  RatioInterval result;
  result.ratio = ratio_of([](size_t i) { return i; });
  Rng rng(seed);
  std::vector<double> ratios(resamples);
  std::vector<size_t> picks(n);
  for (int r = 0; r < resamples; ++r) {
    for (size_t i = 0; i < n; ++i) picks[i] = rng.index(n);
    ratios[r] = ratio_of([&](size_t i) { return picks[i]; });
  }
  std::sort(ratios.begin(), ratios.end());
  const double alpha = 1.0 - level;
  const double bd = static_cast<double>(resamples);
  const auto lo = static_cast<size_t>(std::floor(bd * alpha / 2));
  const auto hi = static_cast<size_t>(std::max(1.0, std::ceil(bd * (1 - alpha / 2)))) - 1;
  result.lo = ratios[std::min(lo, ratios.size() - 1)];
  result.hi = ratios[std::min(hi, ratios.size() - 1)];
  return result;
}

}  // namespace swarmgrid::numeric
