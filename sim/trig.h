#pragma once

// Portable sin, cos, atan and atan2: plain IEEE double arithmetic (no libm, whose glibc code
// differs per CPU), so every machine computes the same bits. Accuracy, checked against libm in
// tests/sim/trig_test.cpp: within 2 ulp of the true value on [-pi, pi] for sin and cos
// (within 4e-16 absolute), and within 2 ulp for atan and atan2 on the whole real line.
namespace swarmgrid::sim::trig {

double sin(double x);
double cos(double x);
void sincos(double x, double& s, double& c);
double atan(double x);
double atan2(double y, double x);

}  // namespace swarmgrid::sim::trig
