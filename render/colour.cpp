// The figures' colours: one per group, and viridis for costs.

#include <algorithm>

#include "render/render.h"

namespace swarmgrid {

Rgb group_colour(int g) {
  // Tableau 10: distinct in print and for the common colour-vision deficiencies.
  static const unsigned kHex[10] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                    0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  const int k = ((g % 10) + 10) % 10;
  const unsigned h = kHex[k];
  Rgb c{((h >> 16) & 0xff) / 255.0, ((h >> 8) & 0xff) / 255.0, (h & 0xff) / 255.0};
  // Groups 10-19 lighter, 20-29 darker, and so on alternately.
  const int round = g / 10;
  if (round > 0) {
    const double f = 0.45 * (round % 2 == 1 ? 1 : -1);
    auto mix = [f](double v) { return f > 0 ? v + (1 - v) * f : v * (1 + f); };
    c = {mix(c.r), mix(c.g), mix(c.b)};
  }
  return c;
}

// Viridis sampled at 10 points (matplotlib's published colour map), interpolated linearly.
Rgb viridis(double t) {
  static const double kStops[10][3] = {
      {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
      {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
      {0.478, 0.821, 0.318}, {0.993, 0.906, 0.144}};
  t = std::clamp(t, 0.0, 1.0);
  const double x = t * 9.0;
  const int i = std::min(8, static_cast<int>(x));
  const double f = x - i;
  const double* a = kStops[i];
  const double* c = kStops[i + 1];
  return {a[0] + f * (c[0] - a[0]), a[1] + f * (c[1] - a[1]), a[2] + f * (c[2] - a[2])};
}

}  // namespace swarmgrid
