// The line-of-sight sensor (docs/design.md, "Sensor"): camera 3.7 cm ahead of the centre; pixels 29
// and 30 look along φ = ∓Δ/2 (Δ = 60°/59); a disc at distance d and bearing φ spans [φ − atan(R/d),
// φ + atan(R/d)] and is drawn on pixel p when the span meets the open interval (φ_p − fΔ, φ_p +
// fΔ), f the footprint (1 by default). Each pixel keeps the nearest disc. I = 1 if either pixel
// holds the own group, else 2 if both hold a disc, else 0.
//
// So with f = 1: pixel 29 covers (−3Δ/2, Δ/2) and pixel 30 covers (−Δ/2, 3Δ/2). For a disc left
// of the heading (lateral l > 0) the lower edge e(l) = atan2(l, a) − atan(R/hypot(a, l)) (a its
// distance along the heading from the camera) grows with l, so the disc is on pixel 30 iff
// e < 3Δ/2 and also on pixel 29 iff e < Δ/2. The critical offsets solve e(l) = 3Δ/2 and
// e(l) = Δ/2 (found here by bisection with libm); e.g. at a = 50 cm, R = 3.7 they are
// l = 5.023 cm and 4.134 cm. Offsets 1e-6 cm either side change the edge by ~2e-8 rad, far more
// than the 1e-15 rad rounding of any implementation of the rule, and far less than the 2e-4 rad
// asin-vs-atan difference or a camera placed at the centre.

#include "sim/sensor.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/epuck.h"
#include "sim/world.h"
#include "world_fixtures.h"

namespace {

namespace sim = swarmgrid::sim;
using simtest::kPi;
using simtest::kR;

constexpr double kDelta = sim::epuck::kPixelPitch;
constexpr double kEps = 1e-6;  // cm either side of a critical offset

double lower_edge(double a, double l, double radius) {
  return std::atan2(l, a) - std::atan(radius / std::hypot(a, l));
}

// The lateral offset l ≥ 0 at which a disc at along-distance a has its lower edge at `edge`.
double lateral_for_edge(double a, double radius, double edge) {
  double lo = 0, hi = 10 * a + 10 * radius;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (lower_edge(a, mid, radius) < edge ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The edge values of the default rule.
const double kEdge29 = kDelta / 2;    // left disc reaches pixel 29 below this
const double kEdge30 = 1.5 * kDelta;  // left disc reaches pixel 30 below this
const double kEdgeMid = kDelta;       // on pixel 30 only, with margin both ways

// A hand-built scene: robot 0 (group 0) looks along θ from `eye`; others are placed by their
// position in robot 0's camera frame (along, lateral), or parked behind it out of view.
struct Scene {
  int groups = 2, n = 2;
  double arena = 200;
  double footprint = 1.0;
  bool bollards = false;
  double bollard_radius = kR;
  sim::Pose eye{20, 100, 0.0};
  std::vector<sim::Pose> poses;  // filled by put/park; index = robot

  explicit Scene(int g = 2, int per = 2) : groups(g), n(per), poses(g * per) {
    for (int i = 0; i < g * per; ++i) park(i);
    poses[0] = eye;
  }
  void look(sim::Pose p) { eye = p, poses[0] = p; }
  // Parked robots sit at x = 8 cm, y = 10, 20, ...: behind any camera used here.
  void park(int i) { poses[i] = {8.0, 10.0 + 10.0 * i, 0.0}; }
  // Robot i's centre at (along, lateral) in robot 0's camera frame.
  void put(int i, double along, double lateral) {
    const double c = std::cos(eye.theta), s = std::sin(eye.theta);
    const double cx = eye.x + kR * c, cy = eye.y + kR * s;
    poses[i] = {cx + along * c - lateral * s, cy + along * s + lateral * c, 0.0};
  }
  sim::Scenario scenario() const {
    sim::Scenario s = simtest::quiet_scenario(groups, n, arena);
    s.footprint = footprint;
    s.bollards = bollards;
    s.bollard_radius = bollard_radius;
    return s;
  }
  int read(sim::Engine e, int who = 0) const {
    sim::World w(scenario(), 1, poses, e);
    w.sense();
    return w.readings()[who];
  }
};

class Sensor : public ::testing::TestWithParam<sim::Engine> {};

// Robots 0, 1: group 0 (own); robots 2, 3: group 1 (other).
TEST_P(Sensor, OwnGroupAheadReadsOne) {
  for (double a : {5.0, 30.0, 150.0}) {
    Scene s;
    s.put(1, a, 0.0);
    EXPECT_EQ(s.read(GetParam()), 1) << "own disc " << a << " cm ahead";
  }
}

TEST_P(Sensor, OtherGroupAheadReadsTwo) {
  for (double a : {5.0, 30.0, 150.0}) {
    Scene s;
    s.put(2, a, 0.0);
    EXPECT_EQ(s.read(GetParam()), 2) << "other disc " << a << " cm ahead";
  }
}

TEST_P(Sensor, NothingButWallsReadsZero) {
  Scene s;
  EXPECT_EQ(s.read(GetParam()), 0);
  // Discs behind the camera or well to the side are not seen either.
  s.put(1, -20, 0.0);
  s.put(2, 20, 30.0);
  s.put(3, 20, -30.0);
  EXPECT_EQ(s.read(GetParam()), 0);
}

TEST_P(Sensor, RangeIsUnlimited) {
  Scene s;
  s.arena = 450;
  s.look({10, 225, 0.0});
  s.put(2, 440 - 13.7, 0.0);  // centre at x = 440: 426.3 cm from the camera
  EXPECT_EQ(s.read(GetParam()), 2);
}

// Just meets / just misses the outer edge of pixel 30 (own disc left) or pixel 29 (right).
TEST_P(Sensor, SpanJustMeetsOrMissesTheFootprint) {
  for (double a : {12.0, 50.0, 150.0}) {
    const double l30 = lateral_for_edge(a, kR, kEdge30);
    for (double side : {1.0, -1.0}) {
      Scene in, out;
      in.put(1, a, side * (l30 - kEps));
      out.put(1, a, side * (l30 + kEps));
      EXPECT_EQ(in.read(GetParam()), 1) << "a=" << a << " l=" << side * (l30 - kEps);
      EXPECT_EQ(out.read(GetParam()), 0) << "a=" << a << " l=" << side * (l30 + kEps);
    }
    // The inner edge: an other-group disc is on both pixels (→ 2) iff its edge passes Δ/2.
    const double l29 = lateral_for_edge(a, kR, kEdge29);
    Scene both, one;
    both.put(2, a, l29 - kEps);
    one.put(2, a, l29 + kEps);
    EXPECT_EQ(both.read(GetParam()), 2) << "a=" << a;
    EXPECT_EQ(one.read(GetParam()), 0) << "a=" << a;
  }
}

// The same critical cases with the robot turned (the camera frame rotates with the heading).
TEST_P(Sensor, CriticalOffsetsHoldAtAnyHeading) {
  for (double th : {2.0, -1.0, kPi}) {
    const double a = 40, l30 = lateral_for_edge(a, kR, kEdge30);
    Scene in, out;
    in.look({100, 100, th});
    out.look({100, 100, th});
    in.put(1, a, l30 - kEps);
    out.put(1, a, l30 + kEps);
    EXPECT_EQ(in.read(GetParam()), 1) << "theta=" << th;
    EXPECT_EQ(out.read(GetParam()), 0) << "theta=" << th;
  }
}

TEST_P(Sensor, NearerOtherOccludesOwnOnBothPixels) {
  Scene s;
  s.put(2, 20, 0.0);  // other, nearer, on both pixels
  s.put(1, 60, 0.0);  // own, behind it
  EXPECT_EQ(s.read(GetParam()), 2);
  Scene r;  // reversed: the own disc nearer
  r.put(1, 20, 0.0);
  r.put(2, 60, 0.0);
  EXPECT_EQ(r.read(GetParam()), 1);
}

TEST_P(Sensor, OwnOnOnePixelOtherOnTheOtherReadsOne) {
  const double l = lateral_for_edge(50, kR, kEdgeMid);  // on one pixel only, 4.6 cm off axis
  Scene s;
  s.put(1, 50, l);   // own on pixel 30 (left)
  s.put(2, 50, -l);  // other on pixel 29 (right)
  EXPECT_EQ(s.read(GetParam()), 1);
  Scene t;
  t.put(1, 50, -l);  // and mirrored
  t.put(2, 50, l);
  EXPECT_EQ(t.read(GetParam()), 1);
}

TEST_P(Sensor, OtherOnOnePixelNothingOnTheOtherReadsZero) {
  const double l = lateral_for_edge(50, kR, kEdgeMid);
  for (double side : {1.0, -1.0}) {
    Scene s;
    s.put(2, 50, side * l);
    EXPECT_EQ(s.read(GetParam()), 0);
  }
  // Two different other-group discs, one on each pixel: both pixels hold a disc → 2.
  Scene t;
  t.put(2, 50, l);
  t.put(3, 50, -l);
  EXPECT_EQ(t.read(GetParam()), 2);
}

// Occlusion is per pixel: a nearer other disc on pixel 29 only leaves the own disc on pixel 30.
TEST_P(Sensor, OcclusionIsPerPixel) {
  Scene s;
  s.put(2, 20, -lateral_for_edge(20, kR, kEdgeMid));  // other, near, pixel 29 only
  s.put(1, 60, 0.0);                                  // own, far, both pixels
  EXPECT_EQ(s.read(GetParam()), 1);
  Scene t;
  t.put(1, 60, lateral_for_edge(60, kR, kEdgeMid));  // own, far, pixel 30 only
  t.put(2, 20, 0.0);                                 // other, near, both pixels: hides it
  EXPECT_EQ(t.read(GetParam()), 2);
}

// Equal centre distances keep the lower index. Robot 2 (group 1) senses: robot 1 (group 0) at
// lateral +0.5 and robot 3 (group 1) at −0.5, both on both pixels at the same distance: robot 1
// (lower index, the other group) wins both pixels → 2. Seen by robot 0 (group 0) the same two
// discs put robot 1 (own) first → 1.
TEST_P(Sensor, EqualDistancesKeepTheLowerIndex) {
  Scene s;
  s.look({20, 100, 0.0});
  s.poses[2] = s.eye;
  s.park(0);
  s.put(1, 50, 0.5);
  s.put(3, 50, -0.5);
  EXPECT_EQ(s.read(GetParam(), 2), 2);
  Scene t;
  t.put(1, 50, 0.5);
  t.put(2, 50, -0.5);
  EXPECT_EQ(t.read(GetParam()), 1);
}

// A disc whose centre coincides with the camera is skipped (it would cover every pixel).
TEST_P(Sensor, DiscAtTheCameraIsSkipped) {
  Scene s;
  s.poses[1] = {s.eye.x + kR, s.eye.y, 0.0};  // own robot centred exactly on the camera
  s.put(2, 40, 0.0);
  EXPECT_EQ(s.read(GetParam()), 2);
}

// Bollards (3 groups, W = 200, circle radius 80 about (100, 100)): bollard 0 at (180, 100),
// bollard 1 at (60, 169.282). Own bollard → 1, another group's → 2.
TEST_P(Sensor, Bollards) {
  const double b1y = 100 + 80 * std::sqrt(3.0) / 2;
  Scene own(3, 1);
  own.bollards = true;
  own.look({150, 100, 0.0});  // camera at 153.7: bollard 0 (own) 26.3 cm ahead
  EXPECT_EQ(own.read(GetParam()), 1);

  Scene other(3, 1);
  other.bollards = true;
  other.look({100, b1y, kPi});  // camera at 96.3: bollard 1 (group 1) 36.3 cm ahead
  EXPECT_EQ(other.read(GetParam()), 2);

  Scene hidden(3, 1);  // a group-1 robot between robot 0 and its own bollard hides it
  hidden.bollards = true;
  hidden.look({150, 100, 0.0});
  hidden.put(1, 12, 0.0);
  EXPECT_EQ(hidden.read(GetParam()), 2);

  Scene none(3, 1);  // no bollards: the same pose sees the wall
  none.look({150, 100, 0.0});
  EXPECT_EQ(none.read(GetParam()), 0);
}

// The bollard's own radius sets its span: with radius 10 a bollard is seen at lateral offsets
// where a 3.7 cm disc would not be.
TEST_P(Sensor, BollardRadiusSetsItsSpan) {
  const double a = 180 - 143.7;  // robot at x = 140, camera at 143.7: 36.3 cm to bollard 0
  const double l10 = lateral_for_edge(a, 10.0, kEdge30);
  const double l37 = lateral_for_edge(a, kR, kEdge30);
  ASSERT_GT(l10 - l37, 1.0);  // 4.6 vs 10.6 cm: the cases below tell the radii apart
  for (double l : {l10 - kEps, l10 + kEps}) {
    Scene s(3, 1);
    s.bollards = true;
    s.bollard_radius = 10;
    s.look({140, 100 - l, 0.0});  // bollard 0 at lateral +l from the camera
    EXPECT_EQ(s.read(GetParam()), l < l10 ? 1 : 0) << "l=" << l;
  }
}

// Footprint 0: one ideal ray along the heading, so a disc is seen only when its span covers φ = 0.
// Footprint 2: each pixel covers (φ_p − 2Δ, φ_p + 2Δ), i.e. out to 5Δ/2.
TEST_P(Sensor, FootprintParameter) {
  const double a = 50;
  const double l_miss = lateral_for_edge(a, kR, 1e-4);  // lower edge just right of the ray
  const double l_hit = lateral_for_edge(a, kR, -1e-4);  // span just covers the ray
  Scene ray_miss, ray_hit, ray_other, wide_miss;
  ray_miss.footprint = ray_hit.footprint = ray_other.footprint = 0.0;
  ray_miss.put(1, a, l_miss);
  ray_hit.put(1, a, l_hit);
  ray_other.put(2, a, 0.0);
  EXPECT_EQ(ray_miss.read(GetParam()), 0);
  EXPECT_EQ(ray_hit.read(GetParam()), 1);
  EXPECT_EQ(ray_other.read(GetParam()), 2);
  wide_miss.put(1, a, l_miss);  // the default footprint does see it
  EXPECT_EQ(wide_miss.read(GetParam()), 1);

  const double l25 = lateral_for_edge(a, kR, 2.5 * kDelta);
  Scene wide_in, wide_out, narrow;
  wide_in.footprint = wide_out.footprint = 2.0;
  wide_in.put(1, a, l25 - kEps);
  wide_out.put(1, a, l25 + kEps);
  narrow.put(1, a, l25 - kEps);
  EXPECT_EQ(wide_in.read(GetParam()), 1);
  EXPECT_EQ(wide_out.read(GetParam()), 0);
  EXPECT_EQ(narrow.read(GetParam()), 0);
}

INSTANTIATE_TEST_SUITE_P(Engines, Sensor, ::testing::Values(sim::Engine::fast, sim::Engine::oracle),
                         simtest::engine_name);

// ---- draw_disc and classify directly --------------------------------------------------------

TEST(DrawDisc, KeepsTheNearestAndTheLowerIndexOnTies) {
  const sim::Beam beam(1.0);
  sim::PixelHit right, left;
  EXPECT_EQ(right.index, -1);
  sim::draw_disc(right, left, beam, 30, 0, kR, 5, 1);
  EXPECT_EQ(right.index, 5);
  EXPECT_EQ(left.index, 5);
  EXPECT_EQ(right.group, 1);
  EXPECT_DOUBLE_EQ(right.distance, 30.0);
  sim::draw_disc(right, left, beam, 40, 0, kR, 2, 0);  // farther: ignored
  EXPECT_EQ(right.index, 5);
  EXPECT_EQ(left.index, 5);
  sim::draw_disc(right, left, beam, 20, 0, kR, 9, 0);  // nearer: replaces
  EXPECT_EQ(right.index, 9);
  EXPECT_EQ(left.group, 0);
  EXPECT_DOUBLE_EQ(left.distance, 20.0);
  sim::draw_disc(right, left, beam, 20, 0, kR, 11, 2);  // tie, higher index: ignored
  EXPECT_EQ(right.index, 9);
  sim::draw_disc(right, left, beam, 20, 0, kR, 3, 2);  // tie, lower index: replaces
  EXPECT_EQ(right.index, 3);
  EXPECT_EQ(left.index, 3);
  // Distance is the centre distance from the camera.
  sim::PixelHit r2, l2;
  sim::draw_disc(r2, l2, beam, 12, 0.5, kR, 1, 0);
  EXPECT_NEAR(r2.distance, std::hypot(12.0, 0.5), 1e-12);
}

TEST(DrawDisc, PositiveLateralIsLeftPixel30) {
  const sim::Beam beam(1.0);
  const double l = lateral_for_edge(50, kR, kEdgeMid);
  sim::PixelHit right, left;
  sim::draw_disc(right, left, beam, 50, l, kR, 4, 0);  // left of the heading
  EXPECT_EQ(left.index, 4);
  EXPECT_EQ(right.index, -1);
  sim::PixelHit right2, left2;
  sim::draw_disc(right2, left2, beam, 50, -l, kR, 4, 0);  // right of the heading
  EXPECT_EQ(right2.index, 4);
  EXPECT_EQ(left2.index, -1);
  // Critical edges directly.
  const double l30 = lateral_for_edge(50, kR, kEdge30), l29 = lateral_for_edge(50, kR, kEdge29);
  sim::PixelHit r3, l3, r4, l4, r5, l5;
  sim::draw_disc(r3, l3, beam, 50, l30 + kEps, kR, 1, 0);
  EXPECT_EQ(l3.index, -1);
  sim::draw_disc(r4, l4, beam, 50, l29 - kEps, kR, 1, 0);
  EXPECT_EQ(l4.index, 1);
  EXPECT_EQ(r4.index, 1);
  sim::draw_disc(r5, l5, beam, 50, l29 + kEps, kR, 1, 0);
  EXPECT_EQ(l5.index, 1);
  EXPECT_EQ(r5.index, -1);
  // Behind the camera: nothing.
  sim::PixelHit r6, l6;
  sim::draw_disc(r6, l6, beam, -30, 0, kR, 1, 0);
  EXPECT_EQ(r6.index, -1);
  EXPECT_EQ(l6.index, -1);
}

TEST(Classify, TheThreeReadings) {
  const sim::PixelHit none;
  const sim::PixelHit own{10, 1, 0}, other{12, 2, 1}, other2{15, 3, 2};
  EXPECT_EQ(sim::classify(none, none, 0), 0);
  EXPECT_EQ(sim::classify(own, none, 0), 1);
  EXPECT_EQ(sim::classify(none, own, 0), 1);
  EXPECT_EQ(sim::classify(own, other, 0), 1);
  EXPECT_EQ(sim::classify(other, own, 0), 1);
  EXPECT_EQ(sim::classify(other, other, 0), 2);
  EXPECT_EQ(sim::classify(other, other2, 0), 2);
  EXPECT_EQ(sim::classify(other, none, 0), 0);
  EXPECT_EQ(sim::classify(none, other, 0), 0);
  EXPECT_EQ(sim::classify(other, none, 1), 1);  // group 1's own
}

// The angular prefilter is conservative: any disc draw_disc puts on a pixel has its centre within
// R + d·sin β of the heading line (d its distance); and it is a real filter (β ≈ 1.5Δ, small).
TEST(Beam, PrefilterIsConservative) {
  for (double fp : {0.0, 1.0, 2.0}) {
    const sim::Beam beam(fp);
    EXPECT_LT(beam.sin_beta, 0.1);
    swarmgrid::sim::Rng rng(21, swarmgrid::sim::Stream::placement);
    int drawn = 0;
    for (int k = 0; k < 200000; ++k) {
      const double a = rng.uniform(0.01, 300), l = rng.uniform(-30, 30);
      const double R = rng.uniform() < 0.5 ? kR : 10.0;
      sim::PixelHit r, lh;
      sim::draw_disc(r, lh, beam, a, l, R, 1, 0);
      if (r.index >= 0 || lh.index >= 0) {
        ++drawn;
        ASSERT_LE(std::fabs(l), R + std::hypot(a, l) * beam.sin_beta + 1e-9)
            << "fp=" << fp << " a=" << a << " l=" << l << " R=" << R;
      }
    }
    EXPECT_GT(drawn, 1000);
  }
}

// draw_disc_fast leaves the same hits as draw_disc, bit for bit: on random discs, and on discs
// whose span ends within 1e-16 .. 1e-9 rad of a pixel edge (either side), about half of them
// inside the band where its tangent test hands over to draw_disc; starting from empty pixels and
// from pixels already holding discs. (A tangent of an edge off by 1e-3 fails here.)
TEST(DrawDiscFast, SameHitsAsDrawDisc) {
  swarmgrid::sim::Rng rng(33, swarmgrid::sim::Stream::placement);
  long cases = 0, drawn = 0;
  auto check = [&](const sim::Beam& beam, double a, double l, double R) {
    const sim::PixelHit starts[3] = {{}, {rng.uniform(0.1, 400), 7, 1}, {a * 1.5, 2, 0}};
    for (const sim::PixelHit& start_right : starts) {
      for (const sim::PixelHit& start_left : starts) {
        sim::PixelHit r1 = start_right, l1 = start_left, r2 = start_right, l2 = start_left;
        sim::draw_disc(r1, l1, beam, a, l, R, 5, 2);
        sim::draw_disc_fast(r2, l2, beam, a, l, R, 5, 2);
        ++cases;
        drawn += r1.index == 5 || l1.index == 5;
        auto bits = [](double v) { return std::bit_cast<uint64_t>(v); };
        ASSERT_TRUE(r1.index == r2.index && r1.group == r2.group &&
                    bits(r1.distance) == bits(r2.distance) && l1.index == l2.index &&
                    l1.group == l2.group && bits(l1.distance) == bits(l2.distance))
            << std::hexfloat << "a=" << a << " l=" << l << " R=" << R << " fp=" << beam.footprint;
      }
    }
  };
  for (double fp : {0.0, 0.5, 1.0, 2.0, 10.0}) {
    const sim::Beam beam(fp);
    for (int k = 0; k < 20000; ++k) {
      const double a = rng.uniform(-10, 400), l = rng.uniform(-40, 40);
      check(beam, a, l, rng.uniform() < 0.8 ? kR : rng.uniform(0.5, 20));
    }
    // Spans ending next to an edge E: φ − atan(R/d) = E (low end) or φ + atan(R/d) = E.
    for (int k = 0; k < 20000; ++k) {
      const double E = beam.edge[k % 4], d = rng.uniform(2 * kR, 400), R = kR;
      const double half = std::atan(R / d), phi = k % 8 < 4 ? E + half : E - half;
      const double nudge = std::pow(10.0, rng.uniform(-16, -9)) * (rng.uniform() < 0.5 ? -1 : 1);
      check(beam, d * std::cos(phi + nudge), d * std::sin(phi + nudge), R);
    }
  }
  std::printf("[measured] draw_disc_fast: %ld cases, %ld drawn\n", cases, drawn);
  EXPECT_GT(drawn, cases / 20);
}

}  // namespace
