#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sim/types.h"

namespace swarmgrid::sim {

// Positional contact resolution (docs/design.md, "Contacts"): two overlapping robots are pushed
// apart along the line between their centres by exactly the overlap, half each (equal masses);
// against a fixed bollard the robot takes all of it. Each returns the distance it moved a robot (0
// if no contact), which the broad phase adds to that robot's movement bound.
double resolve_pair(double& xi, double& yi, double& xj, double& yj, double diameter);
double resolve_fixed(double& x, double& y, const Disc& bollard, double robot_radius);

// Contacts of one physics sub-step: one pass over pairs i < j in index order, then each robot
// against the bollards, then walls (centres clamped into [r, W - r]).
//
// The fast path keeps a list of candidate pairs closer than 2r + margin, processed in the same
// (i, j) order with the same arithmetic as all-pairs, so it is bit-identical. Each robot carries
// a bound on how far it is from where it was when the list was built (its net displacement,
// plus the corrections it receives during the pass). While the two largest bounds sum to less
// than the margin no unlisted pair can touch; otherwise the list is rebuilt, or, when the bound
// was broken during the pass itself, the sub-step's pair pass is redone all-pairs from saved
// positions.
class ContactSolver {
 public:
  static constexpr double kMargin = 4.0;  // cm of slack in the candidate list
  static constexpr int kMaxPairsPerRobot = 24;

  void init(int robots, double arena, double radius);
  void solve(std::span<double> x, std::span<double> y, std::span<const Disc> bollards, bool fast,
             Counters& counters);
  // Forces a rebuild on the next fast solve (after poses are set from outside).
  void invalidate() { list_valid_ = false; }

 private:
  void all_pairs(std::span<double> x, std::span<double> y);
  bool build_list(std::span<const double> x, std::span<const double> y);

  int n_ = 0;
  double arena_ = 0, radius_ = 0;
  bool list_valid_ = false;
  std::vector<uint64_t> pair_key_;  // candidate pairs as i << 32 | j, sorted: the (i, j) order
  size_t pair_count_ = 0;
  std::vector<uint32_t> by_x_;             // robots sorted by x for the sweep, kept across builds
  std::vector<double> built_x_, built_y_;  // positions at the last build
  std::vector<double> saved_x_, saved_y_;  // positions before the pass, for the fallback
  std::vector<double> correction_;         // per robot: corrections received in this pass
};

}  // namespace swarmgrid::sim
