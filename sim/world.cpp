#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/trig.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace swarmgrid::sim {
namespace {

constexpr long kMaxPlacementRejections = 1000000;  // per robot, then the scenario is refused

}  // namespace

World::World(const Scenario& scenario, uint64_t seed, Engine engine)
    : scenario_(scenario), seed_(seed), engine_(engine), noise_rng_(seed, Stream::motor_noise) {
  if (const std::string problem = validate(scenario); !problem.empty())
    throw ScenarioError(problem);
  init_bollards();
  place_robots();
  start();
}

World::World(const Scenario& scenario, uint64_t seed, std::span<const Pose> poses, Engine engine)
    : scenario_(scenario), seed_(seed), engine_(engine), noise_rng_(seed, Stream::motor_noise) {
  if (const std::string problem = validate(scenario); !problem.empty())
    throw ScenarioError(problem);
  if (static_cast<int>(poses.size()) != scenario.robots())
    throw ScenarioError("the scenario has " + std::to_string(scenario.robots()) + " robots but " +
                        std::to_string(poses.size()) + " poses were given.");
  init_bollards();
  const int n = scenario.robots();
  x_.resize(n);
  y_.resize(n);
  hc_.resize(n);
  hs_.resize(n);
  for (int i = 0; i < n; ++i) {
    x_[i] = poses[i].x;
    y_[i] = poses[i].y;
    trig::sincos(poses[i].theta, hs_[i], hc_[i]);
  }
  start();
}

void World::init_bollards() {
  bollards_.clear();
  if (!scenario_.bollards) return;
  const double centre = scenario_.arena / 2, ring = scenario_.bollard_circle * scenario_.arena;
  for (int k = 0; k < scenario_.groups; ++k) {
    double s, c;
    trig::sincos(2 * epuck::kPi * k / scenario_.groups, s, c);
    bollards_.push_back({centre + ring * c, centre + ring * s, scenario_.bollard_radius, k});
  }
}

// Rejection sampling: centres uniform in [r, W − r]², at least 2r from every placed robot and
// r + R_b from every bollard; then all headings uniform in [−π, π).
void World::place_robots() {
  const int n = scenario_.robots();
  const double r = epuck::kRadius, lo = r, hi = scenario_.arena - r;
  Rng rng(seed_, Stream::placement);
  x_.resize(n);
  y_.resize(n);
  for (int i = 0; i < n; ++i) {
    long attempts = 0;
    for (;;) {
      if (++attempts > kMaxPlacementRejections)
        throw ScenarioError(
            "cannot place " + std::to_string(n) + " robots in a " +
            std::to_string(static_cast<long>(scenario_.arena)) +
            " cm arena without overlap (robot " + std::to_string(i + 1) +
            " found no free spot in 1000000 tries); use fewer robots or a larger arena.");
      const double px = rng.uniform(lo, hi), py = rng.uniform(lo, hi);
      bool free = true;
      for (int j = 0; j < i && free; ++j) {
        const double dx = px - x_[j], dy = py - y_[j];
        free = dx * dx + dy * dy >= 4 * r * r;
      }
      for (const Disc& b : bollards_) {
        if (!free) break;
        const double dx = px - b.x, dy = py - b.y, reach = r + b.radius;
        free = dx * dx + dy * dy >= reach * reach;
      }
      if (free) {
        x_[i] = px;
        y_[i] = py;
        break;
      }
    }
  }
  hc_.resize(n);
  hs_.resize(n);
  for (int i = 0; i < n; ++i) trig::sincos(rng.uniform(-epuck::kPi, epuck::kPi), hs_[i], hc_[i]);
}

void World::start() {
  const int n = scenario_.robots();
  vl_.assign(n, 0.0);
  vr_.assign(n, 0.0);
  vdt_.assign(n, 0.0);
  rot_c_.assign(n, 1.0);
  rot_s_.assign(n, 0.0);
  reading_.assign(n, 0);
  group_.resize(n);
  for (int i = 0; i < n; ++i) group_[i] = static_cast<int8_t>(i / scenario_.robots_per_group);
  contacts_.init(n, scenario_.arena, epuck::kRadius);
  sensor_.init(n, scenario_.arena, epuck::kRadius, scenario_.footprint);
  step_ = 0;
  // t = 0: sense and set the wheels once, so that the first period already moves.
  sense();
  control();
}

double World::heading(int i) const {
  return trig::atan2(hs_[i], hc_[i]);
}

void World::set_wheels(int i, double left, double right) {
  vl_[i] = left;
  vr_[i] = right;
  begin_period();
}

void World::begin_period() {
  const double dt = epuck::kPhysicsDt;
  for (int i = 0; i < robots(); ++i) {
    vdt_[i] = 0.5 * (vl_[i] + vr_[i]) * dt;
    const double omega = (vr_[i] - vl_[i]) / epuck::kWheelSeparation;
    trig::sincos(0.5 * omega * dt, rot_s_[i], rot_c_[i]);
  }
}

// Differential drive: the centre advances by v·dt along the heading at mid-step (θ + ω·dt/2),
// then the heading turns by ω·dt — here as two rotations by ω·dt/2.
// Two robots per SSE2 instruction: element-wise IEEE operations, so the same bits as one robot
// at a time (the oracle engine runs this loop too; tests/sim/kinematics_test checks it against
// an independent model).
void World::physics_substep() {
  const int n = robots();
  double* x = x_.data();
  double* y = y_.data();
  double* hc = hc_.data();
  double* hs = hs_.data();
  const double* rot_c = rot_c_.data();
  const double* rot_s = rot_s_.data();
  const double* vdt = vdt_.data();
  int i = 0;
#if defined(__SSE2__)
  for (; i + 2 <= n; i += 2) {
    const __m128d rc = _mm_loadu_pd(rot_c + i), rs = _mm_loadu_pd(rot_s + i);
    const __m128d c = _mm_loadu_pd(hc + i), s = _mm_loadu_pd(hs + i), v = _mm_loadu_pd(vdt + i);
    const __m128d mc = _mm_sub_pd(_mm_mul_pd(rc, c), _mm_mul_pd(rs, s));
    const __m128d ms = _mm_add_pd(_mm_mul_pd(rs, c), _mm_mul_pd(rc, s));
    _mm_storeu_pd(x + i, _mm_add_pd(_mm_loadu_pd(x + i), _mm_mul_pd(v, mc)));
    _mm_storeu_pd(y + i, _mm_add_pd(_mm_loadu_pd(y + i), _mm_mul_pd(v, ms)));
    _mm_storeu_pd(hc + i, _mm_sub_pd(_mm_mul_pd(rc, mc), _mm_mul_pd(rs, ms)));
    _mm_storeu_pd(hs + i, _mm_add_pd(_mm_mul_pd(rs, mc), _mm_mul_pd(rc, ms)));
  }
#endif
  for (; i < n; ++i) {
    const double rc = rot_c[i], rs = rot_s[i];
    const double mc = rc * hc[i] - rs * hs[i], ms = rs * hc[i] + rc * hs[i];
    x[i] += vdt[i] * mc;
    y[i] += vdt[i] * ms;
    hc[i] = rc * mc - rs * ms;
    hs[i] = rs * mc + rc * ms;
  }
  contacts_.solve(x_, y_, bollards_, engine_ == Engine::fast, counters_);
}

void World::sense() {
  sensor_.sense(x_, y_, hc_, hs_, group_, bollards_, engine_ == Engine::fast, reading_, counters_);
}

// Motor noise is drawn once per control period per wheel (left, then right, robots in index
// order), multiplies the scaled command, and the result is clamped to the wheels' maximum.
void World::control() {
  const Controller& ctl = scenario_.controller;
  const double noise = scenario_.motor_noise, vmax = epuck::kMaxWheelSpeed;
  for (int i = 0; i < robots(); ++i) {
    const double fl = noise_rng_.uniform(1 - noise, 1 + noise);
    const double fr = noise_rng_.uniform(1 - noise, 1 + noise);
    vl_[i] = std::clamp(ctl.left(reading_[i]) * vmax * fl, -vmax, vmax);
    vr_[i] = std::clamp(ctl.right(reading_[i]) * vmax * fr, -vmax, vmax);
  }
  begin_period();
}

void World::step() {
  for (int k = 0; k < epuck::kPhysicsSubsteps; ++k) physics_substep();
  // Re-normalise the heading once per period so that rounding cannot drift its length.
  for (int i = 0; i < robots(); ++i) {
    const double inv = 1.0 / std::sqrt(hc_[i] * hc_[i] + hs_[i] * hs_[i]);
    hc_[i] *= inv;
    hs_[i] *= inv;
  }
  ++step_;
  sense();
  control();
}

}  // namespace swarmgrid::sim
