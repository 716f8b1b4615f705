// exp, log, log1p and pow in double-double arithmetic, rounded once (numeric/portable_math.h).
//
// Error budget (relative, double-double operations each within about 2^-104):
// - log: x = 2^e m with m in [2^-0.5, 2^0.5); ln m = 2 atanh(s), s = (m - 1)/(m + 1), |s| <=
//   0.1716, summed to s^43 (first dropped term below 2^-110 of the sum); e ln 2 with ln 2 in
//   three parts. About 25 operations: below 2^-99.
// - exp: x = k ln 2 + r, |r| <= 0.3466; e^(r / 256) - 1 by Taylor to r^11 (first dropped term
//   below 2^-118), then squared eight times as p <- p (p + 2), which doubles the relative error
//   of 1 + p at most each time: below 2^-98.
// - pow: e^(y ln |x|) with the exponent a double-double, so its absolute error, at most 746 *
//   2^-99, is the result's relative error: below 2^-89 at the extremes of the range, 2^-98 for
//   moderate results.

#include <cmath>
#include <limits>

#include "numeric/double_double.h"
#include "numeric/portable_math.h"

namespace swarmgrid::numeric {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ln 2 in three parts (hi + mid + lo to 160 bits), so that k * hi and k * mid are exact as
// two products and the rest is negligible.
constexpr double kLn2Hi = 0x1.62e42fefa39efp-1;
constexpr double kLn2Mid = 0x1.abc9e3b39803fp-56;
constexpr double kLn2Lo = 0x1.7b57a079a1934p-111;
constexpr double kInvLn2 = 0x1.71547652b82fep0;
constexpr double kSqrtHalf = 0x1.6a09e667f3bcdp-1;

// 1 / n as a double-double, n = 0 .. N - 1 (entry 0 unused).
template <int N>
constexpr auto reciprocals() {
  struct Table {
    DoubleDouble v[N];
  } t{};
  for (int n = 1; n < N; ++n) t.v[n] = 1.0 / DoubleDouble{static_cast<double>(n), 0.0};
  return t;
}
constexpr auto kReciprocal = reciprocals<44>();

// 1 / n! for n = 0 .. 11 (n! is exact in a double).
constexpr auto inverse_factorials() {
  struct Table {
    DoubleDouble v[12];
  } t{};
  double f = 1;
  for (int n = 0; n < 12; ++n) {
    if (n > 1) f *= n;
    t.v[n] = 1.0 / DoubleDouble{f, 0.0};
  }
  return t;
}
constexpr auto kInverseFactorial = inverse_factorials();

DoubleDouble scale(DoubleDouble x, int k) {
  return {std::ldexp(x.hi, k), std::ldexp(x.lo, k)};
}

}  // namespace

DoubleDouble log_dd(DoubleDouble x) {
  int e = 0;
  const double f = std::frexp(x.hi, &e);  // x.hi = f 2^e, f in [0.5, 1)
  if (f < kSqrtHalf) --e;                 // so that m = x 2^-e lies in [2^-0.5, 2^0.5)
  const DoubleDouble m = scale(x, -e);
  const DoubleDouble s = (m - 1.0) / (m + 1.0);
  const DoubleDouble z = s * s;
  // ln m = 2 s (1 + z/3 + z^2/5 + ... + z^21/43).
  DoubleDouble q = kReciprocal.v[43];
  for (int j = 20; j >= 1; --j) q = q * z + kReciprocal.v[2 * j + 1];
  const DoubleDouble ln_m = (s + s) + (s + s) * (z * q);
  if (e == 0) return ln_m;
  const auto k = static_cast<double>(e);
  return ((two_prod(k, kLn2Hi) + two_prod(k, kLn2Mid)) + k * kLn2Lo) + ln_m;
}

Scaled exp_dd(DoubleDouble x) {
  const double k = std::nearbyint(x.hi * kInvLn2);
  const DoubleDouble r =
      ((x - two_prod(k, kLn2Hi)) - two_prod(k, kLn2Mid)) - DoubleDouble{k * kLn2Lo, 0.0};
  const DoubleDouble t = {r.hi * 0x1p-8, r.lo * 0x1p-8};
  // p = e^t - 1 = t + t^2/2! + ... + t^11/11!
  DoubleDouble p = kInverseFactorial.v[11];
  for (int n = 10; n >= 2; --n) p = p * t + kInverseFactorial.v[n];
  p = t + (t * t) * p;
  for (int i = 0; i < 8; ++i) p = p * (p + 2.0);  // (1 + p)^2 - 1
  return {p + 1.0, static_cast<int>(k)};
}

double round_scaled(DoubleDouble m, int k) {
  int e = 0;
  (void)std::frexp(m.hi, &e);
  if (e + k > -1021) return std::ldexp(m.hi, k);  // normal (or overflow): m.hi is rounded already
  // Subnormal: round m 2^(k + 1074) to an integer n, then n 2^-1074 is exact.
  const double a = std::ldexp(m.hi, k + 1074);
  const double b = std::ldexp(m.lo, k + 1074);
  double n = std::nearbyint(a);
  const double rest = (a - n) + b;  // a - n is exact
  const bool odd = std::fmod(n, 2.0) != 0;
  if (rest > 0.5 || (rest == 0.5 && odd)) n += 1;
  if (rest < -0.5 || (rest == -0.5 && odd)) n -= 1;
  return std::ldexp(n, -1074);
}

double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.8) return kInf;  // e^709.79 > the largest double
  if (x < -745.2) return 0.0;  // e^-745.14 < 2^-1075: rounds to zero
  const Scaled e = exp_dd({x, 0.0});
  return round_scaled(e.m, e.k);
}

double log(double x) {
  if (std::isnan(x)) return x;
  if (x < 0) return kNaN;
  if (x == 0) return -kInf;
  if (std::isinf(x)) return x;
  return log_dd({x, 0.0}).hi;
}

double log1p(double x) {
  if (std::isnan(x)) return x;
  if (x < -1) return kNaN;
  if (x == -1) return -kInf;
  if (std::isinf(x)) return x;
  // ln(1 + x) = x - x^2/2 + ... rounds to x when |x| < 2^-60 (also keeps -0 and subnormals).
  if (std::fabs(x) < 0x1p-60) return x;
  return log_dd(two_sum(1.0, x)).hi;
}

double pow(double x, double y) {
  if (y == 0 || x == 1) return 1.0;
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const bool y_integer = std::isfinite(y) && std::nearbyint(y) == y;
  const bool y_odd = y_integer && std::fabs(y) < 0x1p53 && std::fmod(y, 2.0) != 0;
  if (std::isinf(y)) {
    const double a = std::fabs(x);
    if (a == 1) return 1.0;
    return (a > 1) == (y > 0) ? kInf : 0.0;
  }
  if (x == 0 || std::isinf(x)) {
    // 0^y and inf^y: a zero or an infinity, negative only for a negative x and an odd y.
    const bool large = (x == 0) == (y < 0);
    const double magnitude = large ? kInf : 0.0;
    return std::signbit(x) && y_odd ? -magnitude : magnitude;
  }
  if (x < 0 && !y_integer) return kNaN;
  const double sign = x < 0 && y_odd ? -1.0 : 1.0;
  const DoubleDouble t = log_dd({std::fabs(x), 0.0}) * y;
  if (t.hi > 709.8) return sign * kInf;
  if (t.hi < -745.2) return sign * 0.0;
  const Scaled e = exp_dd(t);
  return sign * round_scaled(e.m, e.k);
}

}  // namespace swarmgrid::numeric
