#pragma once
/// @file
/// Strapdown navigation of an IMU log (`rinskit navigate`), compared with a truth file or,
/// without one, with a static start (the start position, zero velocity and the body attitude
/// at the start of the navigation). The initial state comes from an alignment window of the
/// log or from the truth (or the log header). Streams: nothing is held per sample.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "rinskit/aid/aided_navigator.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/default_noise.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::pipeline {

/// External aiding of a log navigation (docs/aiding.md): GNSS fixes and a velocity log through
/// the aided filter (aid/aided_navigator.hpp), or the classical damping by the log's velocity.
struct LogAidingOptions {
  std::string gnss;                  ///< GNSS fix file (io::GnssReader); empty: none
  /// Or fixes in memory (a simulation's, traj::simulate_fixes, with velocity), in time order,
  /// of an antenna at gnss_lever_arm_b [m, body frame]; used when gnss is empty.
  std::vector<traj::GnssFix> gnss_fixes;
  Vec3 gnss_lever_arm_b = Vec3::Zero();
  double gnss_position_noise = 1.0;  ///< 1σ of a fix's position per ENU axis [m], > 0
  double gnss_velocity_noise = 0.05; ///< 1σ of a fix's velocity per axis [m/s], > 0
  std::string velocity_log;          ///< body-frame velocity log (io::VelocityLogReader); empty: none
  double velocity_log_noise = 0.05;  ///< 1σ per axis [m/s], > 0
  bool velocity_log_states = false;  ///< estimate the log's scale factor and misalignment
  bool sensor_matrices = false;      ///< estimate E_g and K_a besides the biases
  bool damping = false;              ///< damp by the velocity log instead of the filter
  aid::DampingOptions damping_options;
  bool smooth = false;               ///< RTS smoother: the CSV and statistics are the smoothed solution
  /// Intervals [start, end) [s, log time] in which the vehicle is known to rest: a
  /// zero-velocity update once per filter interval inside them, of 1σ zero_velocity_noise.
  std::vector<std::pair<double, double>> zero_velocity;
  double zero_velocity_noise = 0.01;  ///< [m/s], > 0
  double filter_interval = 1.0;      ///< [s]
  /// The IMU's white noise and random walks driving the filter: rinskit calibrate's defaults,
  /// 0.002 deg/√h and 5 µg/√Hz (--noise-model replaces them).
  aid::AidedNoise noise = {imu::kDefaultAngleRandomWalk, imu::kDefaultVelocityRandomWalk, 0.0, 0.0};
  /// The filter's prior 1σ; its attitude is replaced by the alignment's covariance (init
  /// "align") or by 5″, 5″, 30″ (init "truth").
  aid::InitialSigmas initial;
  /// 1σ of the vertical reference applied with a held vertical channel and no GNSS [m], [m/s].
  double vertical_reference_height = 1.0, vertical_reference_velocity = 0.1;
  /// Aiding of any kind is asked for.
  bool active() const {
    return has_gnss() || !velocity_log.empty() || damping || !zero_velocity.empty();
  }
  bool has_gnss() const { return !gnss.empty() || !gnss_fixes.empty(); }
};

/// An alignment on the move (init "gnss").
struct MotionAlignmentSummary {
  double t_start = 0.0, t_end = 0.0;  ///< the window [s]
  int pairs = 0;                      ///< fixes matched after the first
  double conditioning = 0.0;          ///< second singular value over the first (heading's observability)
  double residual = 0.0;              ///< RMS misfit of the velocity vectors [m/s]
  Vec3 sigma = Vec3::Zero();          ///< the fit's 1σ about E, N, U [rad]
  Vec3 att = Vec3::Zero();            ///< body pitch, roll, yaw at the window end [rad]
};

/// What the aiding did.
struct LogAidingSummary {
  std::int64_t gnss_fixes = 0, velocity_log_samples = 0;  ///< read and applied (or rejected)
  std::int64_t zero_velocity_updates = 0;
  std::int64_t updates = 0, rejected = 0;                 ///< filter measurement updates
  /// The longest interval without a fix inside the navigation [s] and where it starts [s]
  /// (an outage: the navigation coasts on the IMU there).
  double longest_gnss_gap = 0.0, longest_gnss_gap_start = 0.0;
  bool damping = false, smoothed = false;
  aid::SensorEstimate sensors;   ///< at the end (forward filter)
  Vec<9> sigma = Vec<9>::Zero(); ///< 1σ at the end: φ [rad], δv [m/s], position ENU [m]
  std::vector<std::string> states;  ///< the filter's state names
  /// Every state at the end (the forward filter): the sensor rows the compensation, SI, and the
  /// 1σ of each (the square roots of P's diagonal).
  std::vector<double> state_estimate, state_sigma;
  std::vector<double> state_covariance;  ///< P at the end, row-major (n × n)
  std::size_t smoother_epochs = 0, smoother_bytes_per_epoch = 0;
  ErrorStatistics forward;       ///< with --smooth: the forward filter's errors (stats holds the smoothed)
};

/// How a log is navigated.
struct LogNavigationOptions {
  /// "align" (a static alignment over the window below), "truth", or "gnss" (an alignment on
  /// the move over the same window by the fixes' velocities, aid/motion_alignment.hpp)
  std::string init = "align";
  AlignWindowOptions align;         ///< its samples_per_update also sets the navigator's
  nav::VerticalChannel vertical = nav::VerticalChannel::kHold;
  double output_interval = 1.0;     ///< [s] between epochs given to the sink, > 0
  /// A surveyed gravity at the start [m/s²]: WGS-84 normal gravity shifted by the difference
  /// there (its variation with latitude and height kept). Empty: normal gravity.
  std::optional<double> gravity;
  LogAidingOptions aiding;
  /// @throws io::InputError (origin "navigation options", field = member name) if invalid.
  void validate() const;
};

/// What a log navigation found.
struct LogNavigationResult {
  ErrorStatistics stats;              ///< 1 Hz without a truth; every truth row with one
  bool against_truth = false;
  std::string init;
  int samples_per_update = 2;
  nav::VerticalChannel vertical = nav::VerticalChannel::kHold;
  double duration = 0.0;              ///< navigated time [s]
  nav::NavState final_state;
  std::optional<WindowAlignment> alignment;  ///< with init "align"
  std::optional<LogAidingSummary> aiding;    ///< with aiding
  std::optional<MotionAlignmentSummary> motion_alignment;  ///< with init "gnss"
  double gravity = 0.0;                      ///< gravity at the start used [m/s²]
};

/// Navigate `log` (at its start) to its end.
/// @param origin  the log's name for messages
/// @param truth   a truth to compare with, or nullptr (then a static start is the reference)
/// @param sink    receives the first epoch and then one every output_interval (may be empty)
/// @throws io::InputError for bad options, a malformed log or truth, or a missing initial state;
///         Cancelled if progress returned false.
LogNavigationResult navigate_log(io::ImuReader& log, const std::string& origin, const earth::Geodetic& site,
                                 const GimbalAttitude& gimbal, io::TruthCsvReader* truth,
                                 const LogNavigationOptions& options, const EpochSink& sink = {},
                                 const ProgressFn& progress = {});

/// The aiding request (Python, study jobs and the command line alike; docs/aiding.md): a JSON
/// object whose keys, each in SI with its unit in the name, set o's aiding, vertical channel
/// and gravity: gnss, gnss_position_noise_m, gnss_velocity_noise_mps, velocity_log,
/// velocity_log_noise_mps, velocity_log_states, sensor_matrices, damping, damping_ratio, smooth,
/// filter_interval_s, noise_model (an error model's name or file), vertical (default: free
/// with gnss, else hold), gravity_m_s2, zero_velocity_s ([[start, end], ...]),
/// zero_velocity_noise_mps.
/// @throws io::InputError (origin, field = the key) for an unknown key or a bad value.
void apply_aiding_request(const nlohmann::ordered_json& request, const std::string& origin, LogNavigationOptions* o);

/// "hold", "damped", "free" ↔ VerticalChannel. @throws io::InputError (field "vertical").
nav::VerticalChannel parse_vertical_channel(const std::string& name);
const char* vertical_channel_name(nav::VerticalChannel v);

}  // namespace rinskit::pipeline
