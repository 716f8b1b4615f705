#pragma once

// Statistics for the search strategies (the race's tests) and the report (a found controller
// against a reference): pure functions of their arguments, computed with numeric/
// portable_math.h so that they give the same bits on every machine. Distribution functions
// follow Numerical Recipes (Press, Teukolsky, Vetterling & Flannery, 3rd ed. 2007, §6.1-6.4)
// and Abramowitz & Stegun (1964); the tests follow Conover ("Practical Nonparametric
// Statistics", 3rd ed. 1999) and the R functions friedman.test / wilcox.test that irace uses.

#include <cstdint>
#include <span>
#include <vector>

namespace swarmgrid::numeric {

// Standard normal distribution function, Phi(x) = erfc(-x / sqrt 2) / 2 (A&S 7.1.2, 26.2.2).
double normal_cdf(double x);
// Regularised lower incomplete gamma function P(a, x): the series for x < a + 1, the continued
// fraction (modified Lentz) otherwise (NR §6.2).
double regularized_gamma_p(double a, double x);
// Regularised incomplete beta function I_x(a, b) by its continued fraction (NR §6.4).
double regularized_beta(double a, double b, double x);
// Upper tail of the chi-square distribution with k degrees of freedom: Q(k/2, x/2) (A&S 26.4.19).
double chi_square_sf(double x, double k);
// Student's t distribution function with df degrees of freedom (A&S 26.7.1 via I_x, NR §6.4).
double student_t_cdf(double t, double df);
// The p-quantile of Student's t (0 < p < 1), by bisection on student_t_cdf to 1e-12.
double student_t_quantile(double p, double df);

// Ranks 1..k of the values, ties getting the mean of the ranks they span.
std::vector<double> mid_ranks(std::span<const double> values);

// A blocks x treatments table (rows: blocks, here seeds; columns: treatments, here candidates),
// stored row by row.
struct BlockTable {
  size_t blocks = 0;
  size_t treatments = 0;
  std::vector<double> values;  // values[block * treatments + treatment]
  double operator()(size_t block, size_t treatment) const {
    return values[block * treatments + treatment];
  }
};

// The Friedman test on a block table, with ranks within each block and the correction for ties
// of R's friedman.test (Hollander & Wolfe 1973, §7.1); p from the chi-square with k - 1 df.
struct FriedmanResult {
  double statistic = 0;
  double p_value = 1;
  std::vector<double> rank_sums;  // R_j, one per treatment
  double sum_squared_ranks = 0;   // A = sum of all squared within-block ranks
};
FriedmanResult friedman_test(const BlockTable& table);

// irace's elimination step (López-Ibáñez et al. 2016, §3.3, with the post-test of Conover 1999,
// pp. 369-371) on a seeds x candidates table: when the Friedman p-value is below 1 - confidence,
// column j survives if R_j - R_min <= t_{1 - (1-confidence)/2, (b-1)(k-1)} * sqrt(2 (b A -
// sum R_j^2) / ((b-1)(k-1))). With two columns the paired Wilcoxon signed-rank test decides
// instead, dropping the column with the larger signed-rank sum when p < 1 - confidence. With one
// column, or fewer than two blocks, everything survives. Smaller values are better.
std::vector<bool> race_survivors(const BlockTable& table, double confidence);

// The paired Wilcoxon signed-rank test of x against y (two-sided). Zero differences are
// dropped (Wilcoxon's convention). Exact null distribution of the remaining n when n <= 50 and
// no |d| ties; otherwise the normal approximation with the tie correction of the variance and
// the continuity correction (R's wilcox.test with correct = TRUE). R differs at the edges: it
// is exact only for n < 50 and falls back to the approximation whenever a zero was dropped.
struct WilcoxonResult {
  int64_t n = 0;       // non-zero differences
  double w_plus = 0;   // sum of the ranks of positive differences x - y
  double w_minus = 0;  // sum of the ranks of negative differences
  double p_value = 1;  // two-sided
  bool exact = false;
};
WilcoxonResult wilcoxon_signed_rank(std::span<const double> x, std::span<const double> y);

// The percentile bootstrap interval of mean(numerator) / mean(denominator) with paired
// resampling (the same indices for both): `resamples` resamples of n indices drawn with the
// generator of numeric/rng.h seeded by `seed`; the interval is [r_(floor(B a/2)),
// r_(ceil(B (1 - a/2)) - 1)] of the sorted resampled ratios (0-based), a = 1 - level (Efron &
// Tibshirani 1993, §13.3).
struct RatioInterval {
  double ratio = 0;  // on the data
  double lo = 0;
  double hi = 0;
};
RatioInterval bootstrap_ratio_of_means(std::span<const double> numerator,
                                       std::span<const double> denominator, int resamples,
                                       uint64_t seed, double level = 0.95);

}  // namespace swarmgrid::numeric
