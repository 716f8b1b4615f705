// ln Γ and erfc in double-double arithmetic, rounded once (numeric/portable_math.h).
//
// ln Γ(x), x > 0:
// - x >= 20: Stirling's series (x - 1/2) ln x - x + ln(2π)/2 + sum_k B_2k / (2k (2k-1) x^(2k-1))
//   to k = 15 (Abramowitz & Stegun 6.1.40); the error is below the first dropped term, under
//   2^-110 of the result at x = 20.
// - |x - 1| <= 1/4 and |x - 2| <= 1/4, around the zeros: the Taylor series ln Γ(2 + z) =
//   (1 - γ) z + sum_k (-1)^k (ζ(k) - 1) z^k / k (A&S 6.1.33 shifted by ln Γ(2 + z) = ln Γ(1 + z)
//   + ln(1 + z)) to k = 38, first dropped term below 2^-110 of the sum; ln Γ(1 + z) = that minus
//   ln(1 + z).
// - otherwise ln Γ(x) = ln Γ(x + n) - ln(x (x + 1) ... (x + n - 1)) with x + n in [20, 21): the
//   two terms are below 40 and the result above 0.084 in magnitude, so the cancellation costs
//   under 9 bits: below 2^-94.
// erfc(x):
// - |x| < 2: 1 -+ erf(|x|) with erf's Maclaurin series (A&S 7.1.5), summed until a term is below
//   2^-110 of the sum; cancellation costs under 10 bits at x = 2: below 2^-94.
// - |x| >= 2: Γ(1/2, x^2) / sqrt π by the continued fraction of Numerical Recipes §6.2 (the even
//   part of Laplace's), evaluated by the modified Lentz method until a factor is within 2^-105
//   of 1 (at most 100 steps): below 2^-95. erfc(x) = 2 - erfc(-x) for x <= -2.

#include <cmath>
#include <limits>

#include "numeric/double_double.h"
#include "numeric/portable_math.h"

namespace swarmgrid::numeric {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ln(2π)/2 and 1/sqrt(π) as double-doubles (to 106 bits, from their decimal expansions).
constexpr DoubleDouble kHalfLog2Pi = {0x1.d67f1c864beb5p-1, -0x1.65b5a1b7ff5dfp-55};
constexpr DoubleDouble kInvSqrtPi = {0x1.20dd750429b6dp-1, 0x1.1ae3a914fed80p-57};
constexpr DoubleDouble kTwoOverSqrtPi = {0x1.20dd750429b6dp+0, 0x1.1ae3a914fed80p-56};

// The largest x whose ln Γ(x) is below the largest double (plus half an ulp).
constexpr double kLogGammaOverflow = 0x1.754d9278b51a7p+1014;

// Stirling's coefficients B_2k / (2k (2k - 1)), k = 1 .. 15, from the Bernoulli numbers
// B_2k = numerator / denominator (A&S Table 23.2).
constexpr auto stirling_coefficients() {
  constexpr double kNumerator[15] = {1,
                                     -1,
                                     1,
                                     -1,
                                     5,
                                     -691,
                                     7,
                                     -3617,
                                     43867,
                                     -174611,
                                     854513,
                                     -236364091,
                                     8553103,
                                     -23749461029.0,
                                     8615841276005.0};
  constexpr double kDenominator[15] = {6,   30,  42,  30,   66, 2730, 6,    510,
                                       798, 330, 138, 2730, 6,  870,  14322};
  struct Table {
    DoubleDouble v[15];
  } t{};
  for (int k = 1; k <= 15; ++k) {
    const double d = kDenominator[k - 1] * (2.0 * k) * (2.0 * k - 1);  // exact: below 2^24
    t.v[k - 1] = DoubleDouble{kNumerator[k - 1], 0.0} / DoubleDouble{d, 0.0};
  }
  return t;
}
constexpr auto kStirling = stirling_coefficients();

// (-1)^k (ζ(k) - 1) / k for k = 2 .. 38 (entry k - 2), and 1 - γ, each the double-double nearest
// the value computed to 80 digits (mpmath 1.3, zeta and euler).
constexpr DoubleDouble kOneMinusGamma = {0x1.b0ee6072093cep-2, 0x1.6cb90701fbfabp-58};
constexpr DoubleDouble kZetaTerms[37] = {{0x1.4a34cc4a60fa6p-2, 0x1.1873d8912200cp-56},
                                         {-0x1.13e001a557607p-4, 0x1.fb68be2f8821fp-58},
                                         {0x1.51322ac7d8483p-6, 0x1.afc89088cb729p-60},
                                         {-0x1.e404fc218f5f2p-8, 0x1.e4a627cf1eb34p-62},
                                         {0x1.7add6eadb6c30p-9, -0x1.5b7828c7fd7f4p-64},
                                         {-0x1.38ac5c2bf8e08p-10, 0x1.8a4c1cfd9cec8p-65},
                                         {0x1.0b36af86396e9p-11, -0x1.0698d6c892967p-65},
                                         {-0x1.d3fd4c76d2fc8p-13, 0x1.c7c55cfccbb83p-68},
                                         {0x1.a127b0f17d65ap-14, 0x1.9d309aa700268p-69},
                                         {-0x1.78de5bd7c81efp-15, 0x1.a20541cde47a6p-72},
                                         {0x1.580dcee66eb02p-16, 0x1.260574b258f72p-71},
                                         {-0x1.3cbc963ce2243p-17, 0x1.ea56e6c7d5329p-71},
                                         {0x1.2597a39f34aacp-18, -0x1.bf911462a7d81p-72},
                                         {-0x1.11b2eb7679541p-19, -0x1.c76b0e65ac63ap-75},
                                         {0x1.0064cdeb22f0fp-20, 0x1.d0156affdbc11p-75},
                                         {-0x1.e2600d93cfd2fp-22, 0x1.130ac39e5c106p-76},
                                         {0x1.c76bbb3f07a4dp-23, 0x1.d9a2b77769b52p-77},
                                         {-0x1.af5a6cbbf8a97p-24, -0x1.95f227e96d83ep-78},
                                         {0x1.99b93c2070b0fp-25, 0x1.0327164736428p-79},
                                         {-0x1.862c734df3eacp-26, -0x1.b32802bec0da0p-80},
                                         {0x1.7469daccfadcdp-27, -0x1.369d388cebaa9p-81},
                                         {-0x1.6434a8447aeadp-28, -0x1.af72edf876fcdp-87},
                                         {0x1.555a877ffd2c3p-29, -0x1.875065f26a43bp-83},
                                         {-0x1.47b1679258d0ep-30, -0x1.04f36e0e854e4p-84},
                                         {0x1.3b15d2b2fc10cp-31, -0x1.d79f6feeeb28bp-86},
                                         {-0x1.2f69a9fabe3e0p-32, 0x1.a162ab374c789p-86},
                                         {0x1.24932a337434cp-33, 0x1.060829c24508fp-87},
                                         {-0x1.1a7c26ec2523cp-34, -0x1.4f4ebdb4a04b5p-88},
                                         {0x1.11116e693ed98p-35, -0x1.c7034d49e7fc7p-89},
                                         {-0x1.08424cbc543d8p-36, -0x1.40ef820dbc9eap-91},
                                         {0x1.000026e3f644fp-37, 0x1.3546a6054c889p-91},
                                         {-0x1.f07c514fc9f0ap-39, -0x1.75b6be545ac09p-96},
                                         {0x1.e1e2026aafcd8p-40, -0x1.62a8586538620p-94},
                                         {-0x1.d41d56e5ee2e2p-41, 0x1.43894d27ced5ep-96},
                                         {0x1.c71c7f6f10e37p-42, -0x1.01074764d33f2p-96},
                                         {-0x1.bacf9a27bc89bp-43, 0x1.4a5a215e0508ep-98},
                                         {0x1.af28718a10d6ep-44, 0x1.40d7f1b842cb8p-99}};

// ln Γ(y) for y >= 20, written y (ln y - 1) - (ln y)/2 + ... so that no intermediate exceeds
// the result (near the overflow threshold y ln y alone would).
DoubleDouble stirling(DoubleDouble y) {
  const DoubleDouble ln_y = log_dd(y);
  const DoubleDouble z = 1.0 / y;
  const DoubleDouble z2 = z * z;
  DoubleDouble series = kStirling.v[14];
  for (int k = 13; k >= 0; --k) series = series * z2 + kStirling.v[k];
  const DoubleDouble half_ln_y = {ln_y.hi * 0.5, ln_y.lo * 0.5};
  // Above 2^1000 the product is formed at 2^-64 of its size: Dekker's product of two factors
  // whose product is near the largest double could overflow in its partial products.
  const bool huge = y.hi > 0x1p1000;
  const DoubleDouble scaled = huge ? DoubleDouble{y.hi * 0x1p-64, y.lo * 0x1p-64} : y;
  DoubleDouble main = scaled * (ln_y - 1.0);
  if (huge) main = {main.hi * 0x1p64, main.lo * 0x1p64};
  return ((main - half_ln_y) + kHalfLog2Pi) + z * series;
}

// ln Γ(2 + z) for |z| <= 1/4.
DoubleDouble log_gamma_near_two(double z) {
  DoubleDouble q = kZetaTerms[36];
  for (int k = 35; k >= 0; --k) q = q * z + kZetaTerms[k];
  return (q * z + kOneMinusGamma) * z;
}

// erf(x) for 0 <= x < 2: (2 / sqrt π) sum_n (-1)^n x^(2n+1) / (n! (2n + 1)).
DoubleDouble erf_series(double x) {
  const DoubleDouble minus_x2 = -two_prod(x, x);
  DoubleDouble term = {x, 0.0};  // (-1)^n x^(2n+1) / n!
  DoubleDouble sum = term;
  for (int n = 1; n < 100; ++n) {
    term = (term * minus_x2) / static_cast<double>(n);
    const DoubleDouble next = term / static_cast<double>(2 * n + 1);
    sum = sum + next;
    if (std::fabs(next.hi) <= 0x1p-110 * std::fabs(sum.hi)) break;
  }
  return kTwoOverSqrtPi * sum;
}

// erfc(x) for x >= 2, as m 2^k.
Scaled erfc_fraction(double x) {
  const DoubleDouble x2 = two_prod(x, x);
  // Γ(a, X) = e^-X X^a h, a = 1/2, X = x^2, h the continued fraction (NR's gcf, with its
  // "1 / FPMIN" start taken as infinite, so that the first c is b).
  DoubleDouble b = x2 + 0.5;
  DoubleDouble d = 1.0 / b;
  DoubleDouble h = d;
  DoubleDouble c = b;
  for (int i = 1; i <= 200; ++i) {
    const double an = -i * (i - 0.5);
    b = b + 2.0;
    d = 1.0 / (d * an + b);
    c = i == 1 ? b : b + an / c;
    const DoubleDouble delta = c * d;
    h = h * delta;
    if (std::fabs((delta - 1.0).hi) < 0x1p-105) break;
  }
  const Scaled e = exp_dd(-x2);
  return {e.m * (h * (x * kInvSqrtPi)), e.k};
}

}  // namespace

double log_gamma(double x) {
  if (std::isnan(x) || x <= 0) return kNaN;
  if (x > kLogGammaOverflow) return kInf;
  if (x == 1 || x == 2) return 0.0;
  if (std::fabs(x - 2) <= 0.25) return log_gamma_near_two(x - 2).hi;  // x - 2 is exact
  if (std::fabs(x - 1) <= 0.25) {
    const double z = x - 1;  // exact
    return (log_gamma_near_two(z) - log_dd(two_sum(1.0, z))).hi;
  }
  if (x >= 20) return stirling({x, 0.0}).hi;
  const int n = static_cast<int>(std::ceil(20 - x));  // x + n in [20, 21)
  DoubleDouble product = {x, 0.0};
  for (int i = 1; i < n; ++i) product = product * two_sum(x, i);
  return (stirling(two_sum(x, n)) - log_dd(product)).hi;
}

double erfc(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  if (a < 2) {
    const DoubleDouble erf = erf_series(a);
    return (x < 0 ? 1.0 + erf : 1.0 - erf).hi;
  }
  if (a > 27.3) return x > 0 ? 0.0 : 2.0;  // erfc(27.3) < 2^-1080
  const Scaled e = erfc_fraction(a);
  if (x > 0) return round_scaled(e.m, e.k);
  const DoubleDouble tail = {std::ldexp(e.m.hi, e.k), std::ldexp(e.m.lo, e.k)};
  return (2.0 - tail).hi;
}

}  // namespace swarmgrid::numeric
