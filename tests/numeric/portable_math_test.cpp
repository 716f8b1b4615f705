// numeric/portable_math.h against a long-double reference (glibc's expl, logl, log1pl, powl,
// lgammal and erfcl, good to a few units of the 64-bit significand: under 2^-9 ulp of a
// double). Each result must lie within 0.5 + 2^-9 ulp of the reference and, wherever the
// reference is farther than 2^-9 ulp from a midpoint between two doubles (so that it can tell
// which way the exact value rounds), equal the reference rounded to double: the functions are
// correctly rounded there. The arguments cover each function's range and the places where the
// algorithms switch or the result is hard (near 1 for log, the zeros of ln Γ, subnormal
// results), drawn from our own generator so that every run checks the same ones.

#include "numeric/portable_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "numeric/double_double.h"
#include "numeric/rng.h"

namespace swarmgrid::numeric {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long double kReferenceError = 1.0L / 512;  // in ulps of a double

struct Tally {
  int checked = 0;
  int undecided = 0;  // the reference within its error of a midpoint
  long double worst = 0;
};

// The ulp of the doubles around v (the binade of v; 2^-1074 for subnormals).
long double ulp_at(long double v) {
  if (v == 0) return std::ldexp(1.0L, -1074);
  const int e = std::ilogb(v);
  return std::ldexp(1.0L, std::max(e, -1022) - 52);
}

void compare(Tally& tally, const std::string& what, double mine, long double reference) {
  ++tally.checked;
  if (!std::isfinite(reference) || std::fabs(reference) > std::numeric_limits<double>::max()) {
    EXPECT_EQ(mine, static_cast<double>(reference)) << what;
    return;
  }
  const long double ulp = ulp_at(reference);
  const long double error = std::fabs((static_cast<long double>(mine) - reference) / ulp);
  tally.worst = std::max(tally.worst, error);
  EXPECT_LE(error, 0.5L + kReferenceError)
      << what << " = " << std::hexfloat << mine << ", reference " << reference;
  const double rounded = static_cast<double>(reference);
  const long double from_midpoint =
      0.5L - std::fabs((reference - static_cast<long double>(rounded)) / ulp);
  if (from_midpoint > kReferenceError) {
    EXPECT_EQ(mine, rounded) << what << " = " << std::hexfloat << mine << ", reference "
                             << reference;
  } else {
    ++tally.undecided;
  }
}

// Draws x from `draw` n times and compares f(x) with reference(x).
void sweep(const char* name, int n, const std::function<double(Rng&)>& draw,
           const std::function<double(double)>& f,
           const std::function<long double(long double)>& reference, uint64_t seed) {
  Rng rng(seed);
  Tally tally;
  for (int i = 0; i < n; ++i) {
    const double x = draw(rng);
    std::ostringstream what;
    what << name << "(" << std::hexfloat << x << ")";
    compare(tally, what.str(), f(x), reference(x));
  }
  std::printf("[measured] %s: %d arguments, worst %.4Lf ulp from the reference, %d undecided\n",
              name, tally.checked, tally.worst, tally.undecided);
  EXPECT_LE(tally.undecided, n / 100) << name;
}

double log_uniform(Rng& r, double lo, double hi) {
  return std::exp(r.uniform(std::log(lo), std::log(hi)));  // the test's own draw: libm is fine
}

TEST(PortableMath, ExpIsCorrectlyRounded) {
  auto f = [](double x) { return numeric::exp(x); };
  auto ref = [](long double x) { return std::exp(x); };
  sweep(
      "exp", 3000, [](Rng& r) { return r.uniform(-745.2, 709.8); }, f, ref, 1);
  sweep(
      "exp", 3000, [](Rng& r) { return r.uniform(-1, 1); }, f, ref, 2);
  sweep(
      "exp", 1000, [](Rng& r) { return r.uniform(-1e-10, 1e-10); }, f, ref, 3);
  sweep(
      "exp (subnormal results)", 2000, [](Rng& r) { return r.uniform(-745.13, -708.4); }, f, ref,
      4);
}

TEST(PortableMath, LogIsCorrectlyRounded) {
  auto f = [](double x) { return numeric::log(x); };
  auto ref = [](long double x) { return std::log(x); };
  sweep(
      "log", 3000, [](Rng& r) { return log_uniform(r, 1e-320, 1.7e308); }, f, ref, 5);
  sweep(
      "log", 3000, [](Rng& r) { return r.uniform(0.5, 2); }, f, ref, 6);
  sweep(
      "log (near 1)", 2000, [](Rng& r) { return 1 + r.uniform(-1e-6, 1e-6); }, f, ref, 7);
}

TEST(PortableMath, Log1pIsCorrectlyRounded) {
  auto f = [](double x) { return numeric::log1p(x); };
  auto ref = [](long double x) { return std::log1p(x); };
  sweep(
      "log1p", 3000,
      [](Rng& r) { return (r.uniform() < 0.5 ? -1 : 1) * log_uniform(r, 1e-300, 0.999); }, f, ref,
      8);
  sweep(
      "log1p", 1000, [](Rng& r) { return log_uniform(r, 1, 1e300); }, f, ref, 9);
}

TEST(PortableMath, PowIsCorrectlyRounded) {
  Tally tally;
  Rng rng(10);
  for (int i = 0; i < 6000; ++i) {
    // Half general, half as CMA-ES and the race use it: a base in (0, 1) to a whole power.
    const bool general = i % 2 == 0;
    const double x = general ? log_uniform(rng, 1e-3, 1e3) : rng.uniform(0, 1);
    const double y = general ? rng.uniform(-100, 100) : std::round(rng.uniform(1, 2000));
    std::ostringstream what;
    what << "pow(" << std::hexfloat << x << ", " << y << ")";
    compare(tally, what.str(), numeric::pow(x, y),
            std::pow(static_cast<long double>(x), static_cast<long double>(y)));
  }
  std::printf("[measured] pow: %d arguments, worst %.4Lf ulp, %d undecided\n", tally.checked,
              tally.worst, tally.undecided);
  EXPECT_LE(tally.undecided, 60);
}

TEST(PortableMath, LogGammaIsCorrectlyRounded) {
  auto f = [](double x) { return numeric::log_gamma(x); };
  auto ref = [](long double x) { return std::lgamma(x); };
  sweep(
      "log_gamma", 3000, [](Rng& r) { return r.uniform(0, 30); }, f, ref, 11);
  sweep(
      "log_gamma", 2000, [](Rng& r) { return log_uniform(r, 1e-300, 2.5e305); }, f, ref, 12);
  sweep(
      "log_gamma (near its zeros)", 2000,
      [](Rng& r) { return (r.uniform() < 0.5 ? 1 : 2) + r.uniform(-0.3, 0.3); }, f, ref, 13);
  sweep(
      "log_gamma (closer to its zeros)", 2000,
      [](Rng& r) { return (r.uniform() < 0.5 ? 1 : 2) + r.uniform(-1e-9, 1e-9); }, f, ref, 14);
  // The statistics' arguments: halves of whole numbers (degrees of freedom over 2).
  sweep(
      "log_gamma (halves)", 2000, [](Rng& r) { return 0.5 * std::round(r.uniform(1, 4e5)); }, f,
      ref, 15);
}

TEST(PortableMath, ErfcIsCorrectlyRounded) {
  auto f = [](double x) { return numeric::erfc(x); };
  auto ref = [](long double x) { return std::erfc(x); };
  sweep(
      "erfc", 3000, [](Rng& r) { return r.uniform(-6, 6); }, f, ref, 16);
  sweep(
      "erfc (tail, subnormal at the end)", 2000, [](Rng& r) { return r.uniform(1.9, 27.3); }, f,
      ref, 17);
  sweep(
      "erfc (small)", 1000,
      [](Rng& r) { return (r.uniform() < 0.5 ? -1 : 1) * log_uniform(r, 1e-20, 2.1); }, f, ref, 18);
}

// Values whose correctly rounded double is known (computed to 200 bits with mpmath).
TEST(PortableMath, KnownValues) {
  EXPECT_EQ(numeric::log(2.0), 0x1.62e42fefa39efp-1);
  EXPECT_EQ(numeric::exp(1.0), 0x1.5bf0a8b145769p+1);
  EXPECT_EQ(numeric::log_gamma(0.5), 0x1.250d048e7a1bdp-1);  // ln sqrt(π)
  EXPECT_EQ(numeric::log_gamma(3.0), 0x1.62e42fefa39efp-1);  // ln 2
  EXPECT_EQ(numeric::log_gamma(1e-300), 0x1.5963447f87fb5p+9);
  EXPECT_EQ(numeric::log_gamma(1e300), 0x1.017f38e7a1ab5p+1006);
  EXPECT_EQ(numeric::erfc(1.0), 0x1.4226162fbddd5p-3);
  EXPECT_EQ(numeric::erfc(-1.0), 0x1.d7bb3d3a08445p+0);
  EXPECT_EQ(numeric::erfc(10.0), 0x1.7d8a7f2a8a2d0p-149);
  EXPECT_EQ(numeric::exp(-745.0), 0x1p-1074);
  EXPECT_EQ(numeric::pow(1.2, 0.6), 0x1.1d980099ba149p+0);
  // Exact results come out exact.
  EXPECT_EQ(numeric::pow(10.0, 6.0), 1e6);
  EXPECT_EQ(numeric::pow(2.0, -1074.0), 0x1p-1074);
  EXPECT_EQ(numeric::pow(0.5, 3.0), 0.125);
  EXPECT_EQ(numeric::log(1.0), 0.0);
  EXPECT_EQ(numeric::log(0x1p-1074), -0x1.74385446d71c3p+9);
  EXPECT_EQ(numeric::exp(0.0), 1.0);
  EXPECT_EQ(numeric::log_gamma(1.0), 0.0);
  EXPECT_EQ(numeric::log_gamma(2.0), 0.0);
  EXPECT_EQ(numeric::erfc(0.0), 1.0);
}

// The special values of C99 Annex F (and ln Γ's domain).
TEST(PortableMath, SpecialValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(numeric::exp(kInf), kInf);
  EXPECT_EQ(numeric::exp(-kInf), 0.0);
  EXPECT_EQ(numeric::exp(710.0), kInf);
  EXPECT_EQ(numeric::exp(-746.0), 0.0);
  EXPECT_TRUE(std::isnan(numeric::exp(nan)));
  EXPECT_EQ(numeric::log(0.0), -kInf);
  EXPECT_EQ(numeric::log(-0.0), -kInf);
  EXPECT_TRUE(std::isnan(numeric::log(-1.0)));
  EXPECT_EQ(numeric::log(kInf), kInf);
  EXPECT_EQ(numeric::log1p(-1.0), -kInf);
  EXPECT_TRUE(std::signbit(numeric::log1p(-0.0)));
  EXPECT_EQ(numeric::log1p(1e-300), 1e-300);
  EXPECT_TRUE(std::isnan(numeric::log1p(-2.0)));
  EXPECT_EQ(numeric::pow(nan, 0.0), 1.0);
  EXPECT_EQ(numeric::pow(1.0, nan), 1.0);
  EXPECT_TRUE(std::isnan(numeric::pow(-2.0, 0.5)));
  EXPECT_EQ(numeric::pow(-2.0, 3.0), -8.0);
  EXPECT_EQ(numeric::pow(-2.0, -2.0), 0.25);
  EXPECT_EQ(numeric::pow(-0.0, -3.0), -kInf);
  EXPECT_EQ(numeric::pow(0.0, -2.0), kInf);
  EXPECT_TRUE(std::signbit(numeric::pow(-0.0, 3.0)));
  EXPECT_EQ(numeric::pow(-1.0, kInf), 1.0);
  EXPECT_EQ(numeric::pow(0.5, -kInf), kInf);
  EXPECT_EQ(numeric::pow(2.0, -kInf), 0.0);
  EXPECT_EQ(numeric::pow(-kInf, 3.0), -kInf);
  EXPECT_EQ(numeric::pow(-kInf, -3.0), 0.0);
  EXPECT_TRUE(std::signbit(numeric::pow(-kInf, -3.0)));
  EXPECT_EQ(numeric::pow(kInf, -1.0), 0.0);
  EXPECT_EQ(numeric::pow(10.0, 400.0), kInf);
  EXPECT_EQ(numeric::pow(10.0, -400.0), 0.0);
  EXPECT_TRUE(std::isnan(numeric::log_gamma(0.0)));
  EXPECT_TRUE(std::isnan(numeric::log_gamma(-1.5)));
  EXPECT_EQ(numeric::log_gamma(kInf), kInf);
  const double largest = 0x1.754d9278b51a7p+1014;  // ln Γ just below the largest double
  EXPECT_TRUE(std::isfinite(numeric::log_gamma(largest)));
  EXPECT_EQ(numeric::log_gamma(std::nextafter(largest, kInf)), kInf);
  EXPECT_EQ(numeric::erfc(kInf), 0.0);
  EXPECT_EQ(numeric::erfc(-kInf), 2.0);
  EXPECT_EQ(numeric::erfc(30.0), 0.0);
  EXPECT_EQ(numeric::erfc(-30.0), 2.0);
  EXPECT_TRUE(std::isnan(numeric::erfc(nan)));
}

// two_sum and two_prod are exact: hi + lo is a + b (a * b) to the last bit, checked in 128-bit
// integers (a common scale of 2^-104 for values in [2^-30, 2^20) and products in [1, 4)).
TEST(DoubleDouble, TwoSumAndTwoProdAreExact) {
  __extension__ using i128 = __int128;
  auto at_scale = [](double v, int e) {  // v 2^-e as an integer (v a multiple of 2^e)
    int exponent = 0;
    const double m = std::frexp(v, &exponent);  // v = m 2^exponent, |m| in [0.5, 1)
    auto mantissa = static_cast<i128>(std::ldexp(m, 53));
    const int shift = exponent - 53 - e;
    if (shift >= 0) return mantissa << shift;
    EXPECT_EQ(mantissa % (static_cast<i128>(1) << -shift), 0) << "not a multiple of 2^e";
    return mantissa / (static_cast<i128>(1) << -shift);
  };
  Rng rng(19);
  for (int i = 0; i < 20000; ++i) {
    const double a = rng.uniform(1, 2);
    const double b = rng.uniform(1, 2);
    const DoubleDouble p = two_prod(a, b);
    const i128 exact = at_scale(a, -52) * at_scale(b, -52);  // a b 2^104
    ASSERT_EQ(at_scale(p.hi, -104) + (p.lo == 0 ? 0 : at_scale(p.lo, -104)), exact);
    const double c = (rng.uniform() < 0.5 ? -1 : 1) * log_uniform(rng, 0x1p-30, 0x1p20);
    const DoubleDouble s = two_sum(a, c);
    const int scale = std::min(std::ilogb(a), std::ilogb(c)) - 52;
    const i128 sum = at_scale(a, scale) + at_scale(c, scale);
    const i128 hi = s.hi == 0 ? 0 : at_scale(s.hi, scale);
    const i128 lo = s.lo == 0 ? 0 : at_scale(s.lo, scale);
    ASSERT_EQ(hi + lo, sum) << std::hexfloat << a << " + " << c;
  }
}

}  // namespace
}  // namespace swarmgrid::numeric
