// The statistics against values computed independently: printed tables, textbook examples
// worked in R's documentation, closed forms and small cases worked by hand.

#include "numeric/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace swarmgrid::numeric {
namespace {

TEST(Distributions, NormalMatchesAbramowitzStegunTable26_1) {
  EXPECT_NEAR(normal_cdf(0.0), 0.5, 1e-15);
  EXPECT_NEAR(normal_cdf(1.0), 0.8413447461, 1e-9);
  EXPECT_NEAR(normal_cdf(1.96), 0.9750021048, 1e-9);
  EXPECT_NEAR(normal_cdf(-2.5), 1 - 0.9937903347, 1e-9);
}

TEST(Distributions, ChiSquareMatchesClosedFormsAndTables) {
  // df = 2: Q(1, x/2) = exp(-x/2) exactly.
  for (double x : {0.1, 1.0, 5.0, 11.142857, 40.0}) {
    EXPECT_NEAR(chi_square_sf(x, 2), std::exp(-x / 2), 1e-13 * std::max(1.0, std::exp(-x / 2)));
  }
  // df = 1: P(X > x) = erfc(sqrt(x/2)).
  for (double x : {0.5, 3.841459, 10.0}) {
    EXPECT_NEAR(chi_square_sf(x, 1), std::erfc(std::sqrt(x / 2)), 1e-12);
  }
  // Upper 5 % and 0.1 % points from the usual printed table (e.g. A&S Table 26.8).
  EXPECT_NEAR(chi_square_sf(11.0705, 5), 0.05, 1e-5);
  EXPECT_NEAR(chi_square_sf(18.3070, 10), 0.05, 1e-5);
  EXPECT_NEAR(chi_square_sf(27.8772, 9), 0.001, 1e-6);
  EXPECT_NEAR(regularized_gamma_p(3, 2.0), 1 - std::exp(-2.0) * (1 + 2 + 2), 1e-13);
}

TEST(Distributions, StudentTMatchesClosedFormsAndTables) {
  for (double t : {-3.0, -0.5, 0.0, 0.7, 4.0}) {
    // df = 1 is the Cauchy distribution; df = 2 has F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / std::numbers::pi, 1e-12);
    EXPECT_NEAR(student_t_cdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-12);
  }
  // Two-sided 5 % critical values of the printed t table.
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.042, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 42), 2.018, 1e-3);
  EXPECT_NEAR(student_t_quantile(0.025, 10), -2.228, 1e-3);
  // I_x(a, b) = P(Binomial(a + b - 1, x) >= a): I_0.4(2, 3) = 1 - 0.6^4 - 4 * 0.4 * 0.6^3 = 0.5248.
  EXPECT_NEAR(regularized_beta(2, 3, 0.4), 0.5248, 1e-12);
}

TEST(Ranks, TiesGetTheMeanRank) {
  const std::vector<double> v{3.0, 1.0, 3.0, 2.0, 3.0};
  EXPECT_EQ(mid_ranks(v), (std::vector<double>{4, 1, 4, 2, 4}));
}

// Hollander & Wolfe (1973), Nonparametric Statistical Methods, pp. 139-140: times to round
// first base by three methods for 22 players (the example of R's friedman.test). R gives
// "Friedman chi-squared = 11.143, df = 2, p-value = 0.003805".
BlockTable rounding_times() {
  const double data[22][3] = {
      {5.40, 5.50, 5.55}, {5.85, 5.70, 5.75}, {5.20, 5.60, 5.50}, {5.55, 5.50, 5.40},
      {5.90, 5.85, 5.70}, {5.45, 5.55, 5.60}, {5.40, 5.40, 5.35}, {5.45, 5.50, 5.35},
      {5.25, 5.15, 5.00}, {5.85, 5.80, 5.70}, {5.25, 5.20, 5.10}, {5.65, 5.55, 5.45},
      {5.60, 5.35, 5.45}, {5.05, 5.00, 4.95}, {5.50, 5.50, 5.40}, {5.45, 5.55, 5.50},
      {5.55, 5.55, 5.35}, {5.45, 5.50, 5.55}, {5.50, 5.45, 5.25}, {5.65, 5.60, 5.40},
      {5.70, 5.65, 5.55}, {6.30, 6.30, 6.25}};
  BlockTable t{22, 3, {}};
  for (const auto& row : data) t.values.insert(t.values.end(), row, row + 3);
  return t;
}

TEST(Friedman, RoundingFirstBaseExample) {
  const FriedmanResult r = friedman_test(rounding_times());
  EXPECT_EQ(r.rank_sums, (std::vector<double>{53, 47, 32}));
  EXPECT_DOUBLE_EQ(r.sum_squared_ranks, 306);
  EXPECT_NEAR(r.statistic, 11.142857142857, 1e-9);
  EXPECT_NEAR(r.p_value, 0.003805, 5e-7);
}

TEST(Friedman, ConoverPostTestOnTheRoundingExample) {
  // By hand (Conover 1999, p. 371): b = 22, k = 3, A = 306, sum R^2 = 53^2 + 47^2 + 32^2 = 6042;
  // critical difference = t_{0.975, 42} sqrt(2 (22 * 306 - 6042) / 42) = 2.018 * 5.732 = 11.57.
  // R_1 - R_3 = 21 and R_2 - R_3 = 15 both exceed it: only "wide angle" survives.
  EXPECT_EQ(race_survivors(rounding_times(), 0.95), (std::vector<bool>{false, false, true}));
  // At 99.9 % confidence the Friedman p = 0.0038 is not small enough: nobody is eliminated.
  EXPECT_EQ(race_survivors(rounding_times(), 0.999), (std::vector<bool>{true, true, true}));
}

TEST(Friedman, AllTiedBlocksGiveNoEvidence) {
  const BlockTable m{6, 4, std::vector<double>(24, 1.0)};
  const FriedmanResult r = friedman_test(m);
  EXPECT_EQ(r.p_value, 1.0);
  EXPECT_EQ(race_survivors(m, 0.95), std::vector<bool>(4, true));
}

// Differences 1..n (ranks 1..n), the largest ranks that fit made negative so that W- = w_minus.
void signed_ranks(int n, int w_minus, std::vector<double>& x, std::vector<double>& y) {
  x.assign(n, 0.0);
  y.assign(n, 0.0);
  for (int i = 1; i <= n; ++i) x[i - 1] = i;
  for (int r = n; r >= 1 && w_minus > 0; --r) {
    if (r <= w_minus) x[r - 1] = -r, w_minus -= r;
  }
  ASSERT_EQ(w_minus, 0);
}

TEST(Wilcoxon, HollanderWolfeDepressionExample) {
  // Hollander & Wolfe (1973) p. 29 (R's wilcox.test example): paired Hamilton depression
  // scores; R gives V = 40 and the one-sided p = 0.01953 = 10/512, so two-sided 0.0390625.
  const std::vector<double> x{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const WilcoxonResult w = wilcoxon_signed_rank(x, y);
  EXPECT_TRUE(w.exact);
  EXPECT_EQ(w.n, 9);
  EXPECT_EQ(w.w_plus, 40);
  EXPECT_EQ(w.w_minus, 5);
  EXPECT_NEAR(w.p_value, 20.0 / 512, 1e-15);
}

TEST(Wilcoxon, ExactCriticalValuesOfThePublishedTable) {
  // Two-sided alpha = 0.05 critical values of T = min(W+, W-) (e.g. Wilcoxon, Katti & Wilcox
  // 1970; every textbook table): n = 6: 0, n = 10: 8, n = 20: 52. T at the critical value
  // rejects, one more does not.
  const struct { int n, critical; } table[] = {{6, 0}, {10, 8}, {20, 52}};
  for (const auto& row : table) {
    std::vector<double> x, y;
    signed_ranks(row.n, row.critical, x, y);
    EXPECT_EQ(wilcoxon_signed_rank(x, y).w_minus, row.critical);
    EXPECT_LE(wilcoxon_signed_rank(x, y).p_value, 0.05) << "n = " << row.n;
    signed_ranks(row.n, row.critical + 1, x, y);
    EXPECT_GT(wilcoxon_signed_rank(x, y).p_value, 0.05) << "n = " << row.n;
  }
  // By hand: n = 3, all positive: P(W- <= 0) = 1/8, two-sided 1/4. n = 10, W- = 8: 25 of the
  // 1024 sign patterns have W- <= 8, so p = 50/1024.
  std::vector<double> x, y;
  signed_ranks(3, 0, x, y);
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(x, y).p_value, 0.25);
  signed_ranks(10, 8, x, y);
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(x, y).p_value, 50.0 / 1024);
}

TEST(Wilcoxon, NormalApproximationWithTiesAndContinuity) {
  // d = (-1, 1, 1, 2, 2, 2, 3, 3, 4, 5) and a zero difference that is dropped. |d| ranks:
  // 1,1,1 -> 2; 2,2,2 -> 5; 3,3 -> 7.5; 4 -> 9; 5 -> 10. W- = 2, W+ = 53. Ties: 24 + 24 + 6 = 54.
  // sigma^2 = 10*11*21/24 - 54/48 = 95.125; z = (53 - 27.5 - 0.5) / sqrt(95.125) = 2.5632601;
  // p = 2 (1 - Phi(z)) = erfc(z / sqrt 2) = 0.0103694340 (worked in Python's math.erfc).
  const std::vector<double> x{-1, 1, 1, 2, 2, 2, 3, 3, 4, 5, 7};
  const std::vector<double> y{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 7};
  const WilcoxonResult w = wilcoxon_signed_rank(x, y);
  EXPECT_FALSE(w.exact);
  EXPECT_EQ(w.n, 10);
  EXPECT_EQ(w.w_plus, 53);
  EXPECT_EQ(w.w_minus, 2);
  EXPECT_NEAR(w.p_value, 0.010369434018623329, 1e-12);
  // The statistic is symmetric in the two samples.
  EXPECT_NEAR(wilcoxon_signed_rank(y, x).p_value, w.p_value, 1e-15);
}

TEST(Wilcoxon, NoDifferencesMeansNoEvidence) {
  const std::vector<double> x{1, 2, 3};
  const WilcoxonResult w = wilcoxon_signed_rank(x, x);
  EXPECT_EQ(w.n, 0);
  EXPECT_EQ(w.p_value, 1.0);
}

TEST(Bootstrap, RatioOfMeansSmallCaseByHand) {
  // Pairs (1, 1) and (3, 1): a resample takes pair 1 twice (ratio 1, probability 1/4), both
  // (ratio 2, 1/2) or pair 2 twice (ratio 3, 1/4), so the 2.5 % and 97.5 % points are 1 and 3.
  const std::vector<double> num{1, 3};
  const std::vector<double> den{1, 1};
  const RatioInterval r = bootstrap_ratio_of_means(num, den, 10000, 7);
  EXPECT_DOUBLE_EQ(r.ratio, 2.0);
  EXPECT_DOUBLE_EQ(r.lo, 1.0);
  EXPECT_DOUBLE_EQ(r.hi, 3.0);
}

TEST(Bootstrap, ProportionalSamplesGiveAPointInterval) {
  const std::vector<double> den{3.0, 1.5, 8.0, 2.25, 4.0};
  std::vector<double> num;
  for (double d : den) num.push_back(0.5 * d);
  const RatioInterval r = bootstrap_ratio_of_means(num, den, 2000, 1);
  EXPECT_DOUBLE_EQ(r.ratio, 0.5);
  EXPECT_DOUBLE_EQ(r.lo, 0.5);
  EXPECT_DOUBLE_EQ(r.hi, 0.5);
}

TEST(Bootstrap, SameSeedSameIntervalAndItBracketsTheEstimate) {
  std::vector<double> num, den;
  for (int i = 0; i < 40; ++i) {
    den.push_back(10.0 + (i * 37 % 11));
    num.push_back(9.0 + (i * 53 % 13));
  }
  const RatioInterval a = bootstrap_ratio_of_means(num, den, 5000, 3);
  const RatioInterval b = bootstrap_ratio_of_means(num, den, 5000, 3);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_LT(a.lo, a.ratio);
  EXPECT_GT(a.hi, a.ratio);
  EXPECT_THROW(bootstrap_ratio_of_means(num, std::vector<double>{1.0}, 10, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace swarmgrid::numeric
