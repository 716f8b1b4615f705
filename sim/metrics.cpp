#include "sim/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/world.h"

namespace swarmgrid::sim {
namespace {

// > 0 when o → a → b turns counter-clockwise.
inline double cross(std::span<const double> x, std::span<const double> y, uint32_t o, uint32_t a,
                    uint32_t b) {
  return (x[a] - x[o]) * (y[b] - y[o]) - (y[a] - y[o]) * (x[b] - x[o]);
}

}  // namespace

void DiameterTracker::init(int groups, int robots_per_group) {
  groups_ = groups;
  n_ = robots_per_group;
  order_.resize(static_cast<size_t>(groups) * robots_per_group);
  std::iota(order_.begin(), order_.end(), 0u);
  hull_.assign(2 * static_cast<size_t>(robots_per_group) + 1, 0);
}

double DiameterTracker::group(std::span<const double> x, std::span<const double> y, int k) {
  uint32_t* p = order_.data() + static_cast<size_t>(k) * n_;
  const int n = n_;
  if (n < 2) return 0;
  // Insertion sort by (x, y): last step's order is nearly right, so this is nearly linear.
  auto less = [&](uint32_t a, uint32_t b) { return x[a] < x[b] || (x[a] == x[b] && y[a] < y[b]); };
  for (int i = 1; i < n; ++i) {
    const uint32_t v = p[i];
    int j = i - 1;
    while (j >= 0 && less(v, p[j])) {
      p[j + 1] = p[j];
      --j;
    }
    p[j + 1] = v;
  }
  // Andrew's monotone chain; the diameter is attained between two hull vertices.
  uint32_t* h = hull_.data();
  int m = 0;
  for (int i = 0; i < n; ++i) {
    while (m >= 2 && cross(x, y, h[m - 2], h[m - 1], p[i]) <= 0) --m;
    h[m++] = p[i];
  }
  for (int i = n - 2, lower = m + 1; i >= 0; --i) {
    while (m >= lower && cross(x, y, h[m - 2], h[m - 1], p[i]) <= 0) --m;
    h[m++] = p[i];
  }
  if (m > 1) --m;  // the last point repeats the first
  double best = 0;
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      const double dx = x[h[b]] - x[h[a]], dy = y[h[b]] - y[h[a]];
      best = std::max(best, dx * dx + dy * dy);
    }
  }
  return std::sqrt(best);
}

double DiameterTracker::total(std::span<const double> x, std::span<const double> y) {
  double d = 0;
  for (int k = 0; k < groups_; ++k) d += group(x, y, k);
  return d;
}

double group_diameter_all_pairs(std::span<const double> x, std::span<const double> y, int first,
                                int count) {
  double best = 0;
  for (int i = first; i < first + count; ++i) {
    for (int j = i + 1; j < first + count; ++j) {
      const double dx = x[j] - x[i], dy = y[j] - y[i];
      best = std::max(best, dx * dx + dy * dy);
    }
  }
  return std::sqrt(best);
}

double group_second_moment(std::span<const double> x, std::span<const double> y, int first,
                           int count, double r0) {
  double sx = 0, sy = 0;
  for (int i = first; i < first + count; ++i) {
    sx += x[i];
    sy += y[i];
  }
  const double cx = sx / count, cy = sy / count;
  double sum = 0;
  for (int i = first; i < first + count; ++i)
    sum += (x[i] - cx) * (x[i] - cx) + (y[i] - cy) * (y[i] - cy);
  return sum / (4 * r0 * r0);
}

int largest_cluster(std::span<const double> x, std::span<const double> y, int first, int count,
                    double link_distance) {
  // Union-find over the group; robots closer than the link distance are connected.
  std::vector<int> parent(count);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  const double link2 = link_distance * link_distance;
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      const double dx = x[first + j] - x[first + i], dy = y[first + j] - y[first + i];
      if (dx * dx + dy * dy < link2) parent[root(i)] = root(j);
    }
  }
  std::vector<int> size(count, 0);
  int largest = 0;
  for (int i = 0; i < count; ++i) largest = std::max(largest, ++size[root(i)]);
  return largest;
}

Snapshot snapshot(const World& world) {
  const Scenario& sc = world.scenario();
  const int n = sc.robots_per_group;
  const double r0 = epuck::kRadius;
  Snapshot s;
  int clustered = 0;
  for (int k = 0; k < sc.groups; ++k) {
    const double d = group_diameter_all_pairs(world.x(), world.y(), k * n, n);
    const double u = group_second_moment(world.x(), world.y(), k * n, n, r0);
    const int lc = largest_cluster(world.x(), world.y(), k * n, n, 4 * r0);
    s.d_groups.push_back(d);
    s.u_groups.push_back(u);
    s.pc_groups.push_back(static_cast<double>(lc) / n);
    s.d += d;
    s.u += u;
    clustered += lc;
  }
  s.pc = static_cast<double>(clustered) / sc.robots();  // r is the total number of robots
  return s;
}

}  // namespace swarmgrid::sim
