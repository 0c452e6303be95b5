#pragma once
/// @file
/// The pure truth motion of a rotating INS on a base fixed to the rotating Earth: the base
/// (turntable body) either static or swaying like a moored ship, the turntable running a
/// scheme repeatedly. A function of time only, with no errors and no noise (as GTSAM's
/// Scenario; imu/simulator.hpp adds the sensor, as its ScenarioRunner does).
/// Frames and angles: math/conventions.hpp. The base's origin is the turntable's rotation
/// centre, which stays at a fixed geodetic position, so v_n = 0 and f^n = −g^n.
/// Or the base moves along a trajectory (traj/trajectory.hpp): C_n_p = C_n_b(vehicle)·C_b_p
/// (gimbals), the rotation centre being the vehicle's reference point (no lever arm).
#include <memory>
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "rinskit/traj/trajectory.hpp"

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
  Vec3 v_n = Vec3::Zero();      ///< ENU velocity [m/s] (zero on a fixed base)
  earth::Geodetic position;
  double inner = 0.0, outer = 0.0;  ///< gimbal angles, accumulated [rad] (outer with isolation)
  double isolation = 0.0;           ///< heading isolation's share of the outer angle [rad]
  int step = -1;
  rotation::Phase phase = rotation::Phase::kDwelling;
};

/// A base on the Earth with a turntable running a scheme from t = 0, repeated forever.
class RinsScenario {
 public:
  /// @throws rotation::SchemeError if the scheme cannot run; std::invalid_argument if the
  ///         base is invalid.
  RinsScenario(const BaseMotion& base, const rotation::Scheme& scheme);
  /// A turntable on a vehicle moving along a trajectory from t = 0. With
  /// scheme.turntable.heading_isolation the outer angle gains δ(t) = −(o_b·z_b)·(yaw(t) − yaw(0)).
  /// @throws rotation::SchemeError if the scheme cannot run, or heading isolation is asked for
  ///         with an outer axis that is not vertical in the body, or the isolation needs more
  ///         than the turntable's max_rate or max_acceleration.
  RinsScenario(std::shared_ptr<const traj::Trajectory> trajectory, const rotation::Scheme& scheme);

  /// The truth at t ≥ 0 [s]. Costs a few hundred ns: use it at output epochs, not per sample.
  TruthState at(double t) const;

  /// On a trajectory: the start's position and heading, no sway (is_static() is then false
  /// only through moving()).
  const BaseMotion& base() const { return base_; }
  /// The trajectory, or nullptr on a fixed or swaying base.
  const traj::Trajectory* trajectory() const { return trajectory_.get(); }
  bool moving() const { return trajectory_ != nullptr; }
  bool heading_isolation() const { return isolation_sign_ != 0.0; }
  /// Heading isolation's outer-gimbal angle δ(t) [rad] and its first two derivatives (0 if off).
  void isolation(double t, double* d, double* dd, double* ddd) const;
  const rotation::TurntableMotion& turntable() const { return turntable_; }
  /// Earth rate in n, (0, Ω cos L, Ω sin L) [rad/s].
  const Vec3& w_ie_n() const { return w_ie_n_; }
  /// Specific force of the fixed centre in n, −g^n = (0, 0, γ) [m/s²] (normal gravity).
  const Vec3& f_n() const { return f_n_; }

 private:
  TruthState at_moving(double t) const;
  BaseMotion base_;
  rotation::TurntableMotion turntable_;
  std::shared_ptr<const traj::Trajectory> trajectory_;
  double isolation_sign_ = 0.0;  // −(o_b·z_b) with isolation, else 0
  double yaw0_ = 0.0;
  Vec3 w_ie_n_ = Vec3::Zero();
  Vec3 f_n_ = Vec3::Zero();
};

}  // namespace rinskit::imu
