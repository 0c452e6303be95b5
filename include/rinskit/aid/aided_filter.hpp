#pragma once
/// @file
/// The error-state Kalman filter of aided navigation on a moving base: the shared error model
/// (filter/error_dynamics.hpp, the general moving-base system_matrix: velocity, transport rate
/// and Coriolis terms, no static-base shortcut) in a run-time layout, and the measurements of
/// the aids, each a linear function of the error state written out below. docs/aiding.md.
///
/// States (in this order): φ [rad], δv [m/s], δL, δλ [rad], δh [m] (navigation errors,
/// estimate − truth), ε [rad/s], ∇ [m/s²] (sensor errors, measured − true), optionally E_g (6)
/// and K_a (9) with the names and meaning of `rinskit calibrate` (filter/state_layout.hpp), and
/// optionally the velocity log's scale factor δk and misalignment δμ (4, "dvl_scale",
/// "dvl_mu_x", "dvl_mu_y", "dvl_mu_z"): the log measures ṽ_b = (1 + δk)·(I − [δμ×])·v_b.
///
/// Propagation over a window of length T (≤ the filter interval) from the mean motion of the
/// window: Φ = exp(A·T) by its series to (A·T)⁶/6! (A from system_matrix; the neglected
/// terms are below 1e-13 of Φ's largest element for T ≤ 2 s, tested against the exponential)
/// and Q = ∫₀ᵀ Φ(s)·Q_c·Φ(s)ᵀ ds by three-point Gauss–Legendre, with Q_c the white noise of
/// the IMU (ARW, VRW) and the random walks of the biases. The sensor rows of A are zero,
/// so Φ's are the identity: the covariance is propagated by blocks in O(9·n²), not O(n³), and
/// only the columns of Q_c that carry noise enter Q. Measurement update P − W·Wᵀ with
/// W = P·Hᵀ·L⁻ᵀ (S = L·Lᵀ): the Joseph form's matrix for the optimal gain, symmetric by
/// construction, in O(n²·rows); the diagonal is checked after each. Fixed-size code for each of
/// the four layouts (15, 19, 30, 34 states): bench/aided_bench.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/calib/calibration_filter.hpp"
#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::aid {

using filter::LayoutMat;
using filter::LayoutVec;

/// Which states beyond φ, δv, δp, ε, ∇ the filter carries.
struct AidedStates {
  bool sensor_matrices = false;  ///< E_g and K_a: 15 states (the calibration's)
  bool velocity_log = false;     ///< δk and δμ of a velocity log: 4 states
};

/// White noise of the IMU and of the sensor states' drift (spectral densities, SI): the
/// calibration filter's, from an error model by calib::filter_noise_of.
using AidedNoise = calib::FilterNoise;

/// The filter's state vector layout: the calibration's layout (position, biases, optionally
/// the sensor matrices) followed by the velocity-log states.
class AidedLayout {
 public:
  explicit AidedLayout(const AidedStates& states = {});
  const filter::StateLayout& base() const { return base_; }
  int size() const { return size_; }
  /// Offset of δk, then δμ (3); −1 without velocity-log states.
  int velocity_log() const { return dvl_; }
  const std::vector<std::string>& names() const { return names_; }
  /// Index of a named state, −1 if there is none.
  int index(const std::string& name) const;
  const AidedStates& states() const { return states_; }

 private:
  AidedStates states_;
  filter::StateLayout base_;
  int dvl_ = -1;
  int size_ = 0;
  std::vector<std::string> names_;
};

/// A measurement of up to 6 rows: z = H·x + noise of variances r.
struct AidedMeasurement {
  int rows = 0;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> z;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, filter::kMaxStates> H;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> r;  ///< variances of the rows
};

/// What one measurement update found.
struct AidedUpdateStats {
  double nis = 0.0;  ///< yᵀS⁻¹y: χ² with `rows` degrees of freedom when the filter is consistent
  int rows = 0;
  bool rejected = false;  ///< the innovation failed the gate and was not applied
};

/// The filter: state x and covariance P. Free of the navigator: the caller linearises, builds
/// measurements (the functions below) and applies the feedback (AidedNavigator does all that).
class AidedFilter {
 public:
  /// @param P0 initial covariance (size of the layout), symmetric positive semi-definite.
  /// @throws std::invalid_argument on a bad size, a non-finite or non-symmetric P0, or negative noise.
  AidedFilter(const AidedLayout& layout, const AidedNoise& noise, const LayoutMat& P0);

  /// Propagate x and P over T [s] at the window's mean motion p (last_transition() and
  /// last_process_noise() then hold Φ and Q, for a smoother).
  void predict(const filter::LinearizationPoint& p, double T);
  /// Apply one measurement in Joseph form. With a gate > 0, an innovation whose NIS exceeds it
  /// is rejected (stats.rejected). @throws std::runtime_error if P loses definiteness or a NaN appears.
  AidedUpdateStats update(const AidedMeasurement& m, double gate = 0.0);
  /// Zero the states after the caller moved them into the navigator and its compensation.
  void clear_state() { x_.setZero(); }

  const LayoutVec& x() const { return x_; }
  const LayoutMat& P() const { return P_; }
  const AidedLayout& layout() const { return layout_; }
  /// The navigation rows (φ, δv, δp) of the last predict's Φ; its other rows are those of I.
  using NavRows = Eigen::Matrix<double, 9, Eigen::Dynamic, 0, 9, filter::kMaxStates>;
  const NavRows& transition_rows() const { return phi_rows_; }
  /// Time updates so far (a caller that follows Φ checks it after each call that may predict).
  std::int64_t predictions() const { return predictions_; }
  /// Φ and the discrete Q of the last predict (full matrices of the layout, built on call).
  LayoutMat last_transition() const;
  LayoutMat last_process_noise() const;

 private:
  template <int N>
  void predict_fixed(const filter::LinearizationPoint& p, double T);
  template <int N, int R>
  AidedUpdateStats update_fixed(const AidedMeasurement& m, double gate);

  AidedLayout layout_;
  AidedNoise noise_;
  LayoutVec qc_;                  // diagonal of Q_c
  std::vector<int> noisy_;        // the states whose Q_c is not zero
  LayoutVec x_;
  LayoutMat P_;
  NavRows phi_rows_;              // Φ's navigation rows
  NavRows q_rows_;                // Q's navigation rows (its sensor block is diag(q_c)·T)
  double T_ = 0.0;                // the last predict's window [s]
  std::int64_t predictions_ = 0;
};

/// Normal gravity gradient of the point's site (fills p.dgU_dlat, p.dgU_dh).
void set_gravity_gradient(filter::LinearizationPoint* p);

// ---- Measurements (all rows: estimate − measured, SI) -----------------------------------

/// GNSS antenna position: rows E, N, U [m] of (p_ins ⊕ C_n_b·l) − p_gnss in local ENU metres.
/// @param lever_n the antenna lever arm in n, C_n_b·l [m]; @param dpos_enu the residual
/// (INS antenna position − fix) in ENU metres; @param sigma 1σ per axis [m].
AidedMeasurement gnss_position(const AidedLayout& L, double lat, double h, const Vec3& lever_n, const Vec3& dpos_enu,
                               double sigma);
/// GNSS antenna velocity: δv + (C_n_b·(ω_nb^b × l))×φ. @param lever_velocity_n the antenna's
/// velocity relative to the reference point, in n [m/s]; @param dv residual (INS antenna
/// velocity − fix) [m/s]; @param sigma 1σ per axis [m/s].
AidedMeasurement gnss_velocity(const AidedLayout& L, const Vec3& lever_velocity_n, const Vec3& dv, double sigma);
/// Both in one update of six rows: gnss_position's rows, then gnss_velocity's.
AidedMeasurement gnss_position_velocity(const AidedLayout& L, double lat, double h, const Vec3& lever_n,
                                        const Vec3& dpos_enu, double position_sigma, const Vec3& lever_velocity_n,
                                        const Vec3& dv, double velocity_sigma);
/// A velocity log in the body frame: z = C_b_n_ins·v_ins − ṽ_b = C_b_n·δv − C_b_n·[v_n×]·φ
/// − v_b·δk − [v_b×]·δμ (the last two only with velocity-log states).
AidedMeasurement velocity_log(const AidedLayout& L, const Mat3& C_n_b, const Vec3& v_n, const Vec3& v_b_measured,
                              const Vec3& residual_b, double sigma);
/// Zero velocity: z = v_ins (3 rows), 1σ per axis [m/s].
AidedMeasurement zero_velocity(const AidedLayout& L, const Vec3& v_n, double sigma);
/// Height and vertical velocity held at a reference (a ship at sea level, an IMU whose vertical
/// channel is held): z = (h_ins − h_ref, v_U) with 1σ sigma_h [m] and sigma_vu [m/s].
AidedMeasurement vertical_reference(const AidedLayout& L, double dh, double v_up, double sigma_h, double sigma_vu);

}  // namespace rinskit::aid
