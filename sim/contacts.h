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
// The fast path keeps a list of candidate pairs closer than 2r + margin. Each robot carries a
// bound on how far it is from where it was when the list was built (its net displacement, plus
// the corrections it receives during the pass). While the bounds leave the margin unused no
// unlisted pair can touch; otherwise the list is rebuilt, or, when the bound was broken during
// the pass itself, the sub-step's pair pass is redone all-pairs from the positions it began with.
//
// The listed pairs are not run in (i, j) order but by dependency level: a pair's level is one
// more than that of the latest earlier pair (in (i, j) order) that shares a robot with it. Each
// pair then reads exactly the positions it reads in the (i, j) pass, because the pairs run
// before it on its robots are the same ones in the same order; pairs of one level share no
// robot, so their square roots and divisions run side by side (two per SSE2 instruction)
// instead of one after another. The pass works on a copy of the positions as (x, y) records, so
// that a robot is one load and one store; a non-overlapping pair subtracts +0, which leaves
// every coordinate unchanged bit for bit, so the result equals the (i, j) pass exactly.
class ContactSolver {
 public:
  static constexpr double kMargin = 5.0;  // cm of slack in the candidate list
  static constexpr int kMaxPairsPerRobot = 24;

  void init(int robots, double arena, double radius);
  void solve(std::span<double> x, std::span<double> y, std::span<const Disc> bollards, bool fast,
             Counters& counters);
  // Forces a rebuild on the next fast solve (after poses are set from outside).
  void invalidate() { list_valid_ = false; }

 private:
  // A robot's centre as one 16-byte record, so that a pair's two robots are two loads and two
  // stores in the pass.
  struct alignas(16) Point {
    double x, y;
  };
  void all_pairs(std::span<double> x, std::span<double> y);
  bool build_list();
  void schedule_levels();
  // The listed pairs in level order on points_: whether any pair overlapped, or met coincident
  // centres (then points_ is not the pass's result).
  enum class Pass { untouched, touched, coincident };
  Pass listed_pairs();
  double load_points(const double* x, const double* y);
  double largest_correction() const;
  void bollards_and_walls(std::span<double> x, std::span<double> y,
                          std::span<const Disc> bollards) const;
  void store_points(std::span<double> x, std::span<double> y, std::span<const Disc> bollards);

  int n_ = 0;
  double arena_ = 0, radius_ = 0;
  bool list_valid_ = false;
  size_t pair_count_ = 0, run_count_ = 0;
  // The sub-step's positions during the fast pass, then two sentinels.
  std::vector<Point> points_;
  // Candidate pairs in (i, j) order: robot i's partners j > i, ascending, are
  // partner_[first_[i] .. first_[i + 1]).
  std::vector<uint32_t> first_, partner_;
  // The same pairs in level order, each level padded to even length, as byte offsets of their
  // two robots into points_ (and correction_, which has the same 16-byte stride).
  std::vector<uint32_t> run_i_, run_j_;
  std::vector<uint32_t> swept_i_, swept_j_;  // pairs as the sweep finds them (i < j)
  std::vector<uint32_t> robot_level_, pair_level_, level_start_;
  std::vector<uint32_t> by_x_;               // robots sorted by x for the sweep, kept across builds
  std::vector<double> sorted_x_, sorted_y_;  // their positions in that order, then +inf
  std::vector<double> built_x_, built_y_;    // positions at the last build
  // Per robot, corrections received in this pass: entry 2·i (16-byte stride, like points_).
  std::vector<double> correction_;
};

}  // namespace swarmgrid::sim
