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
constexpr double kPio2 = 1.57079632679489661923;
constexpr double kPio6 = 0.52359877559829887308;
constexpr double kSqrt3 = 1.73205080756887729353;
constexpr double kTanPi12 = 0.26794919243112270647;  // tan(π/12) = 2 − √3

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
// atan: (−1)^(k+1) / (2k+3)  for k = 0..13 (t³ … t^29).
constexpr auto kAtan = series<14>([](int k) { return (k % 2 ? 1.0 : -1.0) / (2 * k + 3); });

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
  const double k = std::nearbyint(x * kTwoOverPi);
  r = ((x - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;
  return static_cast<int>(static_cast<long long>(k) & 3);
}

// atan on [0, tan(π/12)]: t − t³/3 + t⁵/5 − … + t^29/29 (first dropped term < 1e-18).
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

double atan(double x) {
  if (std::isnan(x)) return x;
  const bool negative = x < 0;
  double a = std::fabs(x);
  double offset = 0;
  bool complement = false;
  if (a > 1) {  // atan(a) = π/2 − atan(1/a)
    a = 1 / a;
    complement = true;
  }
  if (a > kTanPi12) {  // atan(a) = π/6 + atan((a√3 − 1)/(a + √3))
    a = (a * kSqrt3 - 1) / (a + kSqrt3);
    offset = kPio6;
  }
  double result = offset + atan_kernel(a);
  if (complement) result = kPio2 - result;
  return negative ? -result : result;
}

double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  constexpr double kPi = 3.14159265358979323846;
  if (x == 0 && y == 0) return std::signbit(x) ? std::copysign(kPi, y) : std::copysign(0.0, y);
  if (std::fabs(y) > std::fabs(x)) {  // keep the quotient at most 1 for accuracy
    const double a = atan(x / y);
    return y > 0 ? kPio2 - a : -kPio2 - a;
  }
  const double a = atan(y / x);
  if (x > 0) return a;
  return y >= 0 && !std::signbit(y) ? a + kPi : a - kPi;
}

}  // namespace swarmgrid::sim::trig
