#pragma once
/// @file
/// Which calibration states a voyage can see: the observability of the aided filter's 30 states
/// (navigation errors, biases, E_g, K_a: the calibration's, docs/aiding.md) when a given scheme
/// runs on a given trajectory with GNSS position and velocity fixes. docs/observability.md,
/// "On a moving base".
///
/// Two answers from one run of the filter's covariance along the exact truth (a perfect IMU on
/// the trajectory composed with the scheme, fixes at the truth: the covariance does not depend
/// on the errors or on the measured values, only on the motion and the aiding):
///  - the total observability matrix O = [H·Φ(t_k, 0)]_k stacked over every fix, in the states
///    scaled by their prior 1σ (z = x/σ₀) and the fixes whitened by theirs, through the R factor
///    of its QR decomposition. Its singular values s_i say how much the voyage alone (no prior,
///    no process noise) tells about each direction of the state space relative to the prior:
///    a direction with s_i < 1 is known better from the prior than from the voyage. On a moving
///    base the stripped matrix of the bench analysis (analysis/observability.hpp) does not
///    apply (its segments' null spaces are not invariant), so the total matrix itself is used:
///    O has full column rank exactly where the SOM would.
///  - the covariance analysis with the prior and the process noise: each state's final 1σ
///    against its prior, and the correlations that remain (a pair with |ρ| near 1 is not
///    separated: say, a gyro scale factor and a misalignment).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/calib/calibration_filter.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::pipeline {

struct VoyageObservabilityOptions {
  std::string trajectory = "ocean-3d";  ///< a built-in name or a trajectory file
  rotation::Scheme scheme;              ///< required (a loaded scheme)
  bool heading_isolation = false;       ///< the outer gimbal takes the vehicle's yaw out
  double duration = 8.0 * 3600.0;       ///< [s], within the trajectory
  double rate = 20.0;                   ///< IMU samples per second of the truth run [Hz]
  double gnss_rate = 1.0;               ///< fixes per second [Hz]
  double gnss_position_noise = 1.0;     ///< 1σ per ENU axis [m]
  double gnss_velocity_noise = 0.05;    ///< 1σ per axis [m/s]
  /// The prior 1σ: the calibration's bench priors (an uncalibrated IMU), and the start known
  /// from an alignment on the move to a few arcminutes.
  double attitude_sigma = 2.9e-4;     ///< φ_E, φ_N [rad] (1'); φ_U ten times it
  double gyro_bias_sigma = 0.05 * 4.84813681109536e-6;  ///< [rad/s] (0.05 deg/h)
  double accel_bias_sigma = 200.0 * 9.80665e-6;        ///< [m/s²] (200 µg)
  double matrix_sigma = 1e-4;         ///< scale factors and misalignments [ratio] (100 ppm)
  calib::FilterNoise noise;           ///< process noise; default Table 6's ARW and 5 µg/√Hz
  /// A singular value of the scaled total observability matrix counts in the numerical rank
  /// if it exceeds rank_rel_tol times the largest.
  double rank_rel_tol = 1e-10;
  /// Correlations at least this large in magnitude are reported as pairs not separated.
  double correlation_limit = 0.9;
  double series_interval = 3600.0;    ///< [s] between points of the 1σ series
  /// Throws std::invalid_argument naming the field if invalid.
  void validate() const;
  VoyageObservabilityOptions();
};

/// A direction the voyage sees less well than the prior does (s < 1).
struct WeakDirection {
  double singular_value = 0.0;
  std::vector<std::pair<std::string, double>> dominant;  ///< (state, component of the unit vector), |c| ≥ 0.2
};

struct VoyageObservabilityResult {
  std::string trajectory;
  double duration = 0.0;        ///< [s]
  std::int64_t fixes = 0;
  std::vector<std::string> states;  ///< the 30 names
  std::vector<double> sigma0, sigma_final, sigma_ratio;  ///< SI; ratio σ_final/σ₀
  /// Singular values of the scaled total observability matrix, largest first.
  std::vector<double> singular_values;
  int rank = 0;                 ///< numerical rank at rank_rel_tol
  int seen = 0;                 ///< singular values ≥ 1: directions the voyage knows better than the prior
  std::vector<WeakDirection> weak;  ///< the directions with s < 1, weakest first
  /// Sensor-state pairs whose final correlation has |ρ| ≥ correlation_limit.
  struct Pair {
    std::string a, b;
    double rho = 0.0;
  };
  std::vector<Pair> correlated;
  /// For checks: the R factor of the scaled total observability matrix (OᵀO = RᵀR, 30×30),
  /// Φ(t_end, 0), and the filter's final covariance P (SI, 30×30). Without process noise
  /// P = Φ·D·(I + RᵀR)⁻¹·D·Φᵀ with D = diag(σ₀): the two answers are one.
  Eigen::MatrixXd information_r, transition, covariance;
  std::vector<double> t;        ///< series times [s]
  std::vector<std::vector<double>> sigma_ratio_series;  ///< per series time, σ/σ₀ of the 30 states
};

/// Run the analysis. @throws std::invalid_argument for invalid options; Cancelled if progress
/// says stop.
VoyageObservabilityResult observe_voyage(const VoyageObservabilityOptions& options, const ProgressFn& progress = {});

/// Its document (rinskit.voyage-observability/1; docs/results.md): σ in calibrate's units.
Json voyage_observability_json(const VoyageObservabilityOptions& options, const VoyageObservabilityResult& result);

}  // namespace rinskit::pipeline
