#include "sim/sensor.h"

#include <algorithm>
#include <cmath>

#include "sim/trig.h"
#include "sim/world.h"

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

void Sensor::init(int robots, double arena, double robot_radius, double footprint) {
  n_ = robots;
  arena_ = arena;
  radius_ = robot_radius;
  beam_ = Beam(footprint);
  // Cells of about four robot diameters: a ray's cone crosses one or two of them sideways.
  cells_ = std::max(1, std::min(2048, static_cast<int>(arena / (8 * robot_radius))));
  cell_size_ = arena / cells_;
  inv_cell_ = 1.0 / cell_size_;
  const size_t cell_count = static_cast<size_t>(cells_) * cells_;
  cell_start_.assign(cell_count + 1, 0);
  cell_robot_.assign(robots, 0);
  robot_cell_.assign(robots, 0);
  stamp_.assign(cell_count, 0);
  query_ = 0;
}

void Sensor::bin(std::span<const double> x, std::span<const double> y) {
  auto cell_of = [&](double v) {
    return std::clamp(static_cast<int>(v * inv_cell_), 0, cells_ - 1);
  };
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
}

int Sensor::sense_one_all(int i, std::span<const double> x, std::span<const double> y, double cx,
                          double cy, double c, double s, int own, std::span<const int8_t> group,
                          std::span<const Disc> bollards, Counters& counters) const {
  PixelHit right, left;
  for (int j = 0; j < n_; ++j) {
    if (j == i) continue;  // the robot never sees itself
    const CameraFrame f = to_camera(x[j], y[j], cx, cy, c, s);
    ++counters.sensor_exact_tests;
    draw_disc(right, left, beam_, f.along, f.lateral, radius_, j, group[j]);
  }
  for (size_t k = 0; k < bollards.size(); ++k) {
    const CameraFrame f = to_camera(bollards[k].x, bollards[k].y, cx, cy, c, s);
    draw_disc(right, left, beam_, f.along, f.lateral, bollards[k].radius, n_ + static_cast<int>(k),
              bollards[k].group);
  }
  return classify(right, left, own);
}

// Walks the grid outward along the heading in segments one cell long. Segment k covers the
// part of the prefilter's region with along in [a0, a1]; its bounding box's cells are tested
// once each (stamps). Every candidate nearer than a1 has then been seen, so the walk stops as
// soon as both pixels hold a disc no farther than a1, or the segment leaves the arena.
int Sensor::sense_one_grid(int i, std::span<const double> x, std::span<const double> y, double cx,
                           double cy, double c, double s, int own, std::span<const int8_t> group,
                           std::span<const Disc> bollards, Counters& counters) {
  PixelHit right, left;
  for (size_t k = 0; k < bollards.size(); ++k) {
    const CameraFrame f = to_camera(bollards[k].x, bollards[k].y, cx, cy, c, s);
    draw_disc(right, left, beam_, f.along, f.lateral, bollards[k].radius, n_ + static_cast<int>(k),
              bollards[k].group);
  }
  if (++query_ == 0) {  // stamps wrapped around: forget them all
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    query_ = 1;
  }
  const double max_reach = arena_ * 1.5 + cell_size_;  // farther than any point of the arena
  for (double a0 = -radius_; a0 < max_reach; a0 += cell_size_) {
    const double a1 = a0 + cell_size_;
    const double half = (radius_ + std::max(std::fabs(a0), std::fabs(a1)) * beam_.sin_beta) /
                        beam_.one_minus_sin_beta;
    // Bounding box of the rectangle along ∈ [a0, a1], |lateral| ≤ half.
    const double ex = std::fabs(s) * half, ey = std::fabs(c) * half;
    const double xa = cx + a0 * c, xb = cx + a1 * c, ya = cy + a0 * s, yb = cy + a1 * s;
    const double lox = std::min(xa, xb) - ex, hix = std::max(xa, xb) + ex;
    const double loy = std::min(ya, yb) - ey, hiy = std::max(ya, yb) + ey;
    if (hix < 0 || lox > arena_ || hiy < 0 || loy > arena_) break;  // left the arena
    const int gx0 = std::max(0, static_cast<int>(std::floor(lox * inv_cell_)));
    const int gx1 = std::min(cells_ - 1, static_cast<int>(std::floor(hix * inv_cell_)));
    const int gy0 = std::max(0, static_cast<int>(std::floor(loy * inv_cell_)));
    const int gy1 = std::min(cells_ - 1, static_cast<int>(std::floor(hiy * inv_cell_)));
    for (int gy = gy0; gy <= gy1; ++gy) {
      for (int gx = gx0; gx <= gx1; ++gx) {
        const size_t cell = static_cast<size_t>(gy) * cells_ + gx;
        if (stamp_[cell] == query_) continue;
        stamp_[cell] = query_;
        for (uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
          const int j = static_cast<int>(cell_robot_[k]);
          if (j == i) continue;
          const CameraFrame f = to_camera(x[j], y[j], cx, cy, c, s);
          if (!may_be_drawn(beam_, f, radius_)) continue;
          ++counters.sensor_exact_tests;
          draw_disc(right, left, beam_, f.along, f.lateral, radius_, j, group[j]);
        }
      }
    }
    if (right.index >= 0 && left.index >= 0 && right.distance <= a1 && left.distance <= a1) break;
  }
  return classify(right, left, own);
}

void Sensor::sense(std::span<const double> x, std::span<const double> y, std::span<const double> hc,
                   std::span<const double> hs, std::span<const int8_t> group,
                   std::span<const Disc> bollards, bool fast, std::span<int8_t> reading,
                   Counters& counters) {
  if (fast) bin(x, y);
  for (int i = 0; i < n_; ++i) {
    const double c = hc[i], s = hs[i];
    const double cx = x[i] + radius_ * c, cy = y[i] + radius_ * s;  // camera on the front edge
    reading[i] = static_cast<int8_t>(
        fast ? sense_one_grid(i, x, y, cx, cy, c, s, group[i], group, bollards, counters)
             : sense_one_all(i, x, y, cx, cy, c, s, group[i], group, bollards, counters));
  }
}

}  // namespace swarmgrid::sim
