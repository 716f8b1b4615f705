#pragma once

// Portable exp, log, log1p and pow, and the special functions the statistics need (ln Γ and
// erfc): evaluated in double-double arithmetic (numeric/double_double.h) and rounded once, so
// that every machine computes the same bits. libm is never called: glibc picks different code
// per CPU (its FMA variants), which would let a search resumed on another machine propose
// other candidates (docs/design.md, "Determinism").
//
// Accuracy: the double-double value has a relative error below 2^-89 (pow of a result near the
// ends of the double range; below 2^-94 for everything else: the budgets are in elementary.cpp
// and special.cpp), so the result is the correctly rounded one unless the exact value lies
// within 2^-36 ulp of a midpoint between two doubles: correctly rounded in practice, and equal
// to glibc's wherever glibc's is correctly rounded. tests/numeric/portable_math_test.cpp checks
// every function against a long-double reference: within 0.5 ulp plus the reference's own
// error, and equal to the reference rounded wherever the reference can tell.
//
// A call costs microseconds, not libm's nanoseconds: these serve decisions taken once per batch
// or per report, never an inner loop (the simulator's trigonometry is sim/trig.h).
//
// Special values follow C99 Annex F for exp, log, log1p, pow and erfc; log_gamma is defined for
// x > 0 only.
namespace swarmgrid::numeric {

double exp(double x);
double log(double x);
// ln(1 + x), accurate for small x.
double log1p(double x);
double pow(double x, double y);
// ln Γ(x) for x > 0 (+inf for x = +inf or beyond 2.56e305); NaN for x <= 0 or NaN.
double log_gamma(double x);
// The complementary error function, 1 - erf(x).
double erfc(double x);

}  // namespace swarmgrid::numeric
