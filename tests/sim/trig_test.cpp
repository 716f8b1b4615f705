// sim::trig against libm. The reference is glibc's long double libm (64-bit significand on
// x86-64, 128-bit on others), i.e. the true value to ~2^-11 double ulp, so the measured error is
// the error of our double result. The contract (sim/trig.h): within 2 ulp for sin and cos on
// [-pi, pi], and for atan and atan2 everywhere; for sin and cos, results near their zeros
// (|value| < 1/16, where an ulp is tiny and range reduction dominates) may instead be within
// 4e-16 absolute.

#include "sim/trig.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "sim/rng.h"

namespace {

namespace trig = swarmgrid::sim::trig;
using swarmgrid::sim::Rng;
using swarmgrid::sim::Stream;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNearZero = 1.0 / 16;  // below this |value|, 4e-16 absolute is accepted
constexpr double kAbsTol = 4e-16;
constexpr double kUlpTol = 2.0;

// Spacing of doubles at the magnitude of `ref` (subnormal spacing below 2^-1022).
long double ulp_at(long double ref) {
  const double r = static_cast<double>(ref);
  if (r == 0.0 || !std::isfinite(r)) return std::numeric_limits<double>::denorm_min();
  int e = std::ilogb(r);
  if (e < -1022) e = -1022;
  return std::ldexp(1.0L, e - 52);
}

struct ErrorStats {
  double max_ulp = 0, max_ulp_arg = 0;          // over every sample
  double max_ulp_far = 0, max_ulp_far_arg = 0;  // over samples with |value| >= kNearZero
  double max_abs = 0, max_abs_arg = 0;
  long failures = 0;
  double first_failure = 0;
  long samples = 0;
};

// Records one sample. `near_zero_abs` enables the absolute allowance (sin and cos only).
void record(ErrorStats& st, double arg, double ours, long double ref, bool near_zero_abs) {
  ++st.samples;
  const long double diff = std::fabs(static_cast<long double>(ours) - ref);
  const double ulps = static_cast<double>(diff / ulp_at(ref));
  const double abs_err = static_cast<double>(diff);
  if (ulps > st.max_ulp) st.max_ulp = ulps, st.max_ulp_arg = arg;
  if (std::fabs(ref) >= kNearZero && ulps > st.max_ulp_far)
    st.max_ulp_far = ulps, st.max_ulp_far_arg = arg;
  if (abs_err > st.max_abs) st.max_abs = abs_err, st.max_abs_arg = arg;
  const bool ok =
      ulps <= kUlpTol || (near_zero_abs && std::fabs(ref) < kNearZero && abs_err <= kAbsTol);
  if (!ok) {
    if (st.failures == 0) st.first_failure = arg;
    ++st.failures;
  }
}

void report(const char* name, const ErrorStats& st) {
  std::printf(
      "[measured] %-6s samples=%ld max_err=%.3f ulp (at %.17g), max_err(|f|>=1/16)=%.3f ulp "
      "(at %.17g), max_abs=%.3g (at %.17g)\n",
      name, st.samples, st.max_ulp, st.max_ulp_arg, st.max_ulp_far, st.max_ulp_far_arg, st.max_abs,
      st.max_abs_arg);
  ::testing::Test::RecordProperty(std::string(name) + "_max_ulp", std::to_string(st.max_ulp));
}

// Arguments for sin/cos on [lo, hi]: a dense even grid, random points, and points clustered
// around every multiple of pi/2 inside (the zeros of sin or cos and the reduction boundaries).
std::vector<double> sincos_args(double lo, double hi) {
  std::vector<double> xs;
  const int grid = 1'000'000;
  for (int k = 0; k <= grid; ++k) xs.push_back(lo + (hi - lo) * k / grid);
  Rng rng(11, Stream::placement);
  for (int k = 0; k < 300'000; ++k) xs.push_back(rng.uniform(lo, hi));
  for (int m = -8; m <= 8; ++m) {
    const double z = m * (kPi / 4);
    for (int e = 1; e <= 52; ++e) {
      for (double s : {-1.0, 1.0}) {
        const double x = z + s * std::ldexp(1.0, -e);
        if (x >= lo && x <= hi) xs.push_back(x);
      }
    }
    double x = z;
    for (int k = 0; k < 64; ++k) {  // the doubles right next to m*pi/4
      if (x >= lo && x <= hi) xs.push_back(x);
      x = std::nextafter(x, kInf);
    }
    x = z;
    for (int k = 0; k < 64; ++k) {
      if (x >= lo && x <= hi) xs.push_back(x);
      x = std::nextafter(x, -kInf);
    }
  }
  for (double t : {0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e-20, 1e-8, 1e-5}) xs.push_back(t);
  return xs;
}

void check_sin_cos(double lo, double hi, const char* tag) {
  ErrorStats s, c, sc;
  for (double x : sincos_args(lo, hi)) {
    record(s, x, trig::sin(x), std::sin(static_cast<long double>(x)), true);
    record(c, x, trig::cos(x), std::cos(static_cast<long double>(x)), true);
    double ss = 0, cc = 0;
    trig::sincos(x, ss, cc);
    record(sc, x, ss, std::sin(static_cast<long double>(x)), true);
    record(sc, x, cc, std::cos(static_cast<long double>(x)), true);
  }
  std::printf("[measured] range %s\n", tag);
  report("sin", s);
  report("cos", c);
  report("sincos", sc);
  EXPECT_EQ(s.failures, 0) << "sin first outside tolerance at x=" << s.first_failure;
  EXPECT_EQ(c.failures, 0) << "cos first outside tolerance at x=" << c.first_failure;
  EXPECT_EQ(sc.failures, 0) << "sincos first outside tolerance at x=" << sc.first_failure;
  // A straight drive rotates the heading by sincos(0): it must be the identity exactly.
  EXPECT_EQ(trig::sin(0.0), 0.0);
  EXPECT_EQ(trig::cos(0.0), 1.0);
  EXPECT_EQ(trig::sin(-0.0), 0.0);
}

TEST(Trig, SinCosWithinTwoUlpOnMinusPiToPi) {
  check_sin_cos(-kPi, kPi, "[-pi, pi]");
}

TEST(Trig, SinCosWithinTwoUlpABitBeyondPi) {
  check_sin_cos(-kPi - 1.0, kPi + 1.0, "[-pi-1, pi+1]");
}

TEST(Trig, AtanWithinTwoUlpOnTheWholeLine) {
  std::vector<double> xs;
  for (int k = -2'000'000; k <= 2'000'000; ++k) xs.push_back(k * 5e-6);  // dense on [-10, 10]
  Rng rng(12, Stream::placement);
  for (int k = 0; k < 1'000'000; ++k) {  // log-uniform magnitudes 1e-320 .. 1e308, both signs
    const double mag = std::pow(10.0, rng.uniform(-320.0, 308.0));
    xs.push_back(rng.uniform() < 0.5 ? -mag : mag);
  }
  for (double t : {0.0, -0.0, 5e-324, -5e-324, DBL_MIN, DBL_MAX, -DBL_MAX, kInf, -kInf, 1.0, -1.0,
                   1e-8, 1e8, 0.4375, 0.6875, 1.1875, 2.4375, 39.0 / 16})
    xs.push_back(t);
  ErrorStats st;
  for (double x : xs) record(st, x, trig::atan(x), std::atan(static_cast<long double>(x)), false);
  report("atan", st);
  EXPECT_EQ(st.failures, 0) << "atan first outside 2 ulp at x=" << st.first_failure;
  EXPECT_EQ(trig::atan(kInf), std::atan(kInf));
  EXPECT_EQ(trig::atan(-kInf), std::atan(-kInf));
  EXPECT_EQ(trig::atan(0.0), 0.0);
  EXPECT_EQ(trig::atan(-0.0), 0.0);
  EXPECT_TRUE(std::isnan(trig::atan(std::nan(""))));
}

TEST(Trig, Atan2WithinTwoUlpInAllQuadrants) {
  ErrorStats st;
  auto one = [&](double y, double x) {
    record(st, y, trig::atan2(y, x),
           std::atan2(static_cast<long double>(y), static_cast<long double>(x)), false);
  };
  // Dense directions around the circle at several radii.
  for (int k = 0; k < 400'000; ++k) {
    const double a = -kPi + 2 * kPi * k / 400'000;
    for (double r : {1e-3, 1.0, 37.0, 1e5}) one(r * std::sin(a), r * std::cos(a));
  }
  // Random points, log-uniform coordinates of both signs (all quadrants, wild ratios).
  Rng rng(13, Stream::placement);
  for (int k = 0; k < 1'000'000; ++k) {
    const double ym = std::pow(10.0, rng.uniform(-300.0, 300.0));
    const double xm = std::pow(10.0, rng.uniform(-300.0, 300.0));
    one(rng.uniform() < 0.5 ? -ym : ym, rng.uniform() < 0.5 ? -xm : xm);
  }
  // Camera-frame-like arguments: lateral offsets of a few cm at distances up to the arena.
  for (int k = 0; k < 500'000; ++k) one(rng.uniform(-20.0, 20.0), rng.uniform(-450.0, 450.0));
  report("atan2", st);
  EXPECT_EQ(st.failures, 0) << "atan2 first outside 2 ulp at y=" << st.first_failure;
}

// Zeros, signs and infinities: the exact special values of C99 Annex F (±0, ±π/2, ±π, the
// branch cut at y = ±0 for x < 0), compared by value like libm. Not checked: the sign of a zero
// result (−0 vs +0 is no error in value and cannot change a trajectory) and both arguments
// infinite (no finite configuration produces them).
TEST(Trig, Atan2ZerosSignsAndInfinitiesMatchLibm) {
  const double vals[] = {0.0,  -0.0, 1e-310, -1e-310, 0.5,    -0.5, 1.0,
                         -1.0, 3.0,  -3.0,   1e300,   -1e300, kInf, -kInf};
  for (double y : vals) {
    for (double x : vals) {
      if (std::isinf(x) && std::isinf(y)) continue;
      const double ours = trig::atan2(y, x), ref = std::atan2(y, x);
      const long double exact =
          std::atan2(static_cast<long double>(y), static_cast<long double>(x));
      if (ref == 0.0 || std::isinf(x) || std::isinf(y) || y == 0.0 || x == 0.0) {
        EXPECT_EQ(ours, ref) << "atan2(" << y << ", " << x << ")";
      } else {
        const double ulps = static_cast<double>(std::fabs(ours - exact) / ulp_at(exact));
        EXPECT_LE(ulps, kUlpTol) << "atan2(" << y << ", " << x << ")";
      }
    }
  }
  // The branch cut: y = −0 with x < 0 is −π, y = +0 is +π.
  EXPECT_EQ(trig::atan2(-0.0, -1.0), -kPi);
  EXPECT_EQ(trig::atan2(0.0, -1.0), kPi);
  EXPECT_EQ(trig::atan2(-0.0, -0.0), -kPi);
  EXPECT_EQ(trig::atan2(0.0, -0.0), kPi);
  EXPECT_TRUE(std::isnan(trig::atan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(trig::atan2(1.0, std::nan(""))));
}

// Small arguments skip the range reduction; the result must stay what the reduction gives,
// including its +0 for −0 (x − k·π/2 with k = −0 is +0).
TEST(Trig, SinCosOfSignedZero) {
  double s = 1, c = 0;
  trig::sincos(-0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_FALSE(std::signbit(s));
  EXPECT_EQ(c, 1.0);
}

}  // namespace
