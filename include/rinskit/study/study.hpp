#pragma once
/// @file
/// A study: the same IMU, site and seeds through every analysis for each candidate scheme.
/// A study file (TOML, docs/study.md) names the candidate schemes, the error model, the site,
/// the timing, the durations and rate, the seeds and Monte Carlo count, and which sections to
/// run. plan_study() turns it into independent jobs, each a JSON spec (study/job.hpp) that runs
/// the same in this process, in a child process or on a Dask worker.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"
#include <nlohmann/json.hpp>  // specs are held by value

#include "rinskit/pipeline/json.hpp"

namespace rinskit::study {

using pipeline::Json;

/// The sections a study may run.
inline constexpr const char* kSections[] = {"modulation",    "misalignment", "observability", "navigation",
                                            "dwell_sweep",   "error_terms",  "monte_carlo",   "real_data",
                                            "noise",         "calibration",   "calibration_monte_carlo",       "calibrate_navigate",
                                            "recalibration", "psins_record", "at_sea", "calibration_at_sea", "paper"};
/// Sections left out when a study file names none: the built-in comparisons ("paper") and the
/// long voyages ("at_sea" and "calibration_at_sea", a minute or more of CPU each).
inline constexpr const char* kOptInSections[] = {"at_sea", "calibration_at_sea", "paper"};

/// An alignment window of a recording [s].
struct RecordWindow {
  double start = 0.0, length = 300.0, coarse = 60.0;
};

/// A study as the file states it, SI inside.
struct StudyConfig {
  std::string name;                    ///< "paper" for the built-in, else the file's stem
  std::string title;
  std::string origin;                  ///< the file (for messages), "builtin:NAME" for a built-in
  std::vector<std::string> schemes;    ///< candidate schemes: built-in names or files (resolved)
  std::string errors = "fan2021-table6";
  std::vector<std::string> sections;   ///< in kSections order
  double latitude = 34.0 * units::deg, longitude = 0.0, height = 0.0;  ///< [rad, rad, m]
  std::optional<double> dwell, turn_rate, turn_acceleration;  ///< timing overrides [s, rad/s, rad/s²]
  // navigation, dwell sweep, error terms, Monte Carlo
  std::vector<std::string> navigation_schemes;  ///< empty = all
  double duration = 3.0 * 86400.0;     ///< [s]
  double rate = 100.0;                 ///< [Hz]
  std::string init = "truth";
  double series_interval = 100.0;      ///< [s] between series points of the navigation runs
  std::vector<double> dwells = {10, 30, 60, 90, 300};  ///< [s]
  std::vector<std::string> dwell_schemes;        ///< empty = navigation schemes less "none"
  std::vector<std::string> terms = {"gyro.bias", "gyro.scale_factor", "gyro.misalignment", "accel.bias"};
  int runs = 20;                       ///< Monte Carlo runs per scheme (seeds first_seed…)
  std::uint64_t first_seed = 1;
  std::vector<std::string> monte_carlo_schemes;  ///< empty = navigation schemes less "none"
  /// Seeds run side by side in one Monte Carlo job, on one truth (the last job takes the rest):
  /// fewer, longer jobs for a faster study; more jobs to spread over more workers.
  int seeds_per_job = 10;
  // misalignment (Fig. 3)
  double misalignment_duration = 3600.0, misalignment_interval = 1.0;  ///< [s]
  double gyro_misalignment = 5.0 * units::arcsec;               ///< on all six off-diagonal terms [rad]
  // observability
  double observability_latitude = 28.2 * units::deg;        ///< [rad]
  std::optional<double> gravity;       ///< [m/s²]
  int observability_sequences = 48;    ///< run each scheme on to this many sequences (Table 5 uses 48)
  // real data
  std::vector<std::string> records;    ///< resolved paths
  std::vector<RecordWindow> windows = {RecordWindow{}};
  bool records_optional = false;       ///< skip a missing recording instead of failing
  // noise: the Allan deviation of each real-data record, beside the error model's noise
  int noise_points_per_decade = 10;    ///< cluster times per decade of tau
  bool noise_rest_only = false;        ///< pool the rest intervals of a turning record
  // calibration (Table 7, Fig. 8, 1σ against duration): a simulated record of each scheme
  // after a static start, with the true errors of an error model and its noise
  std::string calibration_errors = "fan2021-table7";  ///< the true errors
  std::vector<std::string> calibration_schemes;       ///< empty = the candidates but "none"
  double calibration_static_start = 300.0;            ///< [s] at rest before the scheme starts
  double calibration_duration = 3600.0;               ///< [s] of the scheme after the static start
  double quick_calibration_duration = 3600.0;         ///< [s] with --quick
  std::vector<double> calibration_durations = {3600.0, 7200.0, 8 * 3600.0, 24 * 3600.0};  ///< [s], 1σ sweep
  std::vector<double> quick_calibration_durations = {3600.0, 7200.0};                      ///< [s]
  std::vector<std::string> calibration_duration_schemes;  ///< empty = the calibration schemes
  // calibration Monte Carlo: the calibration's record over seeds first_seed …
  std::vector<std::string> calibration_mc_schemes;    ///< empty = the calibration duration schemes
  int calibration_mc_runs = 50;
  int quick_calibration_mc_runs = 8;
  /// (calibration scheme, navigation scheme) pairs: the paper's three experiments by default.
  /// The calibration record is the calibration section's; the navigation runs the navigation
  /// section's duration with the calibration's true errors and noise.
  std::vector<std::pair<std::string, std::string>> calibrate_navigate = {
      {"cal18", "yuan16"}, {"cal18", "fan48"}, {"fan48", "fan48"}};
  /// Noise on the navigation runs (the calibration record always has it): off by default, since
  /// over days the gyro's angle random walk, not what the calibration left, decides the error.
  bool calibrate_navigate_noise = false;
  // re-calibration on a running scheme after the IMU's errors step
  std::string recalibration_scheme = "fan48";
  double recalibration_duration = 3 * 86400.0, quick_recalibration_duration = 8 * 3600.0;  ///< [s]
  double recalibration_change_at = 86400.0, quick_recalibration_change_at = 7200.0;        ///< [s]
  double recalibration_delay = 3600.0;                 ///< [s] from the step to the window's start
  double recalibration_window = 7200.0, quick_recalibration_window = 1800.0;              ///< [s]
  Vec3 gyro_bias_step = Vec3::Constant(0.01 * units::deg_per_h);  ///< [rad/s]
  Vec3 gyro_scale_factor_step = Vec3::Constant(10.0 * units::ppm);  ///< [ratio]
  Vec3 accel_bias_step = Vec3::Constant(20.0 * units::ug);          ///< [m/s²]
  Vec3 accel_scale_factor_step = Vec3::Zero();                     ///< [ratio]
  bool recalibration_noise = false;  ///< noise on the whole run (the re-calibration's window too)
  // a record made by another tool: a folder with imu.bin, truth_psins.csv, estimate_psins.csv
  std::string psins_record;                            ///< resolved folder; empty = none
  double psins_latitude = 34.0 * units::deg, psins_longitude = 108.9 * units::deg, psins_height = 380.0;
  double psins_seconds = 264.0;                        ///< PSINS's own wall time on it [s]
  bool psins_optional = false;
  // at sea (docs/study.md, "At sea"): the voyage with the error model and its noise in each
  // mode, and the vehicle's motion on the modulation (only the gyro scale factor and asymmetry,
  // without noise, on each base)
  std::vector<std::string> at_sea_schemes = {"yuan16", "fan48"};
  std::string at_sea_trajectory = "ocean-3d";
  double at_sea_duration = 3.0 * 86400.0, quick_at_sea_duration = 6.0 * 3600.0;  ///< [s]
  double at_sea_rate = 20.0;                                ///< [Hz]
  std::vector<std::string> at_sea_modes = {"inertial", "damped", "gnss"};
  double at_sea_outage_start = 86400.0, at_sea_outage_length = 6.0 * 3600.0;  ///< [s] (--quick: scaled with the duration)
  double at_sea_series_interval = 600.0;                    ///< [s]
  double at_sea_gnss_position_noise = 1.0, at_sea_gnss_velocity_noise = 0.05;  ///< [m, m/s]
  Vec3 at_sea_lever_arm = Vec3(0.0, 2.0, 10.0);            ///< antenna, body frame [m]
  double at_sea_velocity_log_noise = 0.05;                  ///< [m/s]
  std::vector<std::string> at_sea_effect_bases = {"static", "moored", "voyage", "voyage_isolated"};
  std::vector<std::string> at_sea_effect_terms = {"gyro.scale_factor", "gyro.asymmetry"};  ///< one run per term
  std::optional<double> at_sea_effect_scale_factor;         ///< [ratio]; default: the error model's
  double at_sea_effect_asymmetry = 1.0 * units::ppm;        ///< [ratio]
  std::optional<double> at_sea_effect_duration;             ///< [s]; default: the voyage's duration
  // calibration at sea (docs/study.md, "Calibration at sea"): each scheme calibrated in service
  // on the voyage (GNSS fixes, the calibration section's true errors with noise) after each
  // duration, beside the bench calibration of the same scheme and length; and continuous
  // re-calibration at sea, the IMU's errors stepping part-way, the fixes stopping for a coast
  std::vector<std::string> calibration_at_sea_schemes = {"fan48", "cal18", "yuan16"};
  std::string calibration_at_sea_trajectory = "ocean-3d";
  std::vector<double> calibration_at_sea_durations = {8 * 3600.0, 24 * 3600.0};  ///< [s] after the static start
  std::vector<double> quick_calibration_at_sea_durations = {1800.0, 3600.0};      ///< [s]
  double calibration_at_sea_rate = 20.0;                                          ///< [Hz], sea and bench
  double calibration_at_sea_gnss_position_noise = 1.0, calibration_at_sea_gnss_velocity_noise = 0.05;  ///< [m, m/s]
  std::string sea_recalibration_scheme = "fan48";
  double sea_recalibration_duration = 24 * 3600.0, quick_sea_recalibration_duration = 2 * 3600.0;  ///< [s]
  double sea_recalibration_change_at = 8 * 3600.0;  ///< [s] (--quick: scaled with the duration)
  double sea_recalibration_coast = 2 * 3600.0;      ///< [s] without fixes at the end (--quick: scaled)
  Vec3 sea_gyro_bias_step = Vec3(0.05 * units::deg_per_h, 0.0, 0.0);    ///< [rad/s]
  Vec3 sea_gyro_scale_factor_step = Vec3(0.0, 0.0, 30.0 * units::ppm);  ///< [ratio]
  Vec3 sea_accel_bias_step = Vec3(0.0, 50.0 * units::ug, 0.0);          ///< [m/s²]
  Vec3 sea_accel_scale_factor_step = Vec3(30.0 * units::ppm, 0.0, 0.0);  ///< [ratio]
  // quick: replaces the durations and counts above with --quick
  double quick_duration = 6.0 * 3600.0;
  int quick_runs = 4;
  /// Built-in study names.
  static std::vector<std::string> builtin_names();
};

/// Parse study text; relative scheme, error-model and record paths are taken relative to the
/// file's folder (records also relative to the repository's data for a built-in).
/// @throws io::InputError naming the file, line and field (unknown keys, bare numbers, unknown
///         sections).
StudyConfig parse_study(const std::string& text, const std::string& origin);
/// A built-in study by name ("paper"), or else a study file. @throws io::InputError.
StudyConfig load_study(const std::string& name_or_path);

/// Check what the jobs will need before any runs: every scheme and the error model load, the
/// timing fits each scheme's turntable, the recordings exist. @throws io::InputError.
void check_study(const StudyConfig& study);

/// The jobs of a study, in a fixed order with unique ids. quick shortens durations and counts.
/// @throws io::InputError as check_study.
std::vector<Json> plan_study(const StudyConfig& study, bool quick);

/// The study's definition as JSON (the "study" object of results.json).
Json study_json(const StudyConfig& study, bool quick);
/// The same as a document of its own (OUT/study.json, rinskit.study).
Json study_document(const StudyConfig& study, bool quick);

}  // namespace rinskit::study
