#pragma once
/// @file
/// Continuous re-calibration at sea (issue 15, docs/aiding.md "Continuous re-calibration"): a
/// voyage on one running scheme whose IMU errors step part-way. The IMU is compensated with the
/// lab's calibration throughout; the aided filter (GNSS fixes, the 30 states, random walks on the
/// sensor states) estimates what is left, so after the step it tracks the step while the scheme
/// keeps running. At `coast_at` the fixes stop, and two navigations go on from the filter's state
/// on the IMU alone: the filter's own, on the tracked values (its 1σ propagated), and a
/// strapdown on the lab's values. Optionally a third navigator, the same filter with constant
/// sensor states (today's calibration in service), shows what the random walks bring.
#include <cstdint>
#include <memory>
#include <vector>

#include "rinskit/calib/calibration_filter.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"
#include "rinskit/rotation/scheme.hpp"
#include "rinskit/traj/trajectory.hpp"

namespace rinskit::pipeline {

/// The experiment. Times from the voyage's start [s].
struct SeaRecalibrationSpec {
  std::shared_ptr<const traj::Trajectory> trajectory;  ///< the voyage, from t = 0
  rotation::Scheme scheme;                             ///< runs all the time, never stopped
  imu::SimulatorOptions simulator;                     ///< dt, seed (the fixes' too), noise
  imu::ImuErrorModel before, after;  ///< the IMU's true errors before and after the step
  imu::ImuErrorModel lab;            ///< the lab's calibration, compensated throughout
  double change_at = 8 * 3600.0;     ///< the errors step here
  double coast_at = 0.0;             ///< the fixes stop here (0: never); ≥ change_at
  double duration = 24 * 3600.0;
  double gnss_position_noise = 1.0;   ///< each fix's 1σ per ENU axis [m] (simulated and assumed)
  double gnss_velocity_noise = 0.05;  ///< [m/s]
  /// The filter's process noise: the IMU's white noise and the sensor states' random walks
  /// (biases and, for re-calibration, gyro_matrix_rw and accel_matrix_rw).
  calib::FilterNoise noise;
  /// The filter's prior 1σ of what the lab's calibration leaves: biases [rad/s], [m/s²],
  /// each scale factor and misalignment [ratio].
  double prior_gyro_bias = 0.01 * units::deg_per_h, prior_accel_bias = 10.0 * units::ug;
  double prior_matrix = 10.0 * units::ppm;
  bool with_constant = true;      ///< also run the filter with constant sensor states
  double output_interval = 60.0;  ///< series step [s]
};

/// One navigator's series (every output_interval) and what they show.
struct SeaRecalibrationTrack {
  std::vector<double> t, horizontal;    ///< [s], |horizontal position error| [m]
  std::vector<double> sigma_e, sigma_n;  ///< the filter's 1σ of the E, N position [m] (filters only)
  std::vector<double> error_e, error_n;  ///< the E, N position errors [m]
  /// The sensor states (residuals after the lab's compensation, SI, layout order) and their 1σ
  /// at each series epoch (filters only).
  std::vector<filter::LayoutVec> estimate, sigma;
  /// Over the voyage: the largest |E or N error| / its 1σ, and the RMS of these ratios (filters).
  double max_error_to_sigma = 0.0, rms_error_to_sigma = 0.0;
  ErrorStatistics coast;  ///< from coast_at to the end
};

struct SeaRecalibrationResult {
  filter::StateLayout layout;        ///< the filter's 30 states
  /// The true residuals (the IMU's errors less the lab's, layout form, SI) before and after the step.
  filter::LayoutVec truth_before, truth_after;
  SeaRecalibrationTrack tracked;     ///< the filter with the random walks (through the coast)
  SeaRecalibrationTrack constant;    ///< the filter with constant sensor states (if asked)
  SeaRecalibrationTrack lab;         ///< from coast_at: a strapdown on the lab's values
  std::int64_t samples = 0, fixes = 0;
};

/// Run it. @throws std::invalid_argument for inconsistent times or a missing trajectory;
/// Cancelled if progress returns false.
SeaRecalibrationResult sea_recalibration(const SeaRecalibrationSpec& spec, const ProgressFn& progress = {});

/// The experiment as a document (`rinskit.sea-recalibration/1`, docs/results.md): the spec's
/// times and noise, each track's statistics (`tracks` {tracked, constant, lab}: |error|/1σ of
/// the filters, the coast's error statistics), per sensor state (`states`, in its file unit:
/// deg/h, ug, ppm, arcsec; calib::state_unit) the truth before and after the step and each
/// filter's estimate, error against truth_after and 1σ at the end of the voyage and, with a
/// coast, at its start (the last epoch with fixes), and with_series the series thinned to at
/// most `max_points` points (the last one always kept): per track `t_s`, `horizontal_m`, the
/// filters' `sigma_horizontal_m`, and the tracked filter's estimate and 1σ of each sensor state.
/// `errors_name` names the true errors (the spec holds them as objects).
Json sea_recalibration_json(const SeaRecalibrationSpec& spec, const SeaRecalibrationResult& result,
                            const std::string& errors_name, bool with_series, int max_points = 500);

}  // namespace rinskit::pipeline
