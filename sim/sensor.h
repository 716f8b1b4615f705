#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sim/types.h"

namespace swarmgrid::sim {

// The e-puck line-of-sight sensor (docs/design.md, "Sensor"): the camera sits on the front edge of
// the body; the two central pixels (29, right of the heading, and 30, left) each keep the nearest
// disc drawn on them. I = 1 if either holds a disc of the robot's group, else 2 if both hold discs,
// else 0 (walls only).
struct PixelHit {
  double distance = 0;  // centre distance from the camera
  int index = -1;       // robot index, or robots + bollard index; -1: nothing drawn
  int group = -1;
};

// The beam geometry, shared by the fast and the oracle sensor.
struct Beam {
  double footprint = 1.0;  // pixel half-width in units of Δ; 0 = one ideal ray along the heading
  // Conservative prefilter constants: a disc that can be drawn on either pixel has its centre
  // within lateral distance (R + d·sin β) of the heading line, β the outermost pixel edge.
  double sin_beta = 0, one_minus_sin_beta = 1;
  // The pixels' footprint edges as draw_disc computes them (right pixel: [0] < [1], left
  // pixel: [2] < [3]), and their tangents, for draw_disc_fast.
  double edge[4] = {0, 0, 0, 0}, tan_edge[4] = {0, 0, 0, 0};
  explicit Beam(double fp = 1.0);
};

// Tests one disc against both pixels and keeps it where it is nearer than the current hit
// (ties: lower index). `along`/`lateral` are its centre in the camera frame.
void draw_disc(PixelHit& right, PixelHit& left, const Beam& beam, double along, double lateral,
               double radius, int index, int group);
// The same result as draw_disc, mostly without atan: a pixel that the disc could not change is
// skipped, and an edge the disc's span clearly misses or clearly crosses is decided by comparing
// tangents; only a span within 1e-12 rad of an edge is decided by draw_disc itself.
void draw_disc_fast(PixelHit& right, PixelHit& left, const Beam& beam, double along, double lateral,
                    double radius, int index, int group);
int classify(const PixelHit& right, const PixelHit& left, int own_group);

// Robots binned into parallel slabs of the arena (columns across x, or rows across y), each
// slab cut into short cells along the other coordinate. A ray mostly along x crosses the
// columns one after another and meets, in each, only the robots of one short interval of y:
// the robots of a run of consecutive cells, which are stored contiguously.
struct Slabs {
  int count = 0, cells = 0;  // slabs, and cells per slab
  double width = 0, inv_width = 0, cell = 0, inv_cell = 0;
  // Robots of slab k, cell c: [start[k·cells + c], start[k·cells + c + 1]).
  std::vector<uint32_t> start;
  std::vector<uint32_t> robot;  // robot indices, by slab, then by cell, then by index
  std::vector<uint32_t> cell_of_robot;
  std::vector<uint32_t> fill;  // counting-sort cursors
  // Positions in the same order as `robot`, one entry of padding so that two can be loaded
  // at the end of a run.
  std::vector<double> x, y;
  void init(int robots, double arena, double target_width, double target_cell);
  // `across`: the coordinate that picks the slab; `along`: the one that picks the cell.
  void bin(std::span<const double> across, std::span<const double> along);
  void copy_positions(std::span<const double> px, std::span<const double> py);
};

class Sensor {
 public:
  void init(int robots, double arena, double robot_radius, double footprint);
  // Fills reading[i] for every robot. `fast` walks the slabs outward along each ray; otherwise
  // every disc is tested (the oracle).
  void sense(std::span<const double> x, std::span<const double> y, std::span<const double> hc,
             std::span<const double> hs, std::span<const int8_t> group,
             std::span<const Disc> bollards, bool fast, std::span<int8_t> reading,
             Counters& counters);

 private:
  struct Query;
  int sense_one_all(const Query& q, std::span<const Disc> bollards, Counters& counters) const;
  int sense_one_slabs(const Query& q, std::span<const Disc> bollards, Counters& counters) const;

  int n_ = 0;
  double arena_ = 0, radius_ = 0;
  Beam beam_;
  Slabs columns_, rows_;
};

}  // namespace swarmgrid::sim
