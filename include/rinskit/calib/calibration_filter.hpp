#pragma once
/// @file
/// The Kalman filter of the systematic calibration: the error model of filter/error_dynamics
/// in a run-time layout (filter/state_layout.hpp), on a static base, fed by the compensated
/// increments of each IMU sample and zero-velocity (and known-position) measurements.
///
/// Propagation (docs/calibration.md derives it): on a static base the navigation block A_nn
/// of the model is constant and the sensor states are constant, so over a window of length T
///   Φ = [[Φ_nn, Φ_ns], [0, I]],  Φ_nn = exp(A_nn·T),  Φ_ns = ∫₀ᵀ exp(A_nn·(T − s))·A_ns(s) ds.
/// A_ns(s) changes with the IMU's attitude and motion; per sample k of length h its integral
/// G_k = ∫ A_ns ds is formed from the compensated increments (−C·Δθ_c for E_g(·, c), C·Δv_c
/// for K_a(·, c), …, C at mid-sample), and Φ_ns = S0 + A_nn·S1 + A_nn²·S2/2 with the moments
/// S_j = Σ_k G_k·τ_k^j, τ_k the time from the sample's middle to the window's end (the next
/// term, A_nn³·S3/6, is below 1e-8 of Φ_ns for T ≤ 1 s). No n×n exponential per sample: every
/// term of G_k is a column of C times a scalar of the sample, so the cost per sample is one outer
/// product of vec(C) with those scalars and their moments (7 to 22 scalars, three moments), and
/// the covariance is propagated once per window exploiting the identity rows. The sums and the
/// time update's products are ordered sums in the machine's vectors (math/ordered_sums.hpp): the
/// same bits on every machine. Propagation::kExact instead multiplies exp(A_k·h) of the full
/// layout at every sample and integrates Q by Van Loan's method: the reference the fast path
/// is tested against.
///
/// Measurement update in Joseph form, (I − KH)·P·(I − KH)ᵀ + K·R·Kᵀ with H selecting states,
/// computed as P + K·Uᵀ − (A·Hᵀ)·Kᵀ on the lower triangle and mirrored (O(n²·rows), exactly
/// symmetric; the .cpp derives it); P is checked after each.
#include <array>
#include <stdexcept>
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/math/ordered_sums.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::calib {

using filter::LayoutMat;
using filter::LayoutVec;
using filter::StateLayout;

/// The filter cannot go on: a NaN, a covariance that lost positive definiteness, or
/// innovations far beyond what the model allows. what() says which and when.
class FilterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// White noise driving the model (spectral densities, SI).
struct FilterNoise {
  double gyro_arw = 0.0;       ///< [rad/√s]
  double accel_vrw = 0.0;      ///< [(m/s)/√s]
  double gyro_bias_rw = 0.0;   ///< random walk of ε [(rad/s)/√s]
  double accel_bias_rw = 0.0;  ///< random walk of ∇ [(m/s²)/√s]
  /// Random walks of each state of E_g and of K_a (scale factors and misalignments) [1/√s]:
  /// 0 holds them constant; > 0 lets the filter track a drift or a step (docs/aiding.md
  /// "Continuous re-calibration").
  double gyro_matrix_rw = 0.0;
  double accel_matrix_rw = 0.0;
};

/// Write the random walks of the sensor matrices into Q_c's diagonal (every state of E_g and
/// K_a that `layout` holds: gyro_matrix_rw², accel_matrix_rw²); the calibration's and the
/// aided filter's Q_c alike.
void set_matrix_random_walks(const filter::StateLayout& layout, const FilterNoise& noise, filter::LayoutMat* Qc);

/// Where the model is linearised: a static base at a known site.
struct FilterSite {
  double lat = 0.0;      ///< [rad]
  double h = 0.0;        ///< [m]
  double gravity = 0.0;  ///< magnitude of gravity [m/s²]
};

enum class Propagation {
  kFast,   ///< moments of the sample terms, one covariance propagation per window
  kExact,  ///< exp(A·h) of the full layout per sample, Van Loan noise (reference, slow)
};

/// Result of one measurement update.
struct UpdateStats {
  double nis = 0.0;  ///< normalised innovation squared yᵀS⁻¹y (χ² with `rows` degrees of freedom)
  int rows = 0;
  Vec<6> innovation = Vec<6>::Zero();
};

/// The calibration Kalman filter: state x (navigation errors first, then sensor errors) and
/// covariance P of a layout.
class CalibrationFilter {
 public:
  /// @param window length T [s] of every propagation window (the sum of the h passed to
  ///        add_sample() between two predict() calls must equal it)
  /// @throws std::invalid_argument if the layout has no biases, or T or the site is invalid
  CalibrationFilter(const StateLayout& layout, const FilterSite& site, const FilterNoise& noise, double window,
                    Propagation propagation = Propagation::kFast);

  /// Start from x0, P0 (sizes of the layout). @throws std::invalid_argument on a bad size or
  /// a P0 that is not symmetric positive semi-definite with finite entries.
  void reset(const LayoutVec& x0, const LayoutMat& P0);

  /// Add one sample's terms: attitude C_n_p at mid-sample, the compensated increments of the
  /// sample (length h [s]), the rate ω = Δθ/h and angular acceleration α [rad/s²], and the
  /// time from the sample's middle to the end of the current window [s].
  void add_sample(const Mat3& C_n_p, const Vec3& dtheta, const Vec3& dv, const Vec3& alpha, double h,
                  double to_window_end);
  /// Propagate x and P over the window just accumulated, and start the next.
  void predict();
  /// Measure states idx[0..rows) with values z and noise variances r (e.g. zero velocity:
  /// z = v_nav, idx = vel states). @throws FilterError on NaN or lost definiteness.
  UpdateStats update(const Vec<6>& z, const std::array<int, 6>& idx, int rows, const Vec<6>& r);
  /// Zero the navigation states after the caller applied them to the navigator (feedback).
  void clear_navigation() { x_.head(layout_.num_nav()).setZero(); }

  // ---- Another state on this filter's covariance (calibrate_batch: seeds that share it) ----
  /// Another state's own share of the window's Φ·x: its sensor part times each of its samples'
  /// terms G (the moments S_j·x_s, 6-vectors), from its own attitude and increments.
  struct StateMoments {
    Vec<6> s0 = Vec<6>::Zero(), s1 = Vec<6>::Zero(), s2 = Vec<6>::Zero();
    // The window's sensor part of x as matrices (formed at its first sample).
    bool formed = false;
    Mat3 E = Mat3::Zero(), K = Mat3::Zero(), lever = Mat3::Zero();  // lever(k, j): x of lever_index(k, j)
    Vec3 eps = Vec3::Zero(), nabla = Vec3::Zero(), nonlinearity = Vec3::Zero();
    double time_offset = 0.0;
  };
  /// As add_sample() for another state x of the layout, whose sensor part is constant over the
  /// window: adds G·x_s of the sample to *m. kFast only.
  void add_sample_of(const Mat3& C_n_p, const Vec3& dtheta, const Vec3& dv, const Vec3& alpha, double h,
                     double to_window_end, const LayoutVec& x, StateMoments* m) const;
  /// Propagate another state over the window just predicted: x_n ← Φ_nn·x_n + Φ_ns·x_s with its
  /// own Φ_ns·x_s from *m (the transition of its samples, not of this filter's), and clear *m.
  /// @throws std::logic_error for Propagation::kExact.
  void propagate(LayoutVec* x, StateMoments* m) const;
  /// Apply the last update's gain to x: x += K·(z − H·x), with the same rows as that update;
  /// the NIS is the innovation's against this filter's S. @throws FilterError on NaN,
  /// std::logic_error before any update.
  UpdateStats update_other(const Vec<6>& z, LayoutVec* x) const;

  const LayoutVec& x() const { return x_; }
  const LayoutMat& P() const { return P_; }
  const StateLayout& layout() const { return layout_; }
  /// Φ of the last window (the full matrix; for tests).
  LayoutMat last_transition() const;

 private:
  void predict_fast();
  void predict_exact();
  // update() with D states and R rows at compile time (Eigen::Dynamic: any).
  template <int D, int R>
  UpdateStats update_fixed(const Vec<6>& z, const std::array<int, 6>& idx, int rows, const Vec<6>& r);
  // Sort the window's term sums into S0..S2 (predict_fast) and clear them.
  void fold_terms();
  // Add one sample's terms G (6 × m: φ and δv rows, sensor columns) to the moment sums, τ the
  // time from the sample's middle to the window's end.
  void accumulate_terms(const Mat3& C, const Vec3& dth, const Vec3& dv, const Vec3& alpha, double h, double tau);

  StateLayout layout_;
  FilterSite site_;
  FilterNoise noise_;
  double T_;
  Propagation prop_;
  int n_ = 0;    // navigation states
  int m_ = 0;    // sensor states
  int dim_ = 0;  // n + m
  using NavMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, 9>;
  using CrossMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, filter::kMaxStates>;
  using TermMat = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, filter::kMaxStates>;
  NavMat A_nn_, Phi_nn_, Qd_nn_, A2_half_;
  filter::LinearizationPoint point_;  // static point (attitude replaced per sample in kExact)
  Vec3 w_in_n_ = Vec3::Zero();
  TermMat S0_, S1_, S2_;
  // A window's terms, all of them a column of C times a scalar of the sample (h, Δθ, Δv, and
  // for the optional states Δv²/h, h·W(k, j), Δθ×Δv/h): summed as Σ_k vec(C_k)·[s_k, τ_k·s_k,
  // τ_k²·s_k]ᵀ (row 3c + r: C(r, c), padded to 12; column j·n_scalars_ + q: moment j of scalar
  // q), a batch of samples at a time by the machine's kernel (math/ordered_sums.hpp), and
  // sorted into S0..S2 once per window (fold_terms).
  static constexpr int kTermRows = kOrderedSumsTermRows, kTermBatch = kOrderedSumsTermCount;
  static constexpr int kMaxScalars = 22, kTermCols = 3 * kMaxScalars;
  std::array<double, kTermRows * kTermCols> term_sums_{};
  std::array<double, kTermRows * kTermBatch> batch_c_{};
  std::array<double, kTermCols * kTermBatch> batch_s_{};
  int batch_count_ = 0;
  int n_scalars_ = 7, nonlinearity_scalar_ = -1, lever_scalar_ = -1, time_offset_scalar_ = -1;
  struct LeverPair {
    int accel = 0, comp = 0, col = 0;  // W(accel, comp)·h times C(:, accel), sensor column col
  };
  std::array<LeverPair, 9> lever_pairs_{};
  int n_lever_pairs_ = 0;
  // Sum the batch into term_sums_ (its samples past batch_count_ zero) and empty it.
  void flush_terms();
  // Where a sample's terms go: sensor columns (from 0) of the biases, of each E_g and K_a
  // state (with its sensor axis and input axis), of the optional states (−1: none).
  struct MatrixEntry {
    int col = 0, row = 0, input = 0;
  };
  int gyro_bias_col_ = 0, accel_bias_col_ = 0, nonlinearity_col_ = -1, time_offset_col_ = -1;
  std::array<MatrixEntry, 9> gyro_entries_{}, accel_entries_{};
  int n_gyro_entries_ = 0, n_accel_entries_ = 0;
  CrossMat Phi_ns_;
  // kExact: accumulated Φ and Q of the window.
  LayoutMat Phi_win_, Q_win_;
  LayoutMat Qc_;
  LayoutVec x_;
  LayoutMat P_;
  // The last update: its rows, gain and the Cholesky factor of S (for update_other).
  std::array<int, 6> last_idx_{};
  int last_rows_ = 0;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, filter::kMaxStates, 6> last_K_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> last_S_factor_;
};

}  // namespace rinskit::calib
