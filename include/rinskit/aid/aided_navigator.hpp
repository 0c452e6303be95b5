#pragma once
/// @file
/// Aided navigation: the strapdown navigator (nav/strapdown.hpp) on the IMU's increments,
/// compensated by the sensor errors estimated so far, with the error-state filter of
/// aid/aided_filter.hpp closed around it (feedback after every measurement), or the classical
/// horizontal damping by an external velocity instead, and the records a Rauch–Tung–Striebel
/// smoother needs. docs/aiding.md derives each part.
///
/// Time: the navigator's state is at the end of its last strapdown update. A measurement is
/// applied when the caller passes it, after the push() that reached its time (within half an
/// update): the filter is first propagated to now, and the measurement is referred to now by
/// the velocity (a fix Δt old is compared with p_ins − v·Δt).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "rinskit/aid/aided_filter.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::aid {

/// Initial 1σ of the filter's states. Defaults suit a start from a fine alignment of a
/// navigation-grade IMU with a GNSS position.
struct InitialSigmas {
  Vec3 attitude = Vec3(2.9e-4, 2.9e-4, 2.9e-3);  ///< φ_E, φ_N, φ_U [rad] (1', 1', 10')
  double velocity = 0.1;                          ///< per axis [m/s]
  double position = 10.0;                         ///< per ENU axis [m]
  double gyro_bias = 4.85e-8;                     ///< [rad/s] (0.01 deg/h)
  double accel_bias = 9.8e-4;                     ///< [m/s²] (100 µg)
  double gyro_matrix = 1e-4;                      ///< scale factors and misalignments [ratio] (100 ppm)
  double accel_matrix = 1e-4;                     ///< [ratio]
  double velocity_log_scale = 0.01;               ///< δk [ratio] (1 %)
  double velocity_log_misalignment = 0.0175;      ///< δμ per axis [rad] (1°)
};

/// The classical damping of the Schuler loop by an external (reference) velocity: with e the
/// horizontal velocity error against the reference, δv̇ gains −k1·e and φ̇ gains
/// (−k2·e_N/R, +k2·e_E/R, 0), so each horizontal channel obeys δv̈ + k1·δv̇ + (1 + k2)·ω_s²·δv = 0
/// with k1 = 2ζω0 and (1 + k2)·ω_s² = ω0², ω0 = 2π/period, ω_s² = g/R.
struct DampingOptions {
  double damping_ratio = 0.5;  ///< ζ
  double period = 0.0;         ///< natural period [s]; 0 = the Schuler period (k2 = 0)
};

/// How the navigator runs.
struct AidedOptions {
  /// The error-state filter on (measurements are applied); off: pure inertial, or damped.
  bool filter = true;
  AidedStates states;
  AidedNoise noise;
  InitialSigmas initial;
  double interval = 1.0;  ///< filter time updates at least this often [s], > 0
  double gate = 0.0;      ///< reject measurements whose NIS exceeds this; 0 = never
  /// Damping by the reference velocity (set_reference_velocity). Only without the filter.
  bool damping = false;
  DampingOptions damping_options;
  /// Keep what the RTS smoother needs, at each filter epoch.
  bool record_for_smoother = false;
  /// The model's δg_U/δh (2g/R, the free vertical channel's divergence with a time constant of
  /// √(R/2g) ≈ 9.5 min). Off only for analyses that follow Φ(t, 0) over hours, where that one
  /// mode would swamp every other (pipeline/voyage_observability.hpp); a navigator keeps it.
  bool vertical_gravity_gradient = true;
  nav::StrapdownOptions strapdown;
  /// True if valid; otherwise false with the reason in *why.
  bool is_valid(std::string* why) const;
};

/// The sensor errors estimated so far (what the navigator compensates), error-model signs.
struct SensorEstimate {
  Vec3 gyro_bias = Vec3::Zero();   ///< ε [rad/s]
  Vec3 accel_bias = Vec3::Zero();  ///< ∇ [m/s²]
  Mat3 gyro_matrix = Mat3::Zero(); ///< E_g (lower triangle) [ratio]
  Mat3 accel_matrix = Mat3::Zero();///< K_a [ratio]
  double velocity_log_scale = 0.0; ///< δk [ratio]
  Vec3 velocity_log_misalignment = Vec3::Zero();  ///< δμ [rad]
};

/// The estimates as an error model (biases, scale factors, misalignments): what a compensator
/// removes and what a calibration file states.
imu::ImuErrorModel error_model_of(const SensorEstimate& e);

/// A GNSS fix for the filter.
struct GnssObservation {
  double t = 0.0;                  ///< [s]
  earth::Geodetic position;        ///< of the antenna
  std::optional<Vec3> v_n;         ///< of the antenna, ENU [m/s], if the fix has it
  Vec3 lever_arm_b = Vec3::Zero(); ///< antenna from the reference point, body frame [m]
  double position_sigma = 1.0;     ///< 1σ per ENU axis [m]
  double velocity_sigma = 0.05;    ///< 1σ per axis [m/s]
};

/// One epoch of the smoothed solution.
struct SmoothedEpoch {
  double t = 0.0;
  nav::NavState state;
  SensorEstimate sensors;
  Vec<9> sigma = Vec<9>::Zero();  ///< 1σ of φ [rad], δv [m/s], position in ENU [m]
};

/// The navigator.
class AidedNavigator {
 public:
  /// @param s0 the state at t0 (its index counts samples from the record's start)
  /// @param t0 time of s0 [s]; @param dt sampling interval [s]; @param C_b_p0 gimbal attitude at t0
  /// @throws std::invalid_argument for invalid options or state.
  AidedNavigator(const nav::NavState& s0, double t0, double dt, const Mat3& C_b_p0, const AidedOptions& options);

  /// One sample of raw increments (frame p) and the gimbal attitude at its end. True when a
  /// strapdown update completed (then time() moved on and measurements may be applied).
  bool push(const Vec3& dtheta, const Vec3& dv, const Mat3& C_b_p);

  /// Apply a GNSS fix (position, and velocity if it has one). Returns the last update's statistics.
  AidedUpdateStats gnss(const GnssObservation& g);
  /// Apply a velocity-log reading ṽ_b [m/s] of time t with 1σ per axis [m/s].
  AidedUpdateStats velocity_log(double t, const Vec3& v_b, double sigma);
  /// Apply a zero-velocity update (the vehicle is known to rest now), 1σ per axis [m/s].
  AidedUpdateStats zero_velocity(double sigma);
  /// Apply a vertical reference: height h_ref [m] and zero vertical velocity with 1σ.
  AidedUpdateStats vertical_reference(double h_ref, double sigma_h, double sigma_vu);
  /// The reference velocity of the damping, ENU [m/s], held until replaced.
  void set_reference_velocity(const Vec3& v_n) { v_ref_ = v_n; }
  /// The velocity log's reading in n after its estimated scale and misalignment: C_n_b·v̂_b.
  Vec3 velocity_log_in_n(const Vec3& v_b) const;

  double time() const { return t0_ + static_cast<double>(sd_.state().index - index0_) * dt_; }
  const nav::NavState& state() const { return sd_.state(); }
  /// Body attitude C_n_b at time().
  Mat3 C_n_b() const;
  const Mat3& C_b_p() const { return C_b_p_; }
  SensorEstimate sensors() const;
  /// The same as a state vector of the layout: the sensor rows hold the compensation, the
  /// navigation rows zero.
  const LayoutVec& compensation() const { return comp_; }
  /// 1σ of φ [rad], δv [m/s] and position in ENU [m] now.
  Vec<9> sigma() const;
  /// The covariance of the same nine errors now (position rows and columns in ENU metres).
  Mat<9, 9> covariance() const;
  const AidedFilter& filter() const { return kf_; }
  const AidedOptions& options() const { return opt_; }
  /// Measurement updates applied and rejected by the gate so far.
  std::int64_t updates() const { return updates_; }
  std::int64_t rejected() const { return rejected_; }

  /// The RTS smoother's backward pass over the recorded epochs (record_for_smoother), oldest first.
  /// @throws std::logic_error if nothing was recorded.
  std::vector<SmoothedEpoch> smooth() const;
  /// Epochs recorded for the smoother, and the bytes each holds.
  std::size_t recorded_epochs() const { return records_.size(); }
  std::size_t bytes_per_epoch() const;

 private:
  void predict_to_now();
  void feedback();
  void record_epoch();
  void rebuild_compensator();
  SensorEstimate estimate_of(const LayoutVec& comp) const;
  /// The velocity log's reading corrected by its estimated scale and misalignment (body frame).
  Vec3 corrected_log(const Vec3& v_b) const;
  AidedUpdateStats apply(const AidedMeasurement& m);

  AidedOptions opt_;
  double t0_ = 0.0, dt_ = 0.0;
  std::int64_t index0_ = 0;
  nav::Strapdown sd_;
  AidedFilter kf_;
  LayoutVec comp_;  // the sensor errors compensated (sensor rows of the layout; nav rows zero)
  imu::Compensator compensator_;
  Mat3 C_b_p_ = Mat3::Identity();
  // The IMU and gimbal attitudes at the last three updates, newest first (the antenna's
  // lever-arm velocity, the middle of an update's attitude).
  struct Attitudes {
    Quat q = Quat::Identity();
    Mat3 C_b_p = Mat3::Identity();
  };
  std::array<Attitudes, 3> hist_{};
  // Mean motion of the current filter window.
  Eigen::Vector4d sum_q_ = Eigen::Vector4d::Zero();
  Vec3 sum_dtheta_ = Vec3::Zero(), sum_dv_n_ = Vec3::Zero(), sum_v_ = Vec3::Zero();
  int window_updates_ = 0;
  double window_ = 0.0;
  Vec3 pending_dtheta_ = Vec3::Zero(), pending_dv_ = Vec3::Zero();  // compensated, p, since the last update
  std::optional<Vec3> v_ref_;
  double k1_ = 0.0, k2_ = 0.0;
  std::int64_t updates_ = 0, rejected_ = 0;
  std::int64_t updates_seen_ = 0;  // strapdown updates completed
  Vec3 v_last_ = Vec3::Zero(), v_prev_ = Vec3::Zero();  // velocity at the last two updates
  LayoutVec dx_epoch_;  // feedback applied at the current epoch
  // Smoother records: one flat block of doubles per epoch (layout in bytes_per_epoch()).
  struct Record {
    double t = 0.0;
    nav::NavState state;
    std::vector<double> data;  // comp (n), P⁺ packed, P⁻ packed, Φ nav rows (9·n), δx (n)
  };
  std::vector<Record> records_;
  std::vector<double> pending_prior_;  // P⁻ packed and Φ rows of the open epoch
};

}  // namespace rinskit::aid
