#pragma once
/// @file
/// `rinskit allan`: the Allan-type deviations of a log (or of any sample stream) and the noise
/// terms fitted to them, with the result as JSON (schema "rinskit.allan/1"), CSV, and an
/// error-model file (the noise section, io/error_model_file.hpp's format). docs/noise.md.
#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/noise/allan.hpp"
#include "rinskit/noise/noise_fit.hpp"
#include "rinskit/pipeline/json.hpp"

namespace rinskit::pipeline {

/// What to compute. Times are SI.
struct AllanRequest {
  noise::AllanOptions allan;
  noise::NoiseFitOptions fit;
  double start = 0.0;   ///< analyse from this time after the record's start [s]
  double length = 0.0;  ///< this long [s]; 0 = to the end
  /// Rest check: a window of rest_window whose mean rate exceeds rest_threshold is a turn,
  /// and the deviation of a turning record is refused (rad/s, s).
  double rest_threshold = 1.0 * 3.14159265358979323846 / 180.0;
  double rest_window = 1.0;
  /// Instead of refusing a turning record, pool the deviations of its rest intervals
  /// (noise::pool_results), dropping each turn with a window on either side.
  bool rest_only = false;
  /// @return false and the reason in *why if out of range.
  bool is_valid(std::string* why) const;
};

/// The request as JSON, units in the keys: kind, points_per_decade, max_tau_fraction,
/// confidence, start_s, length_s, rest_threshold_deg_s, rest_window_s, rest_only, exact_max_m,
/// decimated_points, min_taus, fit_dominance, fit_min_points.
Json allan_request_json(const AllanRequest& r);
/// The inverse; missing keys keep their defaults. @throws io::InputError naming `origin` and
/// the key for an unknown key, a value of the wrong type, or an invalid request.
AllanRequest allan_request_from_json(const Json& j, const std::string& origin);

/// The result of one analysis.
struct AllanAnalysis {
  std::string source;        ///< file (or "arrays")
  AllanRequest request;      ///< what was asked
  double t_start = 0.0;      ///< start of the first analysed sample's interval [s]
  double duration = 0.0;     ///< analysed length [s] (the rest intervals' sum)
  std::vector<std::pair<double, double>> intervals;  ///< the intervals analysed: start, length [s]
  int skipped_intervals = 0; ///< rest intervals too short for the τ grid, left out
  noise::AllanResult deviation;
  std::array<noise::NoiseFit, noise::kChannels> fit;
  double seconds = 0.0;      ///< compute time [s]
};

/// Analyse a stream sampled every dt; `origin` names it in messages.
/// @throws io::InputError naming `origin` for a record that is too short, NaN, turning, or
///         whose selected interval is empty; std::invalid_argument for an invalid request.
/// `progress`, if given, is called with the samples read so far every 2^20 samples.
AllanAnalysis analyse_allan(imu::SampleSource& source, double dt, const AllanRequest& request,
                            const std::string& origin,
                            const std::function<void(std::int64_t)>& progress = {});
/// Analyse a log file (io::open_imu_log: .imu, .csv, .bin).
AllanAnalysis analyse_allan_log(const std::string& path, const AllanRequest& request,
                                const std::function<void(std::int64_t)>& progress = {});

/// The result as JSON: schema "rinskit.allan/1", tau_s, and per channel adev/adev_low/adev_high
/// in deg/h (gyros) or ug (accelerometers) with `unit`, and `fit` (docs/noise.md).
Json allan_json(const AllanAnalysis& a);
/// The deviations as CSV: tau_s, then per channel the deviation and its interval, unit in the
/// column name.
std::string allan_csv(const AllanAnalysis& a);
/// The fitted noise as an error model (every other term zero): ARW, VRW, RRW, accelerometer
/// random walk and quanta (q = √12·Q), per axis; terms not identified are zero.
imu::ImuErrorModel allan_error_model(const AllanAnalysis& a);
/// The error-model file: allan_error_model's keys, and as comments the terms the format has
/// no key for (the Allan bias instability, which is not a Gauss–Markov σ, and the rate ramp)
/// and the terms the record could not identify.
std::string allan_error_model_text(const AllanAnalysis& a);

}  // namespace rinskit::pipeline
