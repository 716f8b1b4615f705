#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace swarmgrid::sim {

class World;

// The paper's metrics (docs/design.md, "Metrics"). Robots of group k are the contiguous indices
// [k·n, (k+1)·n). r0 is the robot radius.
//
// d(t) = Σ_groups (largest distance between two robots of the group).
// u(t) = 1/(4 r0²) Σ_i ‖p_i − centroid of i's group‖².
// pc   = Σ_k lc_k / r, lc_k the largest connected component of group k where robots closer
//        than 4 r0 are linked; pc_k = lc_k / n_k.
struct Snapshot {
  double d = 0, u = 0, pc = 0;
  std::vector<double> d_groups, u_groups, pc_groups;
};

// Computes d(t) every control step without allocating: each group's diameter is taken over
// its convex hull, with the points kept sorted by x across steps (they move little, so an
// insertion sort is nearly linear).
class DiameterTracker {
 public:
  void init(int groups, int robots_per_group);
  double total(std::span<const double> x, std::span<const double> y);
  double group(std::span<const double> x, std::span<const double> y, int k);

 private:
  int groups_ = 0, n_ = 0;
  std::vector<uint32_t> order_;  // per group, indices sorted by (x, y)
  std::vector<uint32_t> hull_;
};

// Plain definitions, used at the sample times and as the oracle for DiameterTracker.
double group_diameter_all_pairs(std::span<const double> x, std::span<const double> y, int first,
                                int count);
double group_second_moment(std::span<const double> x, std::span<const double> y, int first,
                           int count, double r0);
int largest_cluster(std::span<const double> x, std::span<const double> y, int first, int count,
                    double link_distance);
Snapshot snapshot(const World& world);

}  // namespace swarmgrid::sim
