#include "sim/contacts.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
  pair_count_ = 0;
  levels_ = 0;
  first_.assign(static_cast<size_t>(robots) + 1, 0);
  partner_.assign(capacity, 0);
  run_i_.assign(capacity, 0);
  run_j_.assign(capacity, 0);
  level_start_.assign(capacity + 2, 0);
  swept_i_.assign(capacity, 0);
  swept_j_.assign(capacity, 0);
  robot_level_.assign(robots, 0);
  pair_level_.assign(capacity, 0);
  correction_.assign(robots, 0.0);
  saved_x_.assign(robots, 0.0);
  saved_y_.assign(robots, 0.0);
  built_x_.assign(robots, 0.0);
  built_y_.assign(robots, 0.0);
  by_x_.resize(robots);
  std::iota(by_x_.begin(), by_x_.end(), 0u);
}

// Sort and sweep along x: robots stay nearly sorted between builds, so the insertion sort is
// nearly linear. The pairs are then put in (i, j) order by a counting sort on i and an
// insertion sort of each robot's few partners, and scheduled by level.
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
  const size_t capacity = partner_.size();
  std::fill(first_.begin(), first_.end(), 0u);
  for (int a = 0; a < n_; ++a) {
    const uint32_t i = by_x_[a];
    for (int b = a + 1; b < n_; ++b) {
      const uint32_t j = by_x_[b];
      const double dx = x[j] - x[i];
      if (dx >= reach) break;
      const double dy = y[j] - y[i];
      if (dx * dx + dy * dy >= reach2) continue;
      if (pair_count_ == capacity) return false;
      const uint32_t lo = std::min(i, j), hi = std::max(i, j);
      swept_i_[pair_count_] = lo;
      swept_j_[pair_count_] = hi;
      ++pair_count_;
      ++first_[lo + 1];
    }
  }
  for (int i = 0; i < n_; ++i) first_[i + 1] += first_[i];
  // Place each pair in its robot's bucket (robot_level_ serves as the fill cursor here).
  for (int i = 0; i < n_; ++i) robot_level_[i] = first_[i];
  for (size_t k = 0; k < pair_count_; ++k) partner_[robot_level_[swept_i_[k]]++] = swept_j_[k];
  for (int i = 0; i < n_; ++i) {  // a robot has a few partners: insertion sort
    uint32_t* p = partner_.data();
    for (uint32_t a = first_[i] + 1; a < first_[i + 1]; ++a) {
      const uint32_t v = p[a];
      uint32_t b = a;
      for (; b > first_[i] && p[b - 1] > v; --b) p[b] = p[b - 1];
      p[b] = v;
    }
  }
  schedule_levels();
  std::copy(x.begin(), x.end(), built_x_.begin());
  std::copy(y.begin(), y.end(), built_y_.begin());
  return true;
}

// Levels in (i, j) order: a pair comes one level after the latest earlier pair on either of
// its robots. Then a counting sort by level, stable, so each level keeps (i, j) order.
void ContactSolver::schedule_levels() {
  std::fill(robot_level_.begin(), robot_level_.end(), 0u);
  levels_ = 0;
  for (int i = 0; i < n_; ++i) {
    for (uint32_t k = first_[i]; k < first_[i + 1]; ++k) {
      const uint32_t j = partner_[k];
      const uint32_t level = std::max(robot_level_[i], robot_level_[j]) + 1;
      robot_level_[i] = robot_level_[j] = level;
      pair_level_[k] = level - 1;
      levels_ = std::max<size_t>(levels_, level);
    }
  }
  std::fill(level_start_.begin(), level_start_.begin() + static_cast<long>(levels_) + 2, 0u);
  for (size_t k = 0; k < pair_count_; ++k) ++level_start_[pair_level_[k] + 2];
  for (size_t l = 2; l < levels_ + 2; ++l) level_start_[l] += level_start_[l - 1];
  // level_start_[l + 1] is now the fill cursor of level l; after filling it is level l's end.
  for (int i = 0; i < n_; ++i) {
    for (uint32_t k = first_[i]; k < first_[i + 1]; ++k) {
      const uint32_t slot = level_start_[pair_level_[k] + 1]++;
      run_i_[slot] = static_cast<uint32_t>(i);
      run_j_[slot] = partner_[k];
    }
  }
}

bool ContactSolver::listed_pairs(double* x, double* y) {
  const double diameter = 2 * radius_;
  double* correction = correction_.data();
  const uint32_t* run_i = run_i_.data();
  const uint32_t* run_j = run_j_.data();
#if defined(__SSE2__)
  const __m128d diameter2 = _mm_set1_pd(diameter), squared = _mm_set1_pd(diameter * diameter);
  const __m128d half_factor = _mm_set1_pd(0.5), zero = _mm_setzero_pd();
  __m128d any = zero;
#endif
  bool touched = false;
  for (size_t level = 0; level < levels_; ++level) {
    uint32_t k = level_start_[level];
    const uint32_t end = level_start_[level + 1];
#if defined(__SSE2__)
    // Two pairs per instruction: element-wise IEEE operations give the same bits in either
    // lane as the scalar code of resolve_pair (tests/sim/oracle_test compares every step).
    for (; k + 2 <= end; k += 2) {
      const uint32_t i0 = run_i[k], j0 = run_j[k], i1 = run_i[k + 1], j1 = run_j[k + 1];
      const __m128d xi = _mm_setr_pd(x[i0], x[i1]), yi = _mm_setr_pd(y[i0], y[i1]);
      const __m128d xj = _mm_setr_pd(x[j0], x[j1]), yj = _mm_setr_pd(y[j0], y[j1]);
      const __m128d dx = _mm_sub_pd(xj, xi), dy = _mm_sub_pd(yj, yi);
      const __m128d dist2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
      const __m128d overlap = _mm_cmplt_pd(dist2, squared);  // not (dist2 >= diameter²)
      if (_mm_movemask_pd(_mm_and_pd(overlap, _mm_cmpeq_pd(dist2, zero)))) {
        // Coincident centres (never seen outside hand-built tests): the scalar rule.
        for (uint32_t m = k; m < k + 2; ++m) {
          const double moved =
              resolve_pair(x[run_i[m]], y[run_i[m]], x[run_j[m]], y[run_j[m]], diameter);
          correction[run_i[m]] += moved;
          correction[run_j[m]] += moved;
          touched = touched || moved > 0;
        }
        continue;
      }
      const __m128d dist = _mm_sqrt_pd(dist2);
      const __m128d half = _mm_mul_pd(half_factor, _mm_sub_pd(diameter2, dist));
      const __m128d scale = _mm_div_pd(half, dist);
      const __m128d sx = _mm_mul_pd(dx, scale), sy = _mm_mul_pd(dy, scale);
      auto pick = [&](__m128d moved, __m128d kept) {
        return _mm_or_pd(_mm_and_pd(overlap, moved), _mm_andnot_pd(overlap, kept));
      };
      const __m128d nxi = pick(_mm_sub_pd(xi, sx), xi), nyi = pick(_mm_sub_pd(yi, sy), yi);
      const __m128d nxj = pick(_mm_add_pd(xj, sx), xj), nyj = pick(_mm_add_pd(yj, sy), yj);
      _mm_storel_pd(&x[i0], nxi);
      _mm_storeh_pd(&x[i1], nxi);
      _mm_storel_pd(&y[i0], nyi);
      _mm_storeh_pd(&y[i1], nyi);
      _mm_storel_pd(&x[j0], nxj);
      _mm_storeh_pd(&x[j1], nxj);
      _mm_storel_pd(&y[j0], nyj);
      _mm_storeh_pd(&y[j1], nyj);
      const __m128d moved = _mm_and_pd(overlap, half);
      any = _mm_or_pd(any, overlap);
      const double m0 = _mm_cvtsd_f64(moved), m1 = _mm_cvtsd_f64(_mm_unpackhi_pd(moved, moved));
      correction[i0] += m0;
      correction[j0] += m0;
      correction[i1] += m1;
      correction[j1] += m1;
    }
#endif
    for (; k < end; ++k) {
      const uint32_t i = run_i[k], j = run_j[k];
      const double moved = resolve_pair(x[i], y[i], x[j], y[j], diameter);
      correction[i] += moved;
      correction[j] += moved;
      touched = touched || moved > 0;
    }
  }
#if defined(__SSE2__)
  touched = touched || _mm_movemask_pd(any) != 0;
#endif
  return touched;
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
    // Rebuild at two thirds of the margin, leaving a third for this pass's corrections (more
    // than they use outside jams), so that the all-pairs fallback stays rare.
    if (!list_valid_ || 3 * largest >= kMargin) {
      list_valid_ = build_list(x, y);
      largest = 0;
      ++counters.pair_list_rebuilds;
      if (!list_valid_) ++counters.pair_list_overflows;
    }
    bool exact = list_valid_;
    if (exact) {
      std::copy(x.begin(), x.end(), saved_x_.begin());
      std::copy(y.begin(), y.end(), saved_y_.begin());
      const bool touched = listed_pairs(x.data(), y.data());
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
