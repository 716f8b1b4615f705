#pragma once

// Portable sin, cos, atan and atan2: plain IEEE double arithmetic (no libm, whose glibc code
// differs per CPU), so every machine computes the same bits. Accuracy, checked against a
// long-double libm in tests/sim/trig_test.cpp: sin and cos within 1.5 ulp on [−π−1, π+1]
// (the ranges the simulator uses), atan within 1 ulp and atan2 within 2 ulp everywhere.
namespace swarmgrid::sim::trig {

double sin(double x);
double cos(double x);
void sincos(double x, double& s, double& c);
double atan(double x);
double atan2(double y, double x);

}  // namespace swarmgrid::sim::trig
