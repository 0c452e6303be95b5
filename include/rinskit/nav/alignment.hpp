#pragma once
/// @file
/// Initial alignment in the IMU frame p (docs/alignment.md):
///  - coarse: the analytic double-vector method on a static IMU, from the averaged Δθ and Δv;
///  - fine: a 12-state Kalman filter (φ, δv, gyro bias, accelerometer bias) with zero-velocity
///    measurements, running the strapdown navigator in p with closed-loop feedback, so the IMU
///    may be static or turning on its turntable (it must stay at the rotation centre).
/// Conventions (math/conventions.hpp): φ in n with C_n'_p = (I − [φ×])·C_n_p; biases are the
/// sensor errors (measured − true) in p.
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/default_noise.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::nav {

/// Double-vector coarse alignment: C_n_p from the mean angular rate w_ip_p [rad/s] and specific
/// force f_p [m/s²] of an IMU at rest at latitude lat. Aligns (f, f×ω, f×(f×ω)) in p with
/// (up, up×ω_ie, up×(up×ω_ie)) in n (the analytic "double-vector" method, e.g. Titterton & Weston, 2nd ed.,
/// ch. 10).
/// @throws std::invalid_argument if a value is not finite, the latitude is at a pole, or f_p and
///         w_ip_p are zero or parallel.
Mat3 coarse_alignment(const Vec3& w_ip_p, const Vec3& f_p, double lat);

/// Accumulates increments for the coarse alignment on a static base. The IMU is either fixed
/// (push(dθ, dv): the triads are in p) or turning on its turntable with known gimbal attitude
/// (push_turning: each sample is carried into the body frame b, which is at rest).
class CoarseAligner {
 public:
  void push(const Vec3& dtheta, const Vec3& dv) {
    sum_dtheta_ += dtheta;
    sum_dv_ += dv;
    ++count_;
  }
  /// One sample of a turning IMU, with C_b_p at the start and the end of its interval: the body
  /// rotates by rv(C_b_p0·R(Δθ)·C_b_p1ᵀ) (Earth rate only, as the base is static) and senses
  /// C_b_p(mid)·Δv. Do not mix with push().
  void push_turning(const Vec3& dtheta, const Vec3& dv, const Mat3& C_b_p0, const Mat3& C_b_p1);
  long count() const { return count_; }
  /// C_n_p from the averages (for push_turning: C_n_b·C_b_p_end); dt is the sampling interval
  /// [s]. @throws std::invalid_argument if count() is 0, dt is not positive, or as coarse_alignment.
  Mat3 C_n_p(double lat, double dt, const Mat3& C_b_p_end = Mat3::Identity()) const;

 private:
  Vec3 sum_dtheta_ = Vec3::Zero();
  Vec3 sum_dv_ = Vec3::Zero();
  long count_ = 0;
};

/// Noise and prior of the fine alignment filter. Defaults: a navigation-grade ring-laser-gyro
/// IMU (paper Table 6 noise) on a base with small disturbances.
struct FineAlignmentOptions {
  int samples_per_update = 2;  ///< strapdown samples per update
  Vec3 initial_attitude_sigma{0.1 * units::deg, 0.1 * units::deg, 2.0 * units::deg};  ///< φ E, N, U
  double initial_velocity_sigma = 0.1;                                                ///< [m/s]
  double gyro_bias_sigma = 0.01 * units::deg_per_h;            ///< prior 1σ per axis [rad/s]
  double accel_bias_sigma = 100.0 * units::ug;                 ///< prior 1σ per axis [m/s²]
  double angle_random_walk = imu::kDefaultAngleRandomWalk;        ///< [rad/√s]
  double velocity_random_walk = imu::kDefaultVelocityRandomWalk;  ///< [(m/s)/√s]
  double velocity_noise = 0.01;                                ///< zero-velocity measurement 1σ [m/s]
  double measurement_interval = 0.1;                           ///< seconds between measurements
  /// When the heading 1σ first falls below this, the filter restarts from its current attitude
  /// with the prior covariance and zero biases. A coarse heading on a disturbed base can be
  /// several degrees off; the heading corrections of the first stage turn C_n_p, which the
  /// linear model would read as a rotation of the IMU that separates the horizontal
  /// accelerometer biases from the tilt, making the filter overconfident. 0 disables.
  double restart_heading_sigma = 0.5 * units::deg;
  double gravity_offset = 0.0;  ///< added to normal gravity [m/s²] (StrapdownOptions::gravity_offset)
  bool is_valid(std::string* why = nullptr) const;
};

/// Attitude and sensor-bias estimates with their 1σ.
struct AlignmentResult {
  Quat q_n_p = Quat::Identity();  ///< IMU attitude at the end of the window
  Mat3 C_n_b = Mat3::Identity();  ///< body attitude (C_n_p·C_b_pᵀ)
  Vec3 att = Vec3::Zero();        ///< body pitch, roll, yaw [rad] (math/conventions.hpp)
  Vec3 sigma_att = Vec3::Zero();  ///< 1σ of pitch, roll, yaw (= heading) [rad]
  Mat3 P_phi = Mat3::Zero();      ///< covariance of φ [rad²]
  Vec3 gyro_bias_p = Vec3::Zero(), sigma_gyro_bias = Vec3::Zero();    ///< [rad/s]
  Vec3 accel_bias_p = Vec3::Zero(), sigma_accel_bias = Vec3::Zero();  ///< [m/s²]
  Vec3 v_n = Vec3::Zero();  ///< residual velocity of the navigator [m/s]
  double duration = 0.0;    ///< fine-alignment time [s]
};

/// 1σ of (pitch, roll, yaw) of C_n_b when the truth is rv2m(φ)·C_n_b with cov(φ) = P_phi
/// (first order, central differences of m2a).
Vec3 attitude_sigma(const Mat3& C_n_b, const Mat3& P_phi);

/// Fine alignment by Kalman filter with zero-velocity measurements, fed one sample at a time.
class FineAligner {
 public:
  static constexpr int kAtt = 0, kVel = 3, kGyro = 6, kAccel = 9, kStates = 12;
  using StateMat = Mat<kStates, kStates>;
  using StateVec = Vec<kStates>;

  /// @param C_n_p0  initial IMU attitude (e.g. from coarse_alignment)
  /// @param site    known position; @param dt sampling interval [s]
  /// @throws std::invalid_argument if the options are invalid, or as Strapdown for dt, site
  ///         and attitude.
  FineAligner(const Mat3& C_n_p0, const earth::Geodetic& site, double dt,
              const FineAlignmentOptions& options = {});

  /// Feed one raw sample (the filter removes its bias estimates before integrating).
  void push(const Vec3& dtheta, const Vec3& dv);
  /// The estimate now; C_b_p is the gimbal attitude at this time (identity for a fixed IMU).
  AlignmentResult result(const Mat3& C_b_p = Mat3::Identity()) const;
  /// The filter's continuous-time error model F (ẋ = F·x, x = φ, δv, ε, ∇ in the order of
  /// kAtt...kAccel) on a static base: IMU attitude C_n_p, position pos and the gravity magnitude
  /// the navigator used. It is filter::system_matrix in the layout filter::StateLayout::alignment()
  /// (the one error model; tests/nav/alignment_test.cpp compares it with the 30-state matrix).
  static StateMat error_model(const Mat3& C_n_p, const earth::Geodetic& pos, double gravity);
  /// The navigator's state (attitude and residual velocity).
  const NavState& state() const { return sd_.state(); }
  const StateMat& covariance() const { return P_; }
  double elapsed() const { return static_cast<double>(sd_.state().index) * dt_; }

 private:
  void predict();
  void measure();

  FineAlignmentOptions opt_;
  double dt_;
  earth::Geodetic site_;
  Strapdown sd_;
  StateMat P_;
  Vec3 gyro_bias_ = Vec3::Zero();
  Vec3 accel_bias_ = Vec3::Zero();
  int updates_per_measurement_ = 1;
  bool restarted_ = false;
  void reset_covariance(const Vec3& attitude_sigma);
  int since_measurement_ = 0;
};

}  // namespace rinskit::nav
