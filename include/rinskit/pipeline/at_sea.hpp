#pragma once
/// @file
/// At sea: a rotating INS on a ship's voyage (traj/trajectory.hpp, e.g. the built-in
/// "ocean-3d"), simulated with an error model and its noise, navigated from the truth at t = 0
/// in up to three modes at once, on the same simulated samples:
///  - "inertial": the strapdown alone (vertical channel held at the start height);
///  - "damped": the classical damping of the Schuler loop by a velocity log (aid/aided_navigator.hpp,
///    DampingOptions; the log's body velocity with white noise, at the fixes' rate);
///  - "gnss": the aided filter on GNSS fixes (position and velocity, with the antenna's lever arm)
///    with an outage [start, end); inside it a vertical reference (a ship at sea level) holds the
///    free vertical channel.
/// Each mode's horizontal position error against time, the filter's horizontal 1σ (gnss), the
/// maxima, the error at the outage's end, and the heading error at the ends of the scheme's
/// periods (where the turntable is back at its start, so the sawtooth of the rotations is out).
///
/// The base may also be the voyage's start held still ("static") or moored in its sea state
/// ("moored": the first sinusoid of each of the sea's roll, pitch and heading channels): the
/// study of the vehicle's motion on the modulation compares the three (docs/study.md, "At sea").
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::pipeline {

enum class AtSeaMode { kInertial, kDamped, kGnss };
/// "inertial", "damped", "gnss".
const char* at_sea_mode_name(AtSeaMode m);
/// False if the name is none of them.
bool parse_at_sea_mode(const std::string& name, AtSeaMode* out);

enum class AtSeaBase { kVoyage, kStatic, kMoored };
/// "voyage", "static", "moored".
const char* at_sea_base_name(AtSeaBase b);
bool parse_at_sea_base(const std::string& name, AtSeaBase* out);

/// What to run. Times in s, rates in Hz, SI.
struct AtSeaOptions {
  std::string trajectory = "ocean-3d";  ///< a built-in name or a file
  rotation::Scheme scheme;              ///< required (a loaded scheme)
  bool heading_isolation = false;       ///< the outer gimbal takes the vehicle's yaw out (voyage only)
  imu::ImuErrorModel errors = imu::perfect_imu();
  bool noise = true;                    ///< the error model's random terms on
  std::uint64_t seed = 1;               ///< the IMU's noise; the fixes' and the log's are derived from it
  double rate = 20.0;                   ///< IMU samples per second [Hz]
  double duration = 3.0 * 86400.0;      ///< [s], within the trajectory
  std::vector<AtSeaMode> modes = {AtSeaMode::kInertial, AtSeaMode::kDamped, AtSeaMode::kGnss};
  AtSeaBase base = AtSeaBase::kVoyage;  ///< static and moored: inertial mode only
  // GNSS
  double gnss_rate = 1.0;               ///< fixes (and velocity-log readings) per second [Hz]
  double gnss_position_noise = 1.0;     ///< 1σ per ENU axis [m] (simulated and assumed)
  double gnss_velocity_noise = 0.05;    ///< 1σ per axis [m/s]
  Vec3 lever_arm_b = Vec3(0.0, 2.0, 10.0);  ///< antenna from the turntable centre, body frame [m]
  double outage_start = 86400.0;        ///< [s]
  double outage_length = 6.0 * 3600.0;  ///< [s]; 0 = no outage
  /// The filter also estimates the sensor matrices E_g and K_a (30 states): the scheme's rotations
  /// times an unmodelled gyro misalignment move the attitude by arcseconds per rotation, which a
  /// 15-state filter would not expect (its 1σ too small, its bias estimates wrong in an outage).
  bool sensor_matrices = true;
  double vertical_reference_height = 2.0;    ///< 1σ of the sea-level height in the outage [m]
  double vertical_reference_velocity = 1.0;  ///< 1σ of its vertical velocity [m/s]
  // damping
  double velocity_log_noise = 0.05;     ///< 1σ per body axis [m/s]
  double damping_ratio = 0.5;
  // output
  double series_interval = 600.0;       ///< [s] between series points, a whole number of samples
  int samples_per_update = 2;
  /// Throws std::invalid_argument naming the field if invalid.
  void validate() const;
};

/// One mode's outcome.
struct AtSeaModeResult {
  AtSeaMode mode = AtSeaMode::kInertial;
  ErrorStatistics stats;                 ///< checked every second
  double max_abs_heading_error = 0.0;    ///< max |φ_U| [rad]
  double max_period_end_heading_error = 0.0;  ///< max |φ_U| at the ends of the scheme's periods [rad]
  double final_heading_error = 0.0;      ///< φ_U at the end [rad]
  // gnss mode
  std::int64_t fixes = 0;                ///< applied
  double before_outage_max = 0.0;        ///< max horizontal error in the hour before the outage [m]
  double outage_end_error = 0.0;         ///< horizontal error at the outage's end [m]
  double outage_end_sigma = 0.0;         ///< the filter's horizontal 1σ there [m]
  double outage_max = 0.0;               ///< max horizontal error inside the outage [m]
  double after_outage_max = 0.0;         ///< max horizontal error from 10 min after the outage on [m]
  double max_error_to_sigma = 0.0;       ///< max over checks and E, N axes of |error|/1σ
  double max_error_to_sigma_at = 0.0;    ///< when [s]
  // series (AtSeaResult::t)
  std::vector<double> horizontal;        ///< [m]
  std::vector<double> sigma_horizontal;  ///< filter's √(σ_E² + σ_N²) [m] (gnss)
  std::vector<double> heading_error;     ///< φ_U [rad]
};

struct AtSeaResult {
  std::string trajectory;
  double scheme_period = 0.0;            ///< [s]
  std::int64_t samples = 0;
  std::vector<double> t;                 ///< series times [s]
  std::vector<AtSeaModeResult> modes;    ///< in the order asked
};

/// Run it. @throws std::invalid_argument for bad options (AtSeaOptions::validate), io::InputError
/// for an unknown trajectory, rotation::SchemeError if the scheme cannot run on it (heading
/// isolation needs a vertical outer axis), Cancelled if progress returned false.
AtSeaResult run_at_sea(const AtSeaOptions& options, const ProgressFn& progress = {});

/// The result as a document (rinskit.at-sea/1, docs/results.md): the run's definition, per mode ("modes": {name: ...}) the maxima of
/// error_statistics_json and the heading and outage keys, and with_series the "series"
/// {"t_s", name: {"horizontal_m", "heading_error_arcsec", "sigma_horizontal_m" (gnss)}}.
Json at_sea_json(const AtSeaOptions& options, const AtSeaResult& result, bool with_series);

}  // namespace rinskit::pipeline
