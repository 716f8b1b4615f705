#include "sim/sensor.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/epuck.h"
#include "sim/trig.h"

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

void Slabs::init(int robots, double arena, double target_width) {
  count = std::max(1, std::min(4096, static_cast<int>(arena / target_width)));
  width = arena / count;
  inv_width = 1.0 / width;
  start.assign(static_cast<size_t>(count) + 1, 0);
  robot.resize(robots);
  std::iota(robot.begin(), robot.end(), 0u);
  key.assign(robots, 0.0);
  slab_of_robot.assign(robots, 0);
}

// Robots move little in a period, so last period's order is nearly right: one insertion sort
// by (slab, key) over the whole array is nearly linear.
void Slabs::bin(std::span<const double> across, std::span<const double> along) {
  const size_t n = robot.size();
  for (size_t i = 0; i < n; ++i)
    slab_of_robot[i] =
        static_cast<uint32_t>(std::clamp(static_cast<int>(across[i] * inv_width), 0, count - 1));
  for (size_t m = 0; m < n; ++m) key[m] = along[robot[m]];
  for (size_t a = 1; a < n; ++a) {
    const uint32_t r = robot[a], slab = slab_of_robot[r];
    const double v = key[a];
    size_t b = a;
    for (; b > 0; --b) {
      const uint32_t prev = slab_of_robot[robot[b - 1]];
      if (prev < slab || (prev == slab && key[b - 1] <= v)) break;
      robot[b] = robot[b - 1];
      key[b] = key[b - 1];
    }
    robot[b] = r;
    key[b] = v;
  }
  std::fill(start.begin(), start.end(), 0u);
  for (size_t i = 0; i < n; ++i) ++start[slab_of_robot[i] + 1];
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
}

void Sensor::init(int robots, double arena, double robot_radius, double footprint) {
  n_ = robots;
  arena_ = arena;
  radius_ = robot_radius;
  beam_ = Beam(footprint);
  columns_.init(robots, arena, 8 * robot_radius);
  rows_.init(robots, arena, 8 * robot_radius);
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
  auto far_along = [&](double e) {
    const double num = e * inv_hu + r1 * t;  // the root of each branch of |a|; take the larger
    return std::max(num / (1 - k * t), num / (1 + k * t)) * (1 + 1e-9) + 1e-9;
  };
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
    const uint32_t end = slabs.start[slab + 1];
    // First robot of the slab with w ≥ w_lo (binary search: slabs can hold whole clusters).
    const double* keys = slabs.key.data();
    const uint32_t first =
        static_cast<uint32_t>(std::lower_bound(keys + slabs.start[slab], keys + end, w_lo) - keys);
    for (uint32_t m = first; m < end && keys[m] <= w_hi; ++m) {
      const int j = static_cast<int>(slabs.robot[m]);
      if (j == q.robot) continue;
      const CameraFrame f = to_camera(q.x[j], q.y[j], q.cx, q.cy, q.c, q.s);
      if (!may_be_drawn(beam_, f, radius_)) continue;
      // A disc farther than both pixels' current discs cannot change either (a tie might, by
      // index, so ties go on to the exact test).
      if (right.index >= 0 && left.index >= 0) {
        const double d = std::sqrt(f.along * f.along + f.lateral * f.lateral);
        if (d > right.distance && d > left.distance) continue;
      }
      ++counters.sensor_exact_tests;
      draw_disc(right, left, beam_, f.along, f.lateral, radius_, j, q.groups[j]);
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
