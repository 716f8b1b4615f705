#pragma once

// Double-double arithmetic: a number held as the unevaluated sum hi + lo of two doubles with
// |lo| <= ulp(hi) / 2, about 106 significant bits. The error-free transformations are Knuth's
// two-sum (TAOCP vol. 2, §4.2.2) and Dekker's split and two-product (Dekker 1971, "A
// floating-point technique for extending the available precision", without a fused
// multiply-add); the sum and quotient are the accurate ones of Hida, Li & Bailey (2001,
// "Algorithms for quad-double precision floating point arithmetic"), whose relative error stays
// near 2^-104 even when the operands cancel. Only IEEE +, -, *, / and comparisons are used, so
// every machine computes the same bits (the build forbids contraction: -ffp-contract=off).

#include <cstdint>

namespace swarmgrid::numeric {

struct DoubleDouble {
  double hi = 0;
  double lo = 0;
};

// a + b exactly as s + e, for any a and b (no overflow).
constexpr DoubleDouble two_sum(double a, double b) {
  const double s = a + b;
  const double v = s - a;
  return {s, (a - (s - v)) + (b - v)};
}

// a + b exactly as s + e when a == 0 or |a| >= |b|.
constexpr DoubleDouble fast_two_sum(double a, double b) {
  const double s = a + b;
  return {s, b - (s - a)};
}

// a as hi + lo with 26 bits in each part (Dekker's split; |a| above 2^996 is scaled first so
// that the splitting product cannot overflow).
constexpr DoubleDouble split(double a) {
  constexpr double kSplitter = 134217729.0;  // 2^27 + 1
  constexpr double kBig = 0x1p996;
  if (a > kBig || a < -kBig) {
    const double s = a * 0x1p-28;
    const double t = kSplitter * s;
    const double hi = t - (t - s);
    return {hi * 0x1p28, (s - hi) * 0x1p28};
  }
  const double t = kSplitter * a;
  const double hi = t - (t - a);
  return {hi, a - hi};
}

// a * b exactly as p + e (unless the product overflows or e underflows).
constexpr DoubleDouble two_prod(double a, double b) {
  const double p = a * b;
  const DoubleDouble x = split(a), y = split(b);
  return {p, ((x.hi * y.hi - p) + x.hi * y.lo + x.lo * y.hi) + x.lo * y.lo};
}

constexpr DoubleDouble operator-(DoubleDouble a) {
  return {-a.hi, -a.lo};
}

constexpr DoubleDouble operator+(DoubleDouble a, DoubleDouble b) {
  DoubleDouble s = two_sum(a.hi, b.hi);
  const DoubleDouble t = two_sum(a.lo, b.lo);
  s = fast_two_sum(s.hi, s.lo + t.hi);
  return fast_two_sum(s.hi, s.lo + t.lo);
}

constexpr DoubleDouble operator+(DoubleDouble a, double b) {
  const DoubleDouble s = two_sum(a.hi, b);
  return fast_two_sum(s.hi, s.lo + a.lo);
}

constexpr DoubleDouble operator+(double a, DoubleDouble b) {
  return b + a;
}

constexpr DoubleDouble operator-(DoubleDouble a, DoubleDouble b) {
  return a + -b;
}

constexpr DoubleDouble operator-(DoubleDouble a, double b) {
  return a + -b;
}

constexpr DoubleDouble operator-(double a, DoubleDouble b) {
  return -b + a;
}

constexpr DoubleDouble operator*(DoubleDouble a, DoubleDouble b) {
  const DoubleDouble p = two_prod(a.hi, b.hi);
  return fast_two_sum(p.hi, p.lo + (a.hi * b.lo + a.lo * b.hi));
}

constexpr DoubleDouble operator*(DoubleDouble a, double b) {
  const DoubleDouble p = two_prod(a.hi, b);
  return fast_two_sum(p.hi, p.lo + a.lo * b);
}

constexpr DoubleDouble operator*(double a, DoubleDouble b) {
  return b * a;
}

// The quotient in three steps of long division, each correcting the remainder.
constexpr DoubleDouble operator/(DoubleDouble a, DoubleDouble b) {
  const double q1 = a.hi / b.hi;
  DoubleDouble r = a - b * q1;
  const double q2 = r.hi / b.hi;
  r = r - b * q2;
  const double q3 = r.hi / b.hi;
  return fast_two_sum(q1, q2) + q3;
}

constexpr DoubleDouble operator/(DoubleDouble a, double b) {
  return a / DoubleDouble{b, 0.0};
}

constexpr DoubleDouble operator/(double a, DoubleDouble b) {
  return DoubleDouble{a, 0.0} / b;
}

// The kernels the elementary and special functions share (elementary.cpp). Their results are
// double-doubles with a relative error below 2^-98 (the bounds are derived beside them and
// checked in tests/numeric/portable_math_test.cpp).

// ln x for x > 0 finite (x.hi may be subnormal).
DoubleDouble log_dd(DoubleDouble x);

// e^x as m * 2^k with m in [2^-0.5, 2^0.5], for |x.hi| <= 746.
struct Scaled {
  DoubleDouble m;
  int k = 0;
};
Scaled exp_dd(DoubleDouble x);

// m * 2^k (m normalised, m.hi > 0) rounded once to the nearest double, ties to even, also where
// the result is subnormal (rounded at 2^-1074) or overflows (+inf).
double round_scaled(DoubleDouble m, int k);

}  // namespace swarmgrid::numeric
