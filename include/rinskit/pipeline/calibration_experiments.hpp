#pragma once
/// @file
/// The paper's experiments that combine a calibration scheme with a modulation scheme
/// (section 4.2, Fig. 6-7), and the point of a unified scheme, in simulation:
///  - calibrate_then_navigate: calibrate with one scheme (a simulated record with a static
///    start), compensate, then navigate days with another scheme, beside the same navigation
///    without the calibration;
///  - recalibration: a long static-base run on one running scheme, in which the IMU's bias
///    and scale factor step part-way; the system re-calibrates on the same running scheme
///    without stopping it, and navigates on with the new values, beside the same run without
///    re-calibration. docs/calibration.md.
#include <optional>
#include <vector>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/pipeline/simulated_run.hpp"

namespace rinskit::pipeline {

/// A navigation's horizontal position error and velocity errors over time.
struct ErrorSeries {
  std::vector<double> t;           ///< [s]
  std::vector<double> horizontal;  ///< |horizontal position error| [m]
  std::vector<double> dv_e, dv_n;  ///< [m/s]
  void add(const NavEpoch& e);
};

/// The simulated record of a resolved run (its scheme with the timing applied, base, errors,
/// sampling, seed and noise, duration), for calib::simulated_record.
calib::SimulatedRecordSpec record_spec(const io::ResolvedRun& run);

struct CalibrateNavigateResult {
  calib::CalibrationResult calibration;  ///< of the calibration record
  SimulatedRunResult calibrated, uncalibrated;
  ErrorSeries calibrated_series, uncalibrated_series;
};

/// Calibrate `record` (its scheme, its truth), then run `navigation` (its scheme and the same
/// truth in its error model) once compensated with the calibration and once not.
/// @throws calib::CalibrationError, io::InputError as the stages do.
CalibrateNavigateResult calibrate_then_navigate(const calib::SimulatedRecordSpec& record,
                                                const calib::CalibrationOptions& calibration,
                                                const io::ResolvedRun& navigation, const SimulatedRunOptions& options,
                                                const ProgressFn& progress = {});

struct RecalibrationSpec {
  rotation::Scheme scheme;                ///< runs all the time, never stopped or switched
  imu::BaseMotion base;                   ///< static
  imu::SimulatorOptions simulator;
  imu::ImuErrorModel before, after;       ///< the IMU's errors before and after the change
  imu::ImuErrorModel initial_calibration; ///< what the system compensates with at first
  double change_at = 86400.0;             ///< the errors step here [s]
  double recalibrate_at = 90000.0;        ///< the re-calibration's record starts here [s] (>= change_at)
  double window = 7200.0;                 ///< and lasts this long [s]
  double duration = 3 * 86400.0;          ///< [s]
  double output_interval = 60.0;          ///< series step [s]
  calib::CalibrationOptions calibration;  ///< site, states, passes (the initial attitude is the navigator's)
};

struct RecalibrationResult {
  calib::CalibrationResult recalibration;
  /// A: never re-calibrated nor reset. B: as A until the window's end, then re-calibrated on
  /// the window (the record so far is at hand), and navigating on from
  /// the calibration's final state with the new values. C: reset like B at the window's end
  /// but with the old values (what the re-calibration itself brings is B against C).
  ErrorSeries a, b, c;
  ErrorStatistics a_after, b_after, c_after;  ///< from the window's end to the end of the run
};

/// @throws calib::CalibrationError, std::invalid_argument for inconsistent times.
RecalibrationResult recalibration(const RecalibrationSpec& spec, const ProgressFn& progress = {});

}  // namespace rinskit::pipeline
