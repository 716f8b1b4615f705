#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "sim/contacts.h"
#include "sim/rng.h"
#include "sim/scenario.h"
#include "sim/sensor.h"
#include "sim/types.h"

namespace swarmgrid::sim {

// A scenario that cannot be built (invalid fields, robots that cannot be placed). The message
// is one sentence a user can act on.
class ScenarioError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

// fast: broad-phase contacts and a grid-walking sensor. oracle: plain all-pairs contacts and a
// sensor that tests every disc. Both give bit-identical trajectories (tests/sim/oracle_test).
enum class Engine { fast, oracle };

struct Pose {
  double x = 0, y = 0, theta = 0;
};

// The simulated world: robots as structure-of-arrays, bollards, RNG streams and the scratch
// buffers of the fast paths, all allocated at construction so that step() never allocates.
class World {
 public:
  // Places the robots from the seed's placement stream, then senses and sets the wheels once
  // (t = 0), so that the first step already moves. Throws ScenarioError.
  World(const Scenario& scenario, uint64_t seed, Engine engine = Engine::fast);
  // Starts from the given poses instead of random placement (tests, hand-built cases).
  World(const Scenario& scenario, uint64_t seed, std::span<const Pose> poses,
        Engine engine = Engine::fast);

  // One control period: 10 physics sub-steps, then every robot senses, then every controller
  // sets its wheels (with fresh motor noise).
  void step();

  // The parts of step(), exposed for tests.
  void physics_substep();
  void sense();
  void control();
  // Sets a robot's wheel speeds in cm/s directly (noise and controller bypassed).
  void set_wheels(int i, double left, double right);

  const Scenario& scenario() const { return scenario_; }
  uint64_t seed() const { return seed_; }
  int64_t step_index() const { return step_; }
  // step / 10 rather than step · 0.1, which is exact for every whole number of seconds.
  double time() const { return static_cast<double>(step_) / epuck::kControlStepsPerSecond; }
  int robots() const { return static_cast<int>(x_.size()); }
  int group_of(int i) const { return group_[i]; }
  std::span<const double> x() const { return x_; }
  std::span<const double> y() const { return y_; }
  // Heading as a unit vector: ω is constant over a period, so the heading is advanced by a
  // rotation computed once per period instead of a sin/cos per sub-step.
  std::span<const double> heading_cos() const { return hc_; }
  std::span<const double> heading_sin() const { return hs_; }
  double heading(int i) const;  // radians in (-π, π]
  std::span<const int8_t> readings() const { return reading_; }
  std::span<const double> wheel_left() const { return vl_; }
  std::span<const double> wheel_right() const { return vr_; }
  const std::vector<Disc>& bollards() const { return bollards_; }
  const Counters& counters() const { return counters_; }

 private:
  void init_bollards();
  void place_robots();
  void start();
  void begin_period();  // per-robot v·dt and half-step rotation for this period's wheels

  Scenario scenario_;
  uint64_t seed_;
  Engine engine_;
  int64_t step_ = 0;
  Rng noise_rng_;

  std::vector<double> x_, y_, hc_, hs_;      // positions and heading unit vectors
  std::vector<double> vl_, vr_;              // wheel speeds, cm/s, held for the period
  std::vector<double> vdt_, rot_c_, rot_s_;  // per period: v·dt and rotation by ω·dt/2
  std::vector<int8_t> group_, reading_;
  std::vector<Disc> bollards_;

  ContactSolver contacts_;
  Sensor sensor_;
  Counters counters_;
};

}  // namespace swarmgrid::sim
