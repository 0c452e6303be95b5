#pragma once
/// @file
/// Every result of the pipelines as JSON, in one place, so that the command line, the study,
/// the report and Python print the same keys. Keys carry their unit (`_deg`, `_arcsec`,
/// `_mps`, `_m`, `_nmi`, `_s`); values are in that unit. Every document starts with "schema"
/// and "rinskit_version" (document(), io/documents.hpp); one embedded in another loses them.
#include <nlohmann/json_fwd.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/io/documents.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/pipeline/calibration_experiments.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/simulated_run.hpp"

namespace rinskit::pipeline {

/// Key order is insertion order, as written below.
using Json = nlohmann::ordered_json;

/// {"schema": "rinskit.NAME/VERSION", "rinskit_version": "0.2.0"}: the first keys of a document.
Json document(const io::DocumentSchema& schema);
/// A document embedded in another: without its header (the outer document has one).
Json embedded(Json document);
/// The schema id of a document ("" if it has none).
std::string schema_of(const Json& document);

/// {"E": x, "N": y, "U": z} scaled by 1/unit.
Json enu_json(const Vec3& v, double unit = 1.0);

/// The maxima: max_abs_velocity_error_mps {E,N,U}, max_horizontal_position_error_m and _nmi,
/// final_horizontal_position_error_m, max_attitude_error_arcsec, max_abs_misalignment_arcsec.
Json error_statistics_json(const ErrorStatistics& s);

/// A simulated run's alignment (pitch/roll/heading with 1σ, errors against the truth).
Json run_alignment_json(const RunAlignment& a);

/// The summary of `rinskit run`: the run's definition, then the maxima and the alignment.
Json simulated_run_json(const io::ResolvedRun& run, const SimulatedRunResult& r);

/// Mean, sample standard deviation (n − 1), minimum and maximum of values, and their count.
struct Moments {
  double mean = 0, sd = 0, min = 0, max = 0;
  std::size_t n = 0;
};
Moments moments(const std::vector<double>& values);
/// {mean, sd, min, max, n, values}, or null for no value.
Json moments_json(const std::vector<double>& values);

/// `rinskit run --monte-carlo` (rinskit.run-monte-carlo): the run's definition (as
/// simulated_run_json's, without the seed), `seeds`, `runs` (run k: seed seeds[k]'s
/// simulated_run_json without its header and "command") and `statistics` over the runs:
/// moments_json of max_horizontal_position_error_nmi, final_horizontal_position_error_m,
/// max_attitude_error_arcsec and max_abs_velocity_error_mps {E, N, U}.
Json run_monte_carlo_json(const io::ResolvedRun& run, const std::vector<std::uint64_t>& seeds,
                          const std::vector<SimulatedRunResult>& results);

/// What `rinskit simulate` wrote, for its summary.
struct SimulationOutputs {
  std::string out, truth;            ///< the IMU log and the truth CSV ("" if not written)
  std::int64_t truth_every_samples = 1;
  double wall_time = 0.0;            ///< [s]
};
/// `rinskit simulate --summary` (rinskit.simulation): the run's definition, the error terms
/// that act (`active`), the scheme's period [s], what was written and how fast.
Json simulation_json(const io::ResolvedRun& run, std::uint32_t active, double scheme_period,
                     const SimulationOutputs& outputs);

/// `rinskit align --json`: attitude with 1σ, biases, window end; `error` against a truth.
Json window_alignment_json(const WindowAlignment& a, const std::optional<Vec3>& error);

/// `rinskit navigate --summary`.
Json log_navigation_json(const LogNavigationResult& r);

/// `rinskit scheme analyze --json` (keys in docs/modulation.md).
Json modulation_json(const analysis::ModulationReport& r, const rotation::Scheme& s);

/// `rinskit observability --json` for one scheme; with_series adds the covariance analysis's
/// σ over time per state (for plots).
Json observability_json(const ObservabilitySettings& c, const ObservabilityReport& r, bool with_series = false);

/// `calibrate_then_navigate` (the paper's experiments a-c): the calibration, the navigation's
/// definition, the maxima with and without the calibration, and optionally the series.
Json calibrate_navigate_json(const CalibrateNavigateResult& r, const io::ResolvedRun& navigation,
                             const std::string& calibration_scheme, bool with_series);
/// The re-calibration experiment: its times, the re-calibration, the three systems' maxima after
/// the window (A: none, B: re-calibrated, C: reset with the old values), optionally the series.
Json recalibration_json(const RecalibrationResult& r, const RecalibrationSpec& s, bool with_series);

/// `rinskit calibrate --json` (rinskit.calibration): schema, states (names in order), estimates,
/// sigma and units (keyed by state name, in the calibration file's units), passes, reference,
/// options, record, static start, site, gravity, timing; with a truth (a simulated record's
/// errors) also "truth_errors" (its name), "truth" and "errors_against_truth" (estimate − truth),
/// in the same units. The one writer of a calibration's JSON (command, study, Python).
Json calibration_json(const calib::CalibrationResult& r, const std::string& scheme,
                      const imu::ImuErrorModel* truth = nullptr);
/// Each sensor state's true value in the layout's form and unit, keyed by state name.
Json calibration_truth_json(const imu::ImuErrorModel& truth, const filter::StateLayout& layout);

/// A calibration Monte Carlo (rinskit.calibration-monte-carlo): runs, NEES (mean, 95% bounds,
/// per run), and per sensor state its truth, mean error, spread of the error and mean 1σ.
Json monte_carlo_json(const calib::MonteCarloResult& r);

/// A run configuration as JSON (SI values in keys with their unit) and back.
/// @throws io::InputError (origin `origin`) for a missing or mistyped key.
Json run_config_json(const io::RunConfig& c);
io::RunConfig run_config_from_json(const Json& j, const std::string& origin);

}  // namespace rinskit::pipeline
