#pragma once

// Physical constants of the e-puck as modelled by Enki, which the paper used
// (docs/design.md, "The simulation model").
// Units: centimetres, seconds, radians.
namespace swarmgrid::sim::epuck {

inline constexpr double kRadius = 3.7;           // body radius r0
inline constexpr double kMassGrams = 152.0;      // equal for all robots: only bollards differ
inline constexpr double kWheelSeparation = 5.1;  // distance between the wheels
inline constexpr double kMaxWheelSpeed = 12.8;   // cm/s, the value normalised commands scale to
inline constexpr double kControlPeriod = 0.1;    // s
inline constexpr double kControlStepsPerSecond = 10.0;  // 1 / kControlPeriod, exactly
inline constexpr int kPhysicsSubsteps = 10;             // physics at 100 Hz
inline constexpr double kPhysicsDt = kControlPeriod / kPhysicsSubsteps;

// Camera: 60 pixels over a 60 degree field of view; the sensor reads the two central ones.
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr int kCameraPixels = 60;
inline constexpr double kCameraFov = kPi / 3.0;
inline constexpr double kPixelPitch = kCameraFov / (kCameraPixels - 1);         // Δ = 60°/59
inline constexpr double kPixelRightAngle = -kCameraFov / 2 + 29 * kPixelPitch;  // pixel 29
inline constexpr double kPixelLeftAngle = -kCameraFov / 2 + 30 * kPixelPitch;   // pixel 30

}  // namespace swarmgrid::sim::epuck
