#include "sim/trig.h"

#include <array>
#include <cmath>

// Range reduction by Cody & Waite (1980): x = k·π/2 + r with π/2 split into three parts so that
// k·part is exact for |k| < 2^20; then Taylor polynomials on |r| ≤ π/4, where the first dropped
// term is below 1e-19. Coefficients are 1/n! rounded to double.
namespace swarmgrid::sim::trig {
namespace {

constexpr double kPio2Hi = 1.57079632673412561417e+00;   // first 33 bits of π/2
constexpr double kPio2Mid = 6.07710050630396597660e-11;  // next 33 bits
constexpr double kPio2Lo = 2.02226624879595063154e-21;   // the rest
constexpr double kTwoOverPi = 6.36619772367581382433e-01;
// atan(c) for the reduction points c = 0.5, 1, 1.5, ∞, each as a double plus the remainder
// (computed to 60 digits), so that adding the base loses no accuracy.
constexpr double kAtanHi[4] = {0.4636476090008061, 0.7853981633974483, 0.982793723247329,
                               1.5707963267948966};
constexpr double kAtanLo[4] = {2.2698777452961687e-17, 3.061616997868383e-17,
                               1.3903311031230998e-17, 6.123233995736766e-17};
constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;
constexpr double kPio2Full = 1.5707963267948966, kPio2FullLo = 6.123233995736766e-17;

// n! is exact in a double for n ≤ 22, so 1/n! is the correctly rounded coefficient.
constexpr double inv_factorial(int n) {
  double f = 1;
  for (int k = 2; k <= n; ++k) f *= k;
  return 1.0 / f;
}

// Coefficients of a Taylor series, highest order first, evaluated at compile time.
template <int Count, typename Term>
constexpr std::array<double, Count> series(Term term) {
  std::array<double, Count> c{};
  for (int k = 0; k < Count; ++k) c[k] = term(Count - 1 - k);
  return c;
}
// sin: (−1)^k / (2k+3)!  for k = 0..8 (r³ … r^19).
constexpr auto kSin =
    series<9>([](int k) { return (k % 2 ? 1.0 : -1.0) * inv_factorial(2 * k + 3); });
// cos: (−1)^k / (2k+4)!  for k = 0..8 (r⁴ … r^20).
constexpr auto kCos =
    series<9>([](int k) { return (k % 2 ? -1.0 : 1.0) * inv_factorial(2 * k + 4); });
// atan: (−1)^(k+1) / (2k+3)  for k = 0..22 (t³ … t^47).
constexpr auto kAtan = series<23>([](int k) { return (k % 2 ? 1.0 : -1.0) / (2 * k + 3); });

template <size_t N>
double horner(const std::array<double, N>& c, double z) {
  double p = c[0];
  for (size_t k = 1; k < N; ++k) p = p * z + c[k];
  return p;
}

// sin(r) for |r| ≤ π/4: r − r³/3! + … − r^19/19!.
double sin_kernel(double r) {
  const double z = r * r;
  return r + r * (z * horner(kSin, z));
}

// cos(r) for |r| ≤ π/4: 1 − r²/2! + … + r^20/20!.
double cos_kernel(double r) {
  const double z = r * r;
  // 1 − z/2 + z²·p, with the large part added last to keep the rounding small.
  const double half = 0.5 * z;
  const double w = 1.0 - half;
  return w + (((1.0 - w) - half) + z * z * horner(kCos, z));
}

// Quadrant k (mod 4) and remainder r of x = k·π/2 + r.
int reduce(double x, double& r) {
  // Below 0.78 (< π/4), x·2/π < 0.4966 rounds to k = ±0 and r = ((x − k·a) − k·b) − k·c is x,
  // or +0 for x = −0: the same as x + 0, without the call to nearbyint (the per-period rotations
  // are all this small).
  if (std::fabs(x) < 0.78) {
    r = x + 0.0;
    return 0;
  }
  const double k = std::nearbyint(x * kTwoOverPi);
  r = ((x - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;
  return static_cast<int>(static_cast<long long>(k) & 3);
}

// atan on |t| ≤ 7/16: t − t³/3 + t⁵/5 − … − t^47/47 (first dropped term < 1e-18).
double atan_kernel(double t) {
  const double z = t * t;
  return t + t * (z * horner(kAtan, z));
}

}  // namespace

void sincos(double x, double& s, double& c) {
  if (!std::isfinite(x)) {
    s = c = x - x;  // NaN
    return;
  }
  double r;
  const int q = reduce(x, r);
  const double sr = sin_kernel(r), cr = cos_kernel(r);
  switch (q) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

double sin(double x) {
  double s, c;
  sincos(x, s, c);
  return s;
}

double cos(double x) {
  double s, c;
  sincos(x, s, c);
  return c;
}

// Reduction points as in fdlibm's s_atan.c (Sun, 1993): atan(a) = atan(c) + atan(t) with
// t = (a − c)/(1 + a·c), c ∈ {0.5, 1, 1.5, ∞} chosen by a's interval, so that |t| ≤ 7/16 and the
// base and the result never cancel.
double atan(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  double result;
  if (a < 7.0 / 16) {
    result = atan_kernel(a);
  } else {
    int id;
    double t;
    if (a < 11.0 / 16) {
      id = 0;
      t = (2 * a - 1) / (2 + a);
    } else if (a < 19.0 / 16) {
      id = 1;
      t = (a - 1) / (a + 1);
    } else if (a < 39.0 / 16) {
      id = 2;
      t = (a - 1.5) / (1 + 1.5 * a);
    } else {
      id = 3;
      t = -1 / a;
    }
    const double z = t * t;
    result = kAtanHi[id] + (t + (t * (z * horner(kAtan, z)) + kAtanLo[id]));
  }
  return std::signbit(x) ? -result : result;
}

double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  if (x == 0 && y == 0) return std::signbit(x) ? std::copysign(kPiHi, y) : std::copysign(0.0, y);
  if (std::fabs(y) > std::fabs(x)) {  // keep the quotient at most 1: π/2 − atan(x/y)
    const double a = atan(x / y);
    return y > 0 ? kPio2Full - (a - kPio2FullLo) : -kPio2Full - (a + kPio2FullLo);
  }
  const double a = atan(y / x);
  if (x > 0) return a;
  // Left half-plane: a ± π, adding the small part of π first.
  return std::signbit(y) ? (a - kPiLo) - kPiHi : (a + kPiLo) + kPiHi;
}

}  // namespace swarmgrid::sim::trig
