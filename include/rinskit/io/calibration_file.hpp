#pragma once
/// @file
/// Calibration files (docs/calibration.md): an error-model file (the format of data/errors/,
/// so `simulate --errors CAL.toml` reads it) that states the sensor's errors as a
/// calibration estimated them, plus a [calibration] table with every estimated state's 1σ
/// in its unit, and the record, scheme, options and passes it came from. Also the
/// calibration's JSON (schema rinskit.calibration/1) and its convergence curves as CSV.
#include <map>
#include <string>
#include <vector>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/imu/error_model.hpp"

namespace rinskit::io {

/// Text of an error-model file for m: every enabled, non-zero term with its unit, at full
/// precision (17 significant digits in the unit). parse_error_model(text) gives m back.
std::string format_error_model(const imu::ImuErrorModel& m);

/// What a calibration file says beside the errors.
struct CalibrationInfo {
  std::string record;                   ///< the record calibrated
  std::string scheme;                   ///< its rotation scheme, if known
  std::string reference;                ///< "gyro" or "accel"
  std::vector<std::string> options;     ///< "nonlinearity", "lever-arms", "time-offset"
  std::vector<std::string> states;      ///< the sensor states estimated, in order
  std::map<std::string, double> sigma;  ///< 1σ per state, SI
  std::vector<double> corrections;      ///< per pass: largest |correction| / σ
  bool converged = false;
};

/// The calibration file text of a result. `scheme` names the record's scheme ("" if unknown).
std::string format_calibration(const calib::CalibrationResult& r, const std::string& scheme);

struct CalibrationFile {
  imu::ImuErrorModel errors;
  CalibrationInfo info;  ///< empty for a plain error-model file
};
/// Read a calibration file (or a plain error-model file: then info is empty).
/// @throws InputError naming the file, line and field.
CalibrationFile parse_calibration(const std::string& text, const std::string& origin);
CalibrationFile load_calibration(const std::string& path);

/// Estimate − truth of every sensor state, in its unit, keyed by name (the truth in the
/// layout's form): to print beside an estimate of a simulated record.
std::map<std::string, double> errors_against(const calib::CalibrationResult& r, const imu::ImuErrorModel& truth);

/// The convergence curves of the last pass as CSV: t [s], then for every state its estimate
/// and its 1σ in the state's unit ("eps_x [deg/h]", "eps_x_sigma [deg/h]", ...). Atomic.
void write_calibration_curves(const std::string& path, const calib::CalibrationResult& r);

/// The option names of a layout, as `--with` takes them.
std::vector<std::string> layout_option_names(const filter::LayoutOptions& o);
/// Apply `--with LIST` (comma-separated: nonlinearity, lever-arms, time-offset, all; "" or
/// "none": none). @throws std::invalid_argument naming the unknown option and listing the known
/// ones (the caller names its field).
void parse_layout_options(const std::string& list, filter::LayoutOptions* o);

}  // namespace rinskit::io
