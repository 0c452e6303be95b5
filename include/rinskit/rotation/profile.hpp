#pragma once
/// @file
/// Trapezoidal rate profile of one rotation: accelerate at a, cruise at w, decelerate at a.
/// If the angle is too small to reach w, the profile is triangular with peak √(|Δ|·a).

namespace rinskit::rotation {

/// Rate profile of a rotation by a signed angle.
struct TrapezoidProfile {
  double angle = 0.0;         ///< signed total angle [rad]
  double peak_rate = 0.0;     ///< reached rate magnitude [rad/s]
  double acceleration = 0.0;  ///< magnitude [rad/s²]
  double t_accel = 0.0;       ///< duration of each ramp [s]
  double t_cruise = 0.0;      ///< duration at peak rate [s]
  double duration() const { return 2.0 * t_accel + t_cruise; }
};

/// Profile for angle at cruise rate `rate` and acceleration `accel` (both > 0).
/// @throws std::invalid_argument unless the angle is finite and both are positive and finite.
TrapezoidProfile make_profile(double angle, double rate, double accel);

/// Angle, rate and acceleration reached τ seconds into the rotation (clamped to [0, duration]).
struct ProfileSample {
  double angle = 0.0;
  double rate = 0.0;
  double acceleration = 0.0;
};
ProfileSample sample(const TrapezoidProfile& p, double tau);

}  // namespace rinskit::rotation
