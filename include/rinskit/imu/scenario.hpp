#pragma once
/// @file
/// The pure truth motion of a rotating INS on a base fixed to the rotating Earth: the base
/// (turntable body) either static or swaying like a moored ship, the turntable running a
/// scheme repeatedly. A function of time only, with no errors and no noise (as GTSAM's
/// Scenario; imu/simulator.hpp adds the sensor, as its ScenarioRunner does).
/// Frames and angles: math/conventions.hpp. The base's origin is the turntable's rotation
/// centre, which stays at a fixed geodetic position, so v_n = 0 and f^n = −g^n.
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::imu {

/// A sinusoidal oscillation of one attitude angle about its mean: A·sin(2πt/T + φ).
struct Sway {
  double amplitude = 0.0;  ///< A [rad]
  double period = 0.0;     ///< T [s], > 0 when A ≠ 0
  double phase = 0.0;      ///< φ [rad]
  bool active() const { return amplitude != 0.0; }
};

/// The base: position, mean attitude and sway, on the WGS-84 Earth.
struct BaseMotion {
  earth::Geodetic position;  ///< rad, rad, m
  double pitch = 0.0;        ///< mean body pitch θ [rad]
  double roll = 0.0;         ///< mean body roll γ [rad]
  double heading = 0.0;      ///< mean body heading, clockwise from North [rad] (yaw = −heading)
  Sway sway_pitch, sway_roll, sway_heading;  ///< heading(t) = heading + A sin(…), so yaw(t) = −heading(t)
  double earth_rate = earth::kOmegaIe;       ///< Ω [rad/s]; 0 only for tests
  bool is_static() const { return !sway_pitch.active() && !sway_roll.active() && !sway_heading.active(); }
  /// Finite values, |latitude| ≤ 90°, positive sway periods. Returns false and the reason.
  bool is_valid(std::string* why) const;
};

/// Attitude of the base at one instant, from the Euler angles and their analytic derivatives.
struct BaseState {
  Vec3 att = Vec3::Zero();      ///< (pitch, roll, yaw) [rad]
  Mat3 C_n_b = Mat3::Identity();
  Vec3 w_nb_b = Vec3::Zero();   ///< [rad/s]
  Vec3 dw_nb_b = Vec3::Zero();  ///< d/dt w_nb_b [rad/s²]
};

/// C_n_b = Rz(ψ)·Rx(θ)·Ry(γ) and ω_nb^b = (cγ θ̇ − sγ cθ ψ̇, γ̇ + sθ ψ̇, sγ θ̇ + cγ cθ ψ̇),
/// with its time derivative, at time t [s].
BaseState base_state(const BaseMotion& base, double t);

/// The truth at one instant.
struct TruthState {
  double t = 0.0;
  Mat3 C_n_b = Mat3::Identity();
  Mat3 C_b_p = Mat3::Identity();
  Mat3 C_n_p = Mat3::Identity();
  Vec3 att_b = Vec3::Zero();    ///< body (pitch, roll, yaw) [rad]
  Vec3 w_nb_b = Vec3::Zero();   ///< [rad/s]
  Vec3 w_ip_p = Vec3::Zero();   ///< ω_ip^p [rad/s]
  Vec3 dw_ip_p = Vec3::Zero();  ///< d/dt ω_ip^p [rad/s²]
  Vec3 f_ip_p = Vec3::Zero();   ///< specific force at the rotation centre [m/s²]
  Vec3 v_n = Vec3::Zero();      ///< ENU velocity [m/s] (zero: the centre is fixed)
  earth::Geodetic position;
  double inner = 0.0, outer = 0.0;  ///< gimbal angles, accumulated [rad]
  int step = -1;
  rotation::Phase phase = rotation::Phase::kDwelling;
};

/// A base on the Earth with a turntable running a scheme from t = 0, repeated forever.
class RinsScenario {
 public:
  /// @throws rotation::SchemeError if the scheme cannot run; std::invalid_argument if the
  ///         base is invalid.
  RinsScenario(const BaseMotion& base, const rotation::Scheme& scheme);

  /// The truth at t ≥ 0 [s]. Costs a few hundred ns: use it at output epochs, not per sample.
  TruthState at(double t) const;

  const BaseMotion& base() const { return base_; }
  const rotation::TurntableMotion& turntable() const { return turntable_; }
  /// Earth rate in n, (0, Ω cos L, Ω sin L) [rad/s].
  const Vec3& w_ie_n() const { return w_ie_n_; }
  /// Specific force of the fixed centre in n, −g^n = (0, 0, γ) [m/s²] (normal gravity).
  const Vec3& f_n() const { return f_n_; }

 private:
  BaseMotion base_;
  rotation::TurntableMotion turntable_;
  Vec3 w_ie_n_ = Vec3::Zero();
  Vec3 f_n_ = Vec3::Zero();
};

}  // namespace rinskit::imu
