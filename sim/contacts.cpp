#include "sim/contacts.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace swarmgrid::sim {

// Movement bounds get a relative slack so that rounding can never make a bound too small.
static constexpr double kBoundSlack = 1.0 + 1e-9;

double resolve_pair(double& xi, double& yi, double& xj, double& yj, double diameter) {
  const double dx = xj - xi, dy = yj - yi;
  const double dist2 = dx * dx + dy * dy;
  if (dist2 >= diameter * diameter) return 0;  // strict: touching is not overlapping
  const double dist = std::sqrt(dist2);
  const double half = 0.5 * (diameter - dist);
  if (dist == 0) {  // coincident centres have no line between them: separate along +x
    xi -= half;
    xj += half;
    return half;
  }
  const double k = half / dist;  // the unit normal times the half overlap, in one division
  xi -= dx * k;
  yi -= dy * k;
  xj += dx * k;
  yj += dy * k;
  return half;
}

double resolve_fixed(double& x, double& y, const Disc& bollard, double robot_radius) {
  const double dx = x - bollard.x, dy = y - bollard.y;
  const double reach = robot_radius + bollard.radius;
  const double dist2 = dx * dx + dy * dy;
  if (dist2 >= reach * reach) return 0;
  const double dist = std::sqrt(dist2);
  const double push = reach - dist;  // a bollard is immovable: the robot takes all of it
  if (dist == 0) {
    x += push;
    return push;
  }
  const double k = push / dist;
  x += dx * k;
  y += dy * k;
  return push;
}

void ContactSolver::init(int robots, double arena, double radius) {
  n_ = robots;
  arena_ = arena;
  radius_ = radius;
  list_valid_ = false;
  const size_t capacity = static_cast<size_t>(robots) * kMaxPairsPerRobot;
  pair_key_.assign(capacity, 0);
  pair_count_ = 0;
  correction_.assign(robots, 0.0);
  saved_x_.assign(robots, 0.0);
  saved_y_.assign(robots, 0.0);
  built_x_.assign(robots, 0.0);
  built_y_.assign(robots, 0.0);
  by_x_.resize(robots);
  std::iota(by_x_.begin(), by_x_.end(), 0u);
}

// Sort and sweep along x: robots stay nearly sorted between builds, so the insertion sort is
// nearly linear; pairs are then sorted into (i, j) order, the order of the all-pairs pass.
bool ContactSolver::build_list(std::span<const double> x, std::span<const double> y) {
  const double reach = 2 * radius_ + kMargin;
  const double reach2 = reach * reach;
  for (int a = 1; a < n_; ++a) {
    const uint32_t v = by_x_[a];
    int b = a - 1;
    while (b >= 0 && x[by_x_[b]] > x[v]) {
      by_x_[b + 1] = by_x_[b];
      --b;
    }
    by_x_[b + 1] = v;
  }
  pair_count_ = 0;
  const size_t capacity = pair_key_.size();
  for (int a = 0; a < n_; ++a) {
    const uint32_t i = by_x_[a];
    for (int b = a + 1; b < n_; ++b) {
      const uint32_t j = by_x_[b];
      const double dx = x[j] - x[i];
      if (dx >= reach) break;
      const double dy = y[j] - y[i];
      if (dx * dx + dy * dy >= reach2) continue;
      if (pair_count_ == capacity) return false;
      pair_key_[pair_count_++] = i < j ? (uint64_t{i} << 32 | j) : (uint64_t{j} << 32 | i);
    }
  }
  std::sort(pair_key_.begin(), pair_key_.begin() + static_cast<long>(pair_count_));
  std::copy(x.begin(), x.end(), built_x_.begin());
  std::copy(y.begin(), y.end(), built_y_.begin());
  return true;
}

void ContactSolver::all_pairs(std::span<double> x, std::span<double> y) {
  const double diameter = 2 * radius_;
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) resolve_pair(x[i], y[i], x[j], y[j], diameter);
}

void ContactSolver::solve(std::span<double> x, std::span<double> y, std::span<const Disc> bollards,
                          bool fast, Counters& counters) {
  if (!fast) {
    all_pairs(x, y);
  } else {
    // Unlisted pairs were ≥ 2r + margin apart at the build. Each robot is now at most
    // `largest` from where it was then, and moves during the pass only by the corrections it
    // receives; so two robots i, j close in by at most 2·largest + c_i + c_j.
    double largest2 = 0;
    if (list_valid_) {
      for (int i = 0; i < n_; ++i) {
        const double dx = x[i] - built_x_[i], dy = y[i] - built_y_[i];
        largest2 = std::max(largest2, dx * dx + dy * dy);
      }
    }
    double largest = std::sqrt(largest2) * kBoundSlack;
    // Rebuild at half the margin, leaving the other half for this pass's corrections, so that
    // the all-pairs fallback stays rare.
    if (!list_valid_ || 4 * largest >= kMargin) {
      list_valid_ = build_list(x, y);
      largest = 0;
      ++counters.pair_list_rebuilds;
      if (!list_valid_) ++counters.pair_list_overflows;
    }
    bool exact = list_valid_;
    if (exact) {
      std::copy(x.begin(), x.end(), saved_x_.begin());
      std::copy(y.begin(), y.end(), saved_y_.begin());
      const double diameter = 2 * radius_;
      bool touched = false;
      for (size_t k = 0; k < pair_count_; ++k) {
        const auto i = static_cast<uint32_t>(pair_key_[k] >> 32);
        const auto j = static_cast<uint32_t>(pair_key_[k]);
        const double moved = resolve_pair(x[i], y[i], x[j], y[j], diameter);
        if (moved > 0) {
          correction_[i] += moved;
          correction_[j] += moved;
          touched = true;
        }
      }
      double first = 0, second = 0;  // the two largest corrections of this pass
      if (touched) {
        for (int i = 0; i < n_; ++i) {
          const double c = correction_[i];
          if (c > first) {
            second = first;
            first = c;
          } else if (c > second) {
            second = c;
          }
          correction_[i] = 0;
        }
        first *= kBoundSlack;
        second *= kBoundSlack;
      }
      // The bounds only grow during the pass, so if they hold now they held at every pair of
      // it: no unlisted pair touched, and the pass equals the all-pairs pass.
      if (2 * largest + first + second >= kMargin * (1.0 - 1e-9)) {
        std::copy(saved_x_.begin(), saved_x_.end(), x.begin());
        std::copy(saved_y_.begin(), saved_y_.end(), y.begin());
        exact = false;
      }
    }
    if (!exact) {
      ++counters.contact_fallbacks;
      all_pairs(x, y);
      list_valid_ = false;  // rebuild from the corrected positions on the next sub-step
    }
  }
  if (!bollards.empty()) {
    for (int i = 0; i < n_; ++i)
      for (const Disc& b : bollards) resolve_fixed(x[i], y[i], b, radius_);
  }
  // A robot never ends a sub-step inside a wall.
  const double lo = radius_, hi = arena_ - radius_;
  for (int i = 0; i < n_; ++i) {
    const double cx = std::clamp(x[i], lo, hi), cy = std::clamp(y[i], lo, hi);
    x[i] = cx;
    y[i] = cy;
  }
}

}  // namespace swarmgrid::sim
