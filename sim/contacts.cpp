#include "sim/contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  // Two sentinel points after the robots, far apart: the pair that pads a level.
  points_.assign(static_cast<size_t>(robots) + 2, Point{0, 0});
  points_[robots] = {-1e6, -1e6};
  points_[robots + 1] = {1e6, 1e6};
  first_.assign(static_cast<size_t>(robots) + 1, 0);
  partner_.assign(capacity, 0);
  // Every level may get a pad: at most twice the pairs.
  run_i_.assign(2 * capacity, 0);
  run_j_.assign(2 * capacity, 0);
  run_count_ = 0;
  level_start_.assign(capacity + 2, 0);
  swept_i_.assign(capacity, 0);
  swept_j_.assign(capacity, 0);
  robot_level_.assign(robots, 0);
  pair_level_.assign(capacity, 0);
  correction_.assign(2 * (static_cast<size_t>(robots) + 2), 0.0);
  built_x_.assign(robots, 0.0);
  built_y_.assign(robots, 0.0);
  sorted_x_.assign(static_cast<size_t>(robots) + 2, std::numeric_limits<double>::infinity());
  sorted_y_.assign(static_cast<size_t>(robots) + 2, 0.0);
  by_x_.resize(robots);
  std::iota(by_x_.begin(), by_x_.end(), 0u);
}

// Sort and sweep along x: robots stay nearly sorted between builds, so the insertion sort is
// nearly linear. The pairs are then put in (i, j) order by a counting sort on i and an
// insertion sort of each robot's few partners, and scheduled by level.
bool ContactSolver::build_list() {
  const double reach = 2 * radius_ + kMargin;
  const double reach2 = reach * reach;
  const Point* p = points_.data();
  for (int a = 1; a < n_; ++a) {
    const uint32_t v = by_x_[a];
    int b = a - 1;
    while (b >= 0 && p[by_x_[b]].x > p[v].x) {
      by_x_[b + 1] = by_x_[b];
      --b;
    }
    by_x_[b + 1] = v;
  }
  // The positions in sweep order, so that two candidates load at once; one padding entry
  // beyond the last robot ends every sweep (its x is +inf).
  for (int a = 0; a < n_; ++a) {
    sorted_x_[a] = p[by_x_[a]].x;
    sorted_y_[a] = p[by_x_[a]].y;
  }
  pair_count_ = 0;
  const size_t capacity = partner_.size();
  std::fill(first_.begin(), first_.end(), 0u);
  auto add = [&](uint32_t i, uint32_t j) {
    if (pair_count_ == capacity) return false;
    const uint32_t lo = std::min(i, j), hi = std::max(i, j);
    swept_i_[pair_count_] = lo;
    swept_j_[pair_count_] = hi;
    ++pair_count_;
    ++first_[lo + 1];
    return true;
  };
  const double* sx = sorted_x_.data();
  const double* sy = sorted_y_.data();
  // Which pairs are listed only decides speed, not results: any superset of the pairs closer
  // than `reach` is exact (see solve).
  for (int a = 0; a < n_; ++a) {
    const uint32_t i = by_x_[a];
    int b = a + 1;
#if defined(__SSE2__)
    const __m128d xi = _mm_set1_pd(sx[a]), yi = _mm_set1_pd(sy[a]);
    const __m128d v_reach = _mm_set1_pd(reach), v_reach2 = _mm_set1_pd(reach2);
    for (; b < n_; b += 2) {  // sx[n_] is +inf: the second lane of the last pair never passes
      const __m128d dx = _mm_sub_pd(_mm_loadu_pd(sx + b), xi);
      const __m128d dy = _mm_sub_pd(_mm_loadu_pd(sy + b), yi);
      const __m128d near =
          _mm_and_pd(_mm_cmplt_pd(dx, v_reach),
                     _mm_cmplt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), v_reach2));
      int hits = _mm_movemask_pd(near);
      if (hits & 1 && !add(i, by_x_[b])) return false;
      if (hits & 2 && !add(i, by_x_[b + 1])) return false;
      if (!(_mm_cvtsd_f64(_mm_unpackhi_pd(dx, dx)) < reach)) break;  // sorted: the rest are farther
    }
#else
    for (; b < n_; ++b) {
      const double dx = sx[b] - sx[a];
      if (dx >= reach) break;
      const double dy = sy[b] - sy[a];
      if (dx * dx + dy * dy < reach2 && !add(i, by_x_[b])) return false;
    }
#endif
  }
  for (int i = 0; i < n_; ++i) first_[i + 1] += first_[i];
  // Place each pair in its robot's bucket (robot_level_ serves as the fill cursor here).
  for (int i = 0; i < n_; ++i) robot_level_[i] = first_[i];
  for (size_t k = 0; k < pair_count_; ++k) partner_[robot_level_[swept_i_[k]]++] = swept_j_[k];
  for (int i = 0; i < n_; ++i) {  // a robot has a few partners: insertion sort
    uint32_t* q = partner_.data();
    for (uint32_t a = first_[i] + 1; a < first_[i + 1]; ++a) {
      const uint32_t v = q[a];
      uint32_t b = a;
      for (; b > first_[i] && q[b - 1] > v; --b) q[b] = q[b - 1];
      q[b] = v;
    }
  }
  schedule_levels();
  return true;
}

// Levels in (i, j) order: a pair comes one level after the latest earlier pair on either of
// its robots. Then a counting sort by level, stable, so each level keeps (i, j) order. Each
// level is padded to an even length with the pair of the two sentinel points, which never
// overlap, so that the pass takes its pairs two at a time without a pair of the next level.
void ContactSolver::schedule_levels() {
  std::fill(robot_level_.begin(), robot_level_.end(), 0u);
  size_t levels = 0;
  for (int i = 0; i < n_; ++i) {
    for (uint32_t k = first_[i]; k < first_[i + 1]; ++k) {
      const uint32_t j = partner_[k];
      const uint32_t level = std::max(robot_level_[i], robot_level_[j]) + 1;
      robot_level_[i] = robot_level_[j] = level;
      pair_level_[k] = level - 1;
      levels = std::max<size_t>(levels, level);
    }
  }
  // level_start_[l + 1] counts level l's pairs, rounded up to even; then prefix sums.
  std::fill(level_start_.begin(), level_start_.begin() + static_cast<long>(levels) + 2, 0u);
  for (size_t k = 0; k < pair_count_; ++k) ++level_start_[pair_level_[k] + 1];
  constexpr uint32_t stride = sizeof(Point);
  const uint32_t sentinel_a = static_cast<uint32_t>(n_) * stride, sentinel_b = sentinel_a + stride;
  for (size_t l = 1; l <= levels; ++l) level_start_[l] += level_start_[l] & 1;
  for (size_t l = 1; l <= levels; ++l) level_start_[l] += level_start_[l - 1];
  run_count_ = level_start_[levels];
  // The pads: the last slot of each odd level (overwritten below when the level is full).
  for (size_t l = 0; l < levels; ++l) {
    run_i_[level_start_[l + 1] - 1] = sentinel_a;
    run_j_[level_start_[l + 1] - 1] = sentinel_b;
  }
  for (int i = 0; i < n_; ++i) {
    for (uint32_t k = first_[i]; k < first_[i + 1]; ++k) {
      const uint32_t slot = level_start_[pair_level_[k]]++;
      run_i_[slot] = static_cast<uint32_t>(i) * stride;
      run_j_[slot] = partner_[k] * stride;
    }
  }
}

// Two pairs of one level per SSE2 instruction, in level order. The pairs of a level share no
// robot, so their square roots and divisions overlap, and each pair reads exactly the positions
// it would read in the (i, j) pass. The arithmetic is resolve_pair's, element by element.
// A pair that does not overlap subtracts +0 from each coordinate, which leaves every double
// unchanged (x − (+0) = x, also for ±0), so no branch depends on one pair's overlap test; two
// pairs that both miss skip the rest. Coincident centres (never seen outside hand-built tests)
// make 0·∞ = NaN in the push: the pass reports it, and the sub-step is redone all-pairs (their
// push of r each would break the margin anyway).
ContactSolver::Pass ContactSolver::listed_pairs() {
  const double diameter = 2 * radius_;
  char* const points = reinterpret_cast<char*>(points_.data());
  char* const correction = reinterpret_cast<char*>(correction_.data());
  const uint32_t* run_i = run_i_.data();
  const uint32_t* run_j = run_j_.data();
  const size_t count = run_count_;  // a local: the stores below could alias a member
#if defined(__SSE2__)
  const __m128d diameter2 = _mm_set1_pd(diameter), squared = _mm_set1_pd(diameter * diameter);
  const __m128d half_factor = _mm_set1_pd(0.5), sign = _mm_set1_pd(-0.0);
  __m128d any = _mm_setzero_pd(), coincident = _mm_setzero_pd();
  for (size_t k = 0; k < count; k += 2) {
    double* const pi0 = reinterpret_cast<double*>(points + run_i[k]);
    double* const pj0 = reinterpret_cast<double*>(points + run_j[k]);
    double* const pi1 = reinterpret_cast<double*>(points + run_i[k + 1]);
    double* const pj1 = reinterpret_cast<double*>(points + run_j[k + 1]);
    const __m128d a0 = _mm_load_pd(pi0), a1 = _mm_load_pd(pi1);
    const __m128d b0 = _mm_load_pd(pj0), b1 = _mm_load_pd(pj1);
    const __m128d xi = _mm_unpacklo_pd(a0, a1), yi = _mm_unpackhi_pd(a0, a1);
    const __m128d xj = _mm_unpacklo_pd(b0, b1), yj = _mm_unpackhi_pd(b0, b1);
    const __m128d dx = _mm_sub_pd(xj, xi), dy = _mm_sub_pd(yj, yi);
    const __m128d dist2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
    const __m128d overlap = _mm_cmplt_pd(dist2, squared);  // not (dist2 >= diameter²)
    if (_mm_movemask_pd(overlap) == 0) continue;           // neither pair touches
    const __m128d dist = _mm_sqrt_pd(dist2);
    const __m128d half = _mm_mul_pd(half_factor, _mm_sub_pd(diameter2, dist));
    const __m128d scale = _mm_div_pd(half, dist);
    const __m128d sx = _mm_mul_pd(dx, scale), sy = _mm_mul_pd(dy, scale);
    coincident = _mm_or_pd(coincident, _mm_cmpunord_pd(sx, sx));
    // i moves by −s, j by +s: j subtracts −s (x − (−s) = x + s exactly).
    const __m128d nxi = _mm_sub_pd(xi, _mm_and_pd(overlap, sx));
    const __m128d nyi = _mm_sub_pd(yi, _mm_and_pd(overlap, sy));
    const __m128d nxj = _mm_sub_pd(xj, _mm_and_pd(overlap, _mm_xor_pd(sx, sign)));
    const __m128d nyj = _mm_sub_pd(yj, _mm_and_pd(overlap, _mm_xor_pd(sy, sign)));
    _mm_store_pd(pi0, _mm_unpacklo_pd(nxi, nyi));
    _mm_store_pd(pi1, _mm_unpackhi_pd(nxi, nyi));
    _mm_store_pd(pj0, _mm_unpacklo_pd(nxj, nyj));
    _mm_store_pd(pj1, _mm_unpackhi_pd(nxj, nyj));
    const __m128d moved = _mm_and_pd(overlap, half);
    any = _mm_or_pd(any, overlap);
    double* const ci0 = reinterpret_cast<double*>(correction + run_i[k]);
    double* const ci1 = reinterpret_cast<double*>(correction + run_i[k + 1]);
    double* const cj0 = reinterpret_cast<double*>(correction + run_j[k]);
    double* const cj1 = reinterpret_cast<double*>(correction + run_j[k + 1]);
    const __m128d ci = _mm_add_pd(_mm_loadh_pd(_mm_load_sd(ci0), ci1), moved);
    _mm_store_sd(ci0, ci);
    _mm_storeh_pd(ci1, ci);
    const __m128d cj = _mm_add_pd(_mm_loadh_pd(_mm_load_sd(cj0), cj1), moved);
    _mm_store_sd(cj0, cj);
    _mm_storeh_pd(cj1, cj);
  }
  if (_mm_movemask_pd(coincident) != 0) return Pass::coincident;
  return _mm_movemask_pd(any) != 0 ? Pass::touched : Pass::untouched;
#else
  bool touched = false;
  for (size_t k = 0; k < count; ++k) {
    double* const pi = reinterpret_cast<double*>(points + run_i[k]);
    double* const pj = reinterpret_cast<double*>(points + run_j[k]);
    const double moved = resolve_pair(pi[0], pi[1], pj[0], pj[1], diameter);
    *reinterpret_cast<double*>(correction + run_i[k]) += moved;
    *reinterpret_cast<double*>(correction + run_j[k]) += moved;
    touched = touched || moved > 0;
  }
  return touched ? Pass::touched : Pass::untouched;
#endif
}

void ContactSolver::all_pairs(std::span<double> x, std::span<double> y) {
  const double diameter = 2 * radius_;
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) resolve_pair(x[i], y[i], x[j], y[j], diameter);
}

// Copies the positions into points_ and returns the largest squared displacement since the
// last build, two robots per SSE2 instruction (max is exact, so the order does not matter).
double ContactSolver::load_points(const double* x, const double* y) {
  const double* bx = built_x_.data();
  const double* by = built_y_.data();
  double* out = reinterpret_cast<double*>(points_.data());
  int i = 0;
  double best = 0;
#if defined(__SSE2__)
  __m128d lanes = _mm_setzero_pd();
  for (; i + 2 <= n_; i += 2) {
    const __m128d px = _mm_loadu_pd(x + i), py = _mm_loadu_pd(y + i);
    _mm_store_pd(out + 2 * i, _mm_unpacklo_pd(px, py));
    _mm_store_pd(out + 2 * i + 2, _mm_unpackhi_pd(px, py));
    const __m128d dx = _mm_sub_pd(px, _mm_loadu_pd(bx + i));
    const __m128d dy = _mm_sub_pd(py, _mm_loadu_pd(by + i));
    lanes = _mm_max_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), lanes);
  }
  best = std::max(_mm_cvtsd_f64(lanes), _mm_cvtsd_f64(_mm_unpackhi_pd(lanes, lanes)));
#endif
  for (; i < n_; ++i) {
    points_[i] = {x[i], y[i]};
    const double dx = x[i] - bx[i], dy = y[i] - by[i];
    best = std::max(best, dx * dx + dy * dy);
  }
  return best;
}

double ContactSolver::largest_correction() const {
  const double* c = correction_.data();  // robot i at 2·i; the odd entries stay 0
  double best = 0;
#if defined(__SSE2__)
  __m128d lanes = _mm_setzero_pd();
  for (int i = 0; i < n_; ++i) lanes = _mm_max_pd(_mm_load_pd(c + 2 * i), lanes);
  best = std::max(_mm_cvtsd_f64(lanes), _mm_cvtsd_f64(_mm_unpackhi_pd(lanes, lanes)));
#else
  for (int i = 0; i < n_; ++i) best = std::max(best, c[2 * i]);
#endif
  return best;
}

// The end of a sub-step: robots against the bollards, then the walls (a robot never ends a
// sub-step inside a wall), on plain arrays (the oracle, the fallback) or on points_.
void ContactSolver::bollards_and_walls(std::span<double> x, std::span<double> y,
                                       std::span<const Disc> bollards) const {
  if (!bollards.empty()) {
    for (int i = 0; i < n_; ++i)
      for (const Disc& b : bollards) resolve_fixed(x[i], y[i], b, radius_);
  }
  const double lo = radius_, hi = arena_ - radius_;
  for (int i = 0; i < n_; ++i) {
    const double cx = std::clamp(x[i], lo, hi), cy = std::clamp(y[i], lo, hi);
    x[i] = cx;
    y[i] = cy;
  }
}

// The same on points_, then back into x and y. std::clamp(v, lo, hi) is max(v, lo), then
// min(·, hi): both pick the bound only when v is beyond it (a position equal to a bound is
// that bound's double, as lo and hi are positive).
void ContactSolver::store_points(std::span<double> x, std::span<double> y,
                                 std::span<const Disc> bollards) {
  if (!bollards.empty()) {
    for (int i = 0; i < n_; ++i)
      for (const Disc& b : bollards) resolve_fixed(points_[i].x, points_[i].y, b, radius_);
  }
  const double lo = radius_, hi = arena_ - radius_;
#if defined(__SSE2__)
  const __m128d v_lo = _mm_set1_pd(lo), v_hi = _mm_set1_pd(hi);
  const double* in = reinterpret_cast<const double*>(points_.data());
  for (int i = 0; i < n_; ++i) {
    const __m128d p = _mm_min_pd(_mm_max_pd(_mm_load_pd(in + 2 * i), v_lo), v_hi);
    _mm_store_sd(&x[i], p);
    _mm_storeh_pd(&y[i], p);
  }
#else
  for (int i = 0; i < n_; ++i) {
    x[i] = std::clamp(points_[i].x, lo, hi);
    y[i] = std::clamp(points_[i].y, lo, hi);
  }
#endif
}

void ContactSolver::solve(std::span<double> x, std::span<double> y, std::span<const Disc> bollards,
                          bool fast, Counters& counters) {
  if (!fast) {
    all_pairs(x, y);
    bollards_and_walls(x, y, bollards);
    return;
  }
  // Unlisted pairs were ≥ 2r + margin apart at the build. Each robot is now at most `largest`
  // from where it was then, and moves during the pass only by the corrections it receives; so
  // two robots i, j close in by at most 2·largest + c_i + c_j.
  const double largest2 = load_points(x.data(), y.data());
  double largest = list_valid_ ? std::sqrt(largest2) * kBoundSlack : 0.0;
  // Rebuild at two thirds of the margin, leaving a third for this pass's corrections (more
  // than they use outside jams), so that the all-pairs fallback stays rare.
  if (!list_valid_ || 3 * largest >= kMargin) {
    list_valid_ = build_list();
    if (list_valid_) {
      std::copy(x.begin(), x.end(), built_x_.begin());
      std::copy(y.begin(), y.end(), built_y_.begin());
    }
    largest = 0;
    ++counters.pair_list_rebuilds;
    if (!list_valid_) ++counters.pair_list_overflows;
  }
  if (list_valid_) {
    const Pass pass = listed_pairs();
    // The largest correction of this pass (taken twice: at least the two largest).
    double most = 0;
    if (pass != Pass::untouched) {
      most = largest_correction() * kBoundSlack;
      std::fill(correction_.begin(), correction_.end(), 0.0);
    }
    // The bounds only grow during the pass, so if they hold now they held at every pair of
    // it: no unlisted pair touched, and the pass equals the all-pairs pass.
    if (pass != Pass::coincident && 2 * largest + 2 * most < kMargin * (1.0 - 1e-9)) {
      store_points(x, y, bollards);
      return;
    }
  }
  // x and y still hold the positions the pass began with.
  ++counters.contact_fallbacks;
  all_pairs(x, y);
  bollards_and_walls(x, y, bollards);
  list_valid_ = false;  // rebuild from the corrected positions on the next sub-step
}

}  // namespace swarmgrid::sim
