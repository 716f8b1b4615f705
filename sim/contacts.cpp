#include "sim/contacts.h"

#include <algorithm>
#include <cmath>

#include "sim/world.h"

namespace swarmgrid::sim {

// Movement bounds get a relative slack so that rounding can never make a bound too small.
static constexpr double kBoundSlack = 1.0 + 1e-9;

double resolve_pair(double& xi, double& yi, double& xj, double& yj, double diameter) {
  const double dx = xj - xi, dy = yj - yi;
  const double dist2 = dx * dx + dy * dy;
  if (dist2 >= diameter * diameter) return 0;  // strict: touching is not overlapping
  const double dist = std::sqrt(dist2);
  const double half = 0.5 * (diameter - dist);
  // Coincident centres have no line between them: separate along +x.
  const double nx = dist > 0 ? dx / dist : 1.0, ny = dist > 0 ? dy / dist : 0.0;
  xi -= nx * half;
  yi -= ny * half;
  xj += nx * half;
  yj += ny * half;
  return half;
}

double resolve_fixed(double& x, double& y, const Disc& bollard, double robot_radius) {
  const double dx = x - bollard.x, dy = y - bollard.y;
  const double reach = robot_radius + bollard.radius;
  const double dist2 = dx * dx + dy * dy;
  if (dist2 >= reach * reach) return 0;
  const double dist = std::sqrt(dist2);
  const double push = reach - dist;  // a bollard is immovable: the robot takes all of it
  const double nx = dist > 0 ? dx / dist : 1.0, ny = dist > 0 ? dy / dist : 0.0;
  x += nx * push;
  y += ny * push;
  return push;
}

void ContactSolver::init(int robots, double arena, double radius) {
  n_ = robots;
  arena_ = arena;
  radius_ = radius;
  list_valid_ = false;
  const size_t capacity = static_cast<size_t>(robots) * kMaxPairsPerRobot;
  pair_i_.assign(capacity, 0);
  pair_j_.assign(capacity, 0);
  pair_count_ = 0;
  bound_.assign(robots, 0.0);
  saved_x_.assign(robots, 0.0);
  saved_y_.assign(robots, 0.0);
  built_x_.assign(robots, 0.0);
  built_y_.assign(robots, 0.0);
  // Cells at least as wide as the listing distance, so candidates lie in the 3x3 block.
  const double reach = 2 * radius + kMargin;
  cells_ = std::max(1, std::min(1024, static_cast<int>(arena / reach)));
  cell_size_ = arena / cells_;
  cell_start_.assign(static_cast<size_t>(cells_) * cells_ + 1, 0);
  cell_robot_.assign(robots, 0);
  robot_cell_.assign(robots, 0);
  neighbours_.assign(robots, 0);
}

double ContactSolver::top_two_bounds() const {
  double first = 0, second = 0;
  for (int i = 0; i < n_; ++i) {
    const double b = bound_[i];
    if (b > first) {
      second = first;
      first = b;
    } else if (b > second) {
      second = b;
    }
  }
  return first + second;
}

bool ContactSolver::build_list(std::span<const double> x, std::span<const double> y) {
  const double reach = 2 * radius_ + kMargin;
  const double reach2 = reach * reach;
  const double inv = 1.0 / cell_size_;
  auto cell_of = [&](double v) { return std::clamp(static_cast<int>(v * inv), 0, cells_ - 1); };
  // Counting sort of robots into cells: robots of a cell stay in index order.
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  for (int i = 0; i < n_; ++i) {
    robot_cell_[i] = static_cast<uint32_t>(cell_of(y[i]) * cells_ + cell_of(x[i]));
    ++cell_start_[robot_cell_[i] + 1];
  }
  for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  for (int i = 0; i < n_; ++i)
    cell_robot_[cell_start_[robot_cell_[i]]++] = static_cast<uint32_t>(i);
  for (size_t c = cell_start_.size() - 1; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;

  pair_count_ = 0;
  const size_t capacity = pair_i_.size();
  for (int i = 0; i < n_; ++i) {
    const int cx = static_cast<int>(robot_cell_[i] % cells_),
              cy = static_cast<int>(robot_cell_[i] / cells_);
    size_t found = 0;
    for (int gy = std::max(0, cy - 1); gy <= std::min(cells_ - 1, cy + 1); ++gy) {
      for (int gx = std::max(0, cx - 1); gx <= std::min(cells_ - 1, cx + 1); ++gx) {
        const size_t c = static_cast<size_t>(gy) * cells_ + gx;
        for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const uint32_t j = cell_robot_[k];
          if (static_cast<int>(j) <= i) continue;
          const double dx = x[j] - x[i], dy = y[j] - y[i];
          if (dx * dx + dy * dy < reach2) neighbours_[found++] = j;
        }
      }
    }
    if (pair_count_ + found > capacity) return false;
    std::sort(neighbours_.begin(), neighbours_.begin() + static_cast<long>(found));
    for (size_t k = 0; k < found; ++k) {
      pair_i_[pair_count_] = static_cast<uint32_t>(i);
      pair_j_[pair_count_] = neighbours_[k];
      ++pair_count_;
    }
  }
  std::copy(x.begin(), x.end(), built_x_.begin());
  std::copy(y.begin(), y.end(), built_y_.begin());
  std::fill(bound_.begin(), bound_.end(), 0.0);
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
    // Unlisted pairs were ≥ 2r + margin apart at the build. Robot i is now at most disp_i from
    // where it was then; during the pass it moves only by the corrections it receives.
    if (list_valid_) {
      for (int i = 0; i < n_; ++i) {
        const double dx = x[i] - built_x_[i], dy = y[i] - built_y_[i];
        bound_[i] = std::sqrt(dx * dx + dy * dy) * kBoundSlack;
      }
    }
    // Rebuild at half the margin, leaving the other half for this pass's corrections, so that
    // the all-pairs fallback stays rare.
    if (!list_valid_ || top_two_bounds() >= 0.5 * kMargin) {
      list_valid_ = build_list(x, y);
      ++counters.pair_list_rebuilds;
      if (!list_valid_) ++counters.pair_list_overflows;
    }
    bool exact = list_valid_;
    if (exact) {
      std::copy(x.begin(), x.end(), saved_x_.begin());
      std::copy(y.begin(), y.end(), saved_y_.begin());
      const double diameter = 2 * radius_;
      for (size_t k = 0; k < pair_count_; ++k) {
        const uint32_t i = pair_i_[k], j = pair_j_[k];
        const double moved = resolve_pair(x[i], y[i], x[j], y[j], diameter);
        if (moved > 0) {
          bound_[i] += moved * kBoundSlack;
          bound_[j] += moved * kBoundSlack;
        }
      }
      // The bounds only grow during the pass, so if no two of them reach the margin now, no
      // unlisted pair touched at any moment of it: the pass equals the all-pairs pass.
      if (top_two_bounds() >= kMargin * (1.0 - 1e-9)) {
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
  for (int i = 0; i < n_; ++i) {
    for (const Disc& b : bollards) {
      resolve_fixed(x[i], y[i], b, radius_);
    }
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
