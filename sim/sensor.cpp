#include "sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/epuck.h"
#include "sim/trig.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace swarmgrid::sim {
namespace {

// A disc centre in the camera frame: `along` the heading, `lateral` to its left.
struct CameraFrame {
  double along, lateral;
};
inline CameraFrame to_camera(double px, double py, double cx, double cy, double c, double s) {
  const double wx = px - cx, wy = py - cy;
  return {wx * c + wy * s, wy * c - wx * s};
}

// Conservative: a disc of radius R drawn on either pixel has |lateral| < R + d·sin β, with
// d ≤ |along| + |lateral| (see Beam); and it cannot lie a full radius behind the camera.
inline bool may_be_drawn(const Beam& beam, const CameraFrame& f, double radius) {
  return f.along > -radius && std::fabs(f.lateral) * beam.one_minus_sin_beta <
                                  radius + std::fabs(f.along) * beam.sin_beta;
}

inline void keep_nearer(PixelHit& hit, double d, int index, int group) {
  if (hit.index < 0 || d < hit.distance || (d == hit.distance && index < hit.index))
    hit = {d, index, group};
}

}  // namespace

Beam::Beam(double fp) : footprint(fp) {
  // β: the outermost angle either pixel's footprint reaches; 0 for the ideal ray. Inflated a
  // little so that the prefilter stays conservative whatever the rounding.
  const double beta = fp > 0 ? -epuck::kPixelRightAngle + fp * epuck::kPixelPitch : 0.0;
  sin_beta = trig::sin(beta) * (1 + 1e-6) + 1e-12;
  one_minus_sin_beta = 1 - sin_beta;
  // The same expressions as in draw_disc, so that the edges are the same doubles.
  const double w = footprint * epuck::kPixelPitch;
  const double edges[4] = {epuck::kPixelRightAngle - w, epuck::kPixelRightAngle + w,
                           epuck::kPixelLeftAngle - w, epuck::kPixelLeftAngle + w};
  for (int e = 0; e < 4; ++e) {
    edge[e] = edges[e];
    double sn, cs;
    trig::sincos(edges[e], sn, cs);
    tan_edge[e] = sn / cs;  // a few ulp off tan(edge): far inside draw_disc_fast's tolerance
  }
}

void draw_disc(PixelHit& right, PixelHit& left, const Beam& beam, double along, double lateral,
               double radius, int index, int group) {
  const double d2 = along * along + lateral * lateral;
  if (d2 == 0) return;  // a disc centred on the camera has no direction
  const double d = std::sqrt(d2);
  const double phi = trig::atan2(lateral, along);
  const double half = trig::atan(radius / d);  // as the reference camera does (not asin)
  const double lo = phi - half, hi = phi + half;
  if (beam.footprint == 0) {  // one ideal ray along the heading, seen by both pixels
    if (lo <= 0 && hi >= 0) {
      keep_nearer(right, d, index, group);
      keep_nearer(left, d, index, group);
    }
    return;
  }
  // The span [lo, hi] is drawn on a pixel when it meets the open footprint (φp − w, φp + w).
  const double w = beam.footprint * epuck::kPixelPitch;
  if (lo < epuck::kPixelRightAngle + w && hi > epuck::kPixelRightAngle - w)
    keep_nearer(right, d, index, group);
  if (lo < epuck::kPixelLeftAngle + w && hi > epuck::kPixelLeftAngle - w)
    keep_nearer(left, d, index, group);
}

namespace {

// Which side of edge E the span [φ − half, φ + half] of draw_disc lies on, without atan, for a
// disc ahead of the camera (along > 0, |lateral| ≤ along, d ≥ R, so φ ∈ [−π/4, π/4] and
// half = atan(R/d) ∈ (0, π/4]). With t = tan E, tan(φ − E) = (l − a·t)/(a + l·t) and
// tan(half) = R/d, so, tan being increasing on (−π/2, π/2):
//   φ − half < E  ⟺  R·(a + l·t) − (l − a·t)·d > 0,
//   φ + half > E  ⟺  (l − a·t)·d + R·(a + l·t) > 0.
// Each value divided by d·(a + l·t) is a difference of tangents; the angles lie in
// (−1.05, π/4], where tan' ≤ 4, so the angles differ by at least a quarter of that. Only when
// the value is below kTol·d·(a + l·t) (angles within about 2.5e-12 rad, more than 100 times the
// few 1e-16 rad by which draw_disc's own atan and rounding can err, and far above the rounding
// here) is the side left undecided.
constexpr double kTol = 1e-11;
enum class Side { yes, no, unsure };
inline Side decided(double value, double scale) {
  return value > scale ? Side::yes : value < -scale ? Side::no : Side::unsure;
}

inline bool would_keep(const PixelHit& hit, double d, int index) {
  return hit.index < 0 || d < hit.distance || (d == hit.distance && index < hit.index);
}

}  // namespace

void draw_disc_fast(PixelHit& right, PixelHit& left, const Beam& beam, double along, double lateral,
                    double radius, int index, int group) {
  const double d2 = along * along + lateral * lateral;
  if (d2 == 0) return;
  const double d = std::sqrt(d2);
  const bool right_open = would_keep(right, d, index), left_open = would_keep(left, d, index);
  if (!right_open && !left_open) return;  // nearer discs hold both pixels: nothing can change
  if (beam.footprint == 0 || !(along > 0) || std::fabs(lateral) > along || d < radius) {
    draw_disc(right, left, beam, along, lateral, radius, index, group);
    return;
  }
  bool drawn[2] = {false, false};
  const bool open[2] = {right_open, left_open};
  for (int p = 0; p < 2; ++p) {
    if (!open[p]) continue;
    // Pixel p is drawn when the span's low end is below its upper edge and the span's high
    // end above its lower edge.
    const double t_lo = beam.tan_edge[2 * p], t_hi = beam.tan_edge[2 * p + 1];
    const double den_hi = along + lateral * t_hi, den_lo = along + lateral * t_lo;
    const Side below = decided(radius * den_hi - (lateral - along * t_hi) * d, kTol * d * den_hi);
    const Side above = decided((lateral - along * t_lo) * d + radius * den_lo, kTol * d * den_lo);
    if (below == Side::no || above == Side::no) continue;
    if (below == Side::unsure || above == Side::unsure) {
      draw_disc(right, left, beam, along, lateral, radius, index, group);
      return;
    }
    drawn[p] = true;
  }
  if (drawn[0]) keep_nearer(right, d, index, group);
  if (drawn[1]) keep_nearer(left, d, index, group);
}

int classify(const PixelHit& right, const PixelHit& left, int own_group) {
  if ((right.index >= 0 && right.group == own_group) ||
      (left.index >= 0 && left.group == own_group))
    return 1;
  if (right.index >= 0 && left.index >= 0) return 2;
  return 0;
}

// One robot's view: its camera, heading and group, and the world it looks at.
struct Sensor::Query {
  int robot, group;
  double cx, cy, c, s;  // camera position and heading unit vector
  std::span<const double> x, y;
  std::span<const int8_t> groups;
};

void Slabs::init(int robots, double arena, double target_width, double target_cell) {
  count = std::max(1, std::min(4096, static_cast<int>(arena / target_width)));
  width = arena / count;
  inv_width = 1.0 / width;
  cells = std::max(1, std::min(65536, static_cast<int>(arena / target_cell)));
  cell = arena / cells;
  inv_cell = 1.0 / cell;
  start.assign(static_cast<size_t>(count) * cells + 1, 0);
  fill.assign(start.size(), 0);
  robot.resize(robots);
  std::iota(robot.begin(), robot.end(), 0u);
  cell_of_robot.assign(robots, 0);
  x.assign(static_cast<size_t>(robots) + 1, 0.0);
  y.assign(static_cast<size_t>(robots) + 1, 0.0);
}

void Slabs::copy_positions(std::span<const double> px, std::span<const double> py) {
  for (size_t m = 0; m < robot.size(); ++m) {
    x[m] = px[robot[m]];
    y[m] = py[robot[m]];
  }
}

// A counting sort by (slab, cell); robots of one cell stay in index order.
void Slabs::bin(std::span<const double> across, std::span<const double> along) {
  const size_t n = robot.size();
  std::fill(start.begin(), start.end(), 0u);
  for (size_t i = 0; i < n; ++i) {
    const int slab = std::clamp(static_cast<int>(across[i] * inv_width), 0, count - 1);
    const int c = std::clamp(static_cast<int>(along[i] * inv_cell), 0, cells - 1);
    cell_of_robot[i] = static_cast<uint32_t>(slab * cells + c);
    ++start[cell_of_robot[i] + 1];
  }
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::copy(start.begin(), start.end(), fill.begin());
  for (size_t i = 0; i < n; ++i) robot[fill[cell_of_robot[i]]++] = static_cast<uint32_t>(i);
}

void Sensor::init(int robots, double arena, double robot_radius, double footprint) {
  n_ = robots;
  arena_ = arena;
  radius_ = robot_radius;
  beam_ = Beam(footprint);
  columns_.init(robots, arena, 16 * robot_radius, 2 * robot_radius);
  rows_.init(robots, arena, 16 * robot_radius, 2 * robot_radius);
}

int Sensor::sense_one_all(const Query& q, std::span<const Disc> bollards,
                          Counters& counters) const {
  PixelHit right, left;
  for (int j = 0; j < n_; ++j) {
    if (j == q.robot) continue;  // the robot never sees itself
    const CameraFrame f = to_camera(q.x[j], q.y[j], q.cx, q.cy, q.c, q.s);
    ++counters.sensor_exact_tests;
    draw_disc(right, left, beam_, f.along, f.lateral, radius_, j, q.groups[j]);
  }
  for (size_t k = 0; k < bollards.size(); ++k) {
    const CameraFrame f = to_camera(bollards[k].x, bollards[k].y, q.cx, q.cy, q.c, q.s);
    draw_disc(right, left, beam_, f.along, f.lateral, bollards[k].radius, n_ + static_cast<int>(k),
              bollards[k].group);
  }
  return classify(right, left, q.group);
}

// Walks the slabs that cross the ray's main direction, nearest first. With u the main axis
// (x for columns) and w the other, a point of the prefilter's region at distance `along` a and
// offset l has u = cu + a·hu − l·hw·σ and w = cw + a·hw + l·hu·σ, |l| ≤ h(a) = (r + a·sin β) /
// (1 − sin β). In slab [U0, U1] that bounds a, and so w, to intervals computed in closed form;
// only robots whose w lies in the interval are tested. Every unseen candidate lies in a later
// slab, at an along no smaller than that slab's lower bound: the walk stops once both pixels
// hold a disc nearer than that, or at the arena's edge.
// One function on purpose (about 100 lines): it is the sensor's hot loop, and the slab bounds,
// the early stop and the SSE2 and scalar candidate loops share a dozen running values that a
// split would pass by reference through calls in the innermost loop. Its readings equal the
// oracle engine's (sense_one_all) in tests/sim/sensor_test.cpp and tests/sim/oracle_test.cpp.
int Sensor::sense_one_slabs(const Query& q, std::span<const Disc> bollards,
                            Counters& counters) const {
  PixelHit right, left;
  for (size_t k = 0; k < bollards.size(); ++k) {
    const CameraFrame f = to_camera(bollards[k].x, bollards[k].y, q.cx, q.cy, q.c, q.s);
    draw_disc(right, left, beam_, f.along, f.lateral, bollards[k].radius, n_ + static_cast<int>(k),
              bollards[k].group);
  }
  const bool by_columns = std::fabs(q.c) >= std::fabs(q.s);
  const Slabs& slabs = by_columns ? columns_ : rows_;
  const double cu = by_columns ? q.cx : q.cy, cw = by_columns ? q.cy : q.cx;
  const double hu = by_columns ? q.c : q.s, hw = by_columns ? q.s : q.c;
  const double step = hu > 0 ? 1.0 : -1.0;
  const double abs_hu = std::fabs(hu), abs_hw = std::fabs(hw);  // abs_hu ≥ 1/√2
  const double inv_hu = 1.0 / abs_hu, t = abs_hw * inv_hu;      // t ≤ 1
  const double k = beam_.sin_beta / beam_.one_minus_sin_beta;
  const double r1 = radius_ / beam_.one_minus_sin_beta;  // h(a) = r1 + k·|a|
  // Along-bounds of region points whose u-offset from the camera, measured in the direction of
  // travel, is e: |l| ≤ h(a) gives a ∈ [(e − h·t')/|hu|, (e + h·t')/|hu|], t' = |hw|; solved
  // for h(a) at the bound itself (h is linear in |a|; 1 − k·t > 0). Slack covers rounding.
  // Multiplying by the rounded reciprocals errs by a few ulp, far inside the slack.
  const double inv_minus = 1 / (1 - k * t), inv_plus = 1 / (1 + k * t);
  auto far_along = [&](double e) {
    const double num = e * inv_hu + r1 * t;  // the root of each branch of |a|; take the larger
    return std::max(num * inv_minus, num * inv_plus) * (1 + 1e-9) + 1e-9;
  };
  // A candidate that passed the prefilter. A disc farther than both pixels' current discs
  // cannot change either (a tie might, by index, so ties go on to the exact test).
  auto consider = [&](int j, double along, double lateral) {
    if (right.index >= 0 && left.index >= 0) {
      const double d = std::sqrt(along * along + lateral * lateral);
      if (d > right.distance && d > left.distance) return;
    }
    ++counters.sensor_exact_tests;
    draw_disc_fast(right, left, beam_, along, lateral, radius_, j, q.groups[j]);
  };
#if defined(__SSE2__)
  const __m128d v_cx = _mm_set1_pd(q.cx), v_cy = _mm_set1_pd(q.cy);
  const __m128d v_c = _mm_set1_pd(q.c), v_s = _mm_set1_pd(q.s);
  const __m128d v_r = _mm_set1_pd(radius_), v_minus_r = _mm_set1_pd(-radius_);
  const __m128d v_omsb = _mm_set1_pd(beam_.one_minus_sin_beta);
  const __m128d v_sb = _mm_set1_pd(beam_.sin_beta);
  const __m128d v_abs = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
#endif
  // Discs just behind the camera (along > −r) can lie in the slab before the camera's.
  const double behind = radius_ + r1 + k * radius_;
  int slab =
      std::clamp(static_cast<int>((cu - step * behind) * slabs.inv_width), 0, slabs.count - 1);
  for (; slab >= 0 && slab < slabs.count; slab += static_cast<int>(step)) {
    const double u0 = slab * slabs.width, u1 = u0 + slabs.width;
    // Offsets of the slab's near and far faces from the camera, along the direction of travel.
    const double e_near = step > 0 ? u0 - cu : cu - u1, e_far = step > 0 ? u1 - cu : cu - u0;
    const double a_hi = far_along(e_far);
    if (a_hi < -radius_) continue;  // the whole slab lies behind the region
    const double h = r1 + k * std::max(std::fabs(a_hi), radius_);  // h(a) for every a here
    const double a_lo = std::max(-radius_, (e_near - h * abs_hw) * inv_hu * (1 + 1e-9) - 1e-9);
    if (right.index >= 0 && left.index >= 0 && right.distance < a_lo && left.distance < a_lo)
      break;  // every unseen candidate is at least a_lo away: none can be nearer
    const double wa = cw + a_lo * hw, wb = cw + a_hi * hw, spread = h * abs_hu * (1 + 1e-9) + 1e-9;
    const double w_lo = std::min(wa, wb) - spread, w_hi = std::max(wa, wb) + spread;
    // The robots of the cells that hold [w_lo, w_hi]: one contiguous run (a superset; the
    // prefilter below rejects the rest).
    const double last_cell = slabs.cells - 1;
    const int c_lo = static_cast<int>(std::clamp(w_lo * slabs.inv_cell, 0.0, last_cell));
    const int c_hi = static_cast<int>(std::clamp(w_hi * slabs.inv_cell, 0.0, last_cell));
    const uint32_t* cell_start = slabs.start.data() + static_cast<size_t>(slab) * slabs.cells;
    const uint32_t end = cell_start[c_hi + 1];
    uint32_t m = cell_start[c_lo];
#if defined(__SSE2__)
    // Two candidates per instruction through the camera transform and the prefilter (the same
    // element-wise arithmetic as to_camera and may_be_drawn); only those that pass go on.
    for (; m < end; m += 2) {
      const __m128d wx = _mm_sub_pd(_mm_loadu_pd(&slabs.x[m]), v_cx);
      const __m128d wy = _mm_sub_pd(_mm_loadu_pd(&slabs.y[m]), v_cy);
      const __m128d along = _mm_add_pd(_mm_mul_pd(wx, v_c), _mm_mul_pd(wy, v_s));
      const __m128d lateral = _mm_sub_pd(_mm_mul_pd(wy, v_c), _mm_mul_pd(wx, v_s));
      const __m128d ahead = _mm_cmpgt_pd(along, v_minus_r);
      const __m128d inside =
          _mm_cmplt_pd(_mm_mul_pd(_mm_and_pd(lateral, v_abs), v_omsb),
                       _mm_add_pd(v_r, _mm_mul_pd(_mm_and_pd(along, v_abs), v_sb)));
      int pass = _mm_movemask_pd(_mm_and_pd(ahead, inside)) & (m + 1 < end ? 3 : 1);
      if (!pass) continue;
      alignas(16) double a[2], l[2];
      _mm_store_pd(a, along);
      _mm_store_pd(l, lateral);
      for (; pass; pass &= pass - 1) {
        const int lane = pass & 1 ? 0 : 1;
        const int j = static_cast<int>(slabs.robot[m + lane]);
        if (j == q.robot) continue;
        consider(j, a[lane], l[lane]);
      }
    }
#endif
    for (; m < end; ++m) {
      const int j = static_cast<int>(slabs.robot[m]);
      if (j == q.robot) continue;
      const CameraFrame f = to_camera(q.x[j], q.y[j], q.cx, q.cy, q.c, q.s);
      if (!may_be_drawn(beam_, f, radius_)) continue;
      consider(j, f.along, f.lateral);
    }
  }
  return classify(right, left, q.group);
}

void Sensor::sense(std::span<const double> x, std::span<const double> y, std::span<const double> hc,
                   std::span<const double> hs, std::span<const int8_t> group,
                   std::span<const Disc> bollards, bool fast, std::span<int8_t> reading,
                   Counters& counters) {
  if (fast) {
    columns_.bin(x, y);
    rows_.bin(y, x);
    columns_.copy_positions(x, y);
    rows_.copy_positions(x, y);
  }
  for (int i = 0; i < n_; ++i) {
    const double c = hc[i], s = hs[i];
    // The camera sits on the front edge of the body.
    const Query q{i, group[i], x[i] + radius_ * c, y[i] + radius_ * s, c, s, x, y, group};
    reading[i] = static_cast<int8_t>(fast ? sense_one_slabs(q, bollards, counters)
                                          : sense_one_all(q, bollards, counters));
  }
}

}  // namespace swarmgrid::sim
