#pragma once
/// @file
/// Systematic self-calibration of a rotating IMU on a static base, as one library call:
/// find the static start → per pass: compensate the raw record with the estimates so far,
/// align on the static start, run the calibration filter (calib/calibration_filter.hpp) over
/// the whole record with zero-velocity (and known-position) measurements while the IMU
/// rests, feed the sensor estimates back → until the corrections fall below a tolerance.
/// The result states the sensor's errors in the error model's sign (imu/error_model.hpp):
/// compensation (imu/compensation.hpp) removes them. docs/calibration.md.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/calib/calibration_filter.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/imu/default_noise.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/rest_detector.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"

namespace rinskit::calib {

/// Bad input found before or during a calibration (no static start, the IMU never rests, a
/// site missing, a filter that diverges). what() is the whole message for the user.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A record that can be read more than once: every call gives a fresh stream from its start.
using RecordOpener = std::function<std::unique_ptr<imu::SampleSource>()>;

/// What the caller knows of the record.
struct RecordInfo {
  std::string name;  ///< file name or a description, for messages and the result
  double dt = 0.0;   ///< sampling interval [s]
  double t0 = 0.0;   ///< start of the first sample's interval [s]
};

/// Prior 1σ of the states at the start of every pass, centred on the estimates so far, SI.
/// Defaults: those of the field's calibration filter for a navigation-grade IMU (bounds on
/// what an uncalibrated IMU may have, not a belief that the errors are small).
struct PriorSigma {
  double tilt = 0.1 * units::deg;            ///< φ_E, φ_N after the alignment
  double heading = 1.0 * units::deg;         ///< φ_U
  double velocity = 0.1;                     ///< [m/s]
  /// [m] per axis (δL, δλ as angles of this arc). The navigator starts at the known site, so
  /// this is how well the site (its height above all) is known: a height error δh changes
  /// gravity by 2g·δh/R, which the filter cannot tell from a common accelerometer scale factor.
  double position = 0.1;
  double gyro_bias = 0.1 * units::deg_per_h;
  double accel_bias = 1000.0 * units::ug;
  double scale_factor = 100.0 * units::ppm;
  double misalignment = 100.0 * units::arcsec;
  double nonlinearity = 100.0 * units::ug_per_g2;
  double lever_arm = 0.1;                    ///< [m]
  double time_offset = 0.01;                 ///< [s]
};

/// Everything a calibration run can be told. Defaults suit a navigation-grade RLG IMU on a
/// static turntable sampled at 100-200 Hz.
struct CalibrationOptions {
  filter::LayoutOptions states;                ///< reference triad and optional states
  std::optional<earth::Geodetic> site;         ///< required: rad, rad, m
  double gravity = 0.0;                        ///< local gravity [m/s²]; 0 = WGS-84 normal gravity
  /// The static start: [begin, end) in seconds from the record's first sample; end < 0 means
  /// detect the end: one detection window before the first turn the rest detector finds.
  double static_begin = 0.0;
  double static_end = -1.0;
  double min_static = 30.0;                    ///< shortest static start accepted [s]
  double coarse_time = 30.0;                   ///< coarse-alignment part of the static start [s]
  /// Zero-velocity measurements: a measurement interval counts as at rest when |mean ω| is
  /// below Earth rate plus this [rad/s] (a turntable's dwells; the static start is found by
  /// the rest detector below).
  double rest_threshold = 20.0 * units::deg_per_h;
  /// Where the static start ends (imu/rest_detector.hpp): shaking passes, turning does not.
  imu::RestDetectorOptions rest_detector;
  std::optional<Mat3> initial_attitude;        ///< C_n_p at static_begin: skip the alignment
  double measurement_interval = 1.0;           ///< [s], a multiple of the strapdown update
  bool measure_position = false;               ///< also measure the known position
  bool measure_while_turning = false;          ///< false: only while the IMU rests
  /// Zero-velocity measurement 1σ [m/s]: how still the IMU really is (a lab turntable on a
  /// floor: 1e-5 to 1e-4 m/s; PSINS takes 0.01). Simulations are consistent with 1e-4 m/s.
  double velocity_noise = 1e-4;
  double position_noise = 0.1;                 ///< known-position measurement 1σ [m]
  FilterNoise noise{imu::kDefaultAngleRandomWalk, imu::kDefaultVelocityRandomWalk, 0.0, 0.0};
  PriorSigma prior;
  int max_passes = 5;                          ///< at most this many passes
  int min_passes = 1;                          ///< at least this many (e.g. = max to force)
  /// Stop when every sensor state's correction in a pass is below this fraction of its 1σ.
  double tolerance = 0.01;
  int samples_per_update = 2;                  ///< strapdown samples per update
  Propagation propagation = Propagation::kFast;
  double curve_interval = 10.0;                ///< convergence series step [s]; 0 = none
  /// The run stops when the NIS of this many consecutive updates exceeds divergence_nis.
  double divergence_nis = 1e4;
  int divergence_count = 30;
  /// The record is read (or simulated) once and held in memory for the passes when it takes at
  /// most this many bytes (80 per sample: 512 MiB holds 18.6 h at 100 Hz); a longer record is
  /// read again from its source for each pass. 0: always read again. The result is the same.
  std::size_t record_memory = std::size_t{512} << 20;
  /// Called now and then with the fraction of the work done (0..1); may be empty.
  std::function<void(double)> progress;
};

/// One pass.
struct PassSummary {
  int pass = 0;                   ///< 1-based
  double correction = 0.0;        ///< max over sensor states of |correction| / σ
  std::string largest;            ///< the state with that largest relative correction
  Vec3 attitude = Vec3::Zero();   ///< aligned IMU attitude: pitch, roll, yaw of C_n_p [rad]
  int measurements = 0;           ///< measurement updates
  double mean_nis = 0.0;          ///< mean NIS per measurement row (≈ 1 for a consistent filter)
  double seconds = 0.0;           ///< wall time
};

/// Estimates and 1σ of every state over the last pass (SI, state coordinates: the sensor
/// states as calibration values, the navigation states as the filter's estimate then).
struct ConvergenceCurves {
  std::vector<double> t;               ///< [s] from the record's start
  std::vector<LayoutVec> estimate;
  std::vector<LayoutVec> sigma;
};

struct CalibrationResult {
  StateLayout layout;
  imu::ImuErrorModel calibration;  ///< the sensor's errors (what compensation removes)
  LayoutVec estimate;              ///< every state, SI (sensor states: the calibration values)
  LayoutVec sigma;                 ///< 1σ, SI
  LayoutMat covariance;            ///< of the last pass
  std::vector<PassSummary> passes;
  ConvergenceCurves curves;        ///< of the last pass
  /// The last pass's navigator at the end of the record: attitude, velocity and position held
  /// by the zero-velocity measurements (a system can navigate on from it).
  nav::NavState final_state;
  bool converged = false;          ///< the last correction fell below the tolerance
  double static_begin = 0.0, static_end = 0.0;  ///< the static start used [s]
  std::int64_t samples = 0;        ///< samples per pass
  double duration = 0.0;           ///< record length [s]
  double seconds = 0.0;            ///< wall time, all passes
  RecordInfo record;
  CalibrationOptions options;      ///< as used (gravity resolved)
};

/// Calibrate a record. @throws CalibrationError for a missing site, no static start, an IMU
/// that never rests, a diverging filter, a record too short; InputError from the reader.
CalibrationResult calibrate(const RecordOpener& open, const RecordInfo& info, const CalibrationOptions& options);

// ---- Many records on one covariance (a Monte Carlo's seeds) --------------------------------

/// Records read side by side: sample k of every record at once.
class SampleBank {
 public:
  virtual ~SampleBank() = default;
  /// The next sample of every record, out[0 .. records); false at the end (they end together).
  virtual bool next(imu::ImuSample* out) = 0;
};

/// Records of one sampling and length that differ only in what the filter's model does not
/// hold (a Monte Carlo's noise seeds of one simulation), read side by side.
struct RecordBatch {
  std::vector<RecordInfo> info;       ///< per record; the same dt and t0
  std::int64_t samples = 0;           ///< samples in every record
  std::function<std::unique_ptr<SampleBank>()> open_all;  ///< all records from their start
};

/// What the records of a batch did differently.
struct BatchSummary {
  int passes = 0;               ///< passes run (the most any record needed)
  /// The latest time into a pass [s] at which a record took record 0's covariance, and the
  /// record-passes that kept their own to the end (their covariance never came within the tolerance).
  double latest_share = 0.0;
  int own_to_end = 0;
  /// Measurement windows (over all passes and records) that a record judged at rest and
  /// record 0 not, or the reverse: all records are measured when record 0 rests.
  int rest_disagreements = 0;
};

/// A record of a batch failed (record() counts from 0); what() is calibrate()'s message.
class BatchRecordError : public CalibrationError {
 public:
  BatchRecordError(int record, const std::string& what) : CalibrationError(what), record_(record) {}
  int record() const { return record_; }

 private:
  int record_;
};

/// Calibrate a batch of records on one covariance (docs/calibration.md, "One covariance for
/// many seeds"). The records are read side by side for everything: the static start's end
/// (each record's own), the alignments and the passes. Record 0 drives the filter: its rests decide the measurement epochs, and its
/// result is bit for bit calibrate()'s. Every other record has its own alignment, compensation,
/// navigator and state. It starts each pass with a filter of its own, and once that filter's
/// covariance is within share_tolerance of record 0's (|P_ii/P0_ii − 1| for every state, after
/// an update) it drops it and carries on with record 0's covariance and gains, its state
/// propagated with its own samples' terms. Its 1σ and covariance are then record 0's. (Before the
/// first rotations the covariance of the states a static IMU cannot separate depends on each
/// record's noise, by tens of percent: sharing it then would move the estimates by a good part
/// of their 1σ.) Each record stops at its own convergence; record 0 runs on while any other does.
/// With one record this is calibrate().
/// @throws BatchRecordError for the record that failed (as calibrate() would for it alone),
///         std::invalid_argument for an inconsistent batch or a shared kExact propagation.
std::vector<CalibrationResult> calibrate_batch(const RecordBatch& batch, const CalibrationOptions& options,
                                               BatchSummary* summary = nullptr, double share_tolerance = 1e-3);

/// The filter's process noise from an error model's random walks (the largest axis of each):
/// what `calibrate --noise-model` and a job's "noise_model" set.
FilterNoise filter_noise_of(const imu::ImuErrorModel& model);

// ---- Pieces, exposed for tests, the CLI and the studies ----------------------------------

/// Where the static start of a record ends [s from its first sample]: the rest detector's end of
/// the rest that starts at `begin` (it looks 30 min ahead), less one detection window (a
/// guard: the alignment uses none of a turn's soft start). @throws CalibrationError if the IMU
/// turns from `begin` on, never rests, never turns, or the record is shorter than a window.
double detect_static_end(imu::SampleSource& src, const RecordInfo& info, double begin,
                         const imu::RestDetectorOptions& rest = {});

/// The sensor states of `cal` in `layout` (navigation states zero).
LayoutVec sensor_states(const imu::ImuErrorModel& cal, const StateLayout& layout);
/// Compose a pass's correction dx (residual errors after compensation with *cal) into *cal:
/// (I + E) ← (I + E)(I + δE), ε ← ε + (I + E_old)·δε, likewise K_a and ∇; K2, lever arms and
/// τ add. Enables the terms the layout estimates in cal->mask.
void apply_correction(const StateLayout& layout, const LayoutVec& dx, imu::ImuErrorModel* cal);

/// The same IMU described in the form a layout estimates: the frame p turned (exactly, by
/// the LQ decomposition) so that the reference triad's matrix is lower triangular, lever arms
/// turned with it and taken relative to the reference accelerometer. Biases, nonlinearity
/// and time offset do not change. Compare a truth with an estimate only in this form.
imu::ImuErrorModel in_layout_form(const imu::ImuErrorModel& truth, const filter::LayoutOptions& layout);

/// The worst error of each group of parameters of an estimate against a truth, both taken in
/// the layout's form (in_layout_form), SI: what a comparison of calibrations reports.
struct GroupErrors {
  double gyro_scale_factor = 0.0, gyro_misalignment = 0.0;    ///< [ratio], [rad]
  double accel_scale_factor = 0.0, accel_misalignment = 0.0;  ///< [ratio], [rad]
  double gyro_bias = 0.0, accel_bias = 0.0;                   ///< [rad/s], [m/s²]
  double nonlinearity = 0.0, lever_arm = 0.0, time_offset = 0.0;  ///< [1/(m/s²)], [m], [s]
};
GroupErrors group_errors(const imu::ImuErrorModel& estimate, const imu::ImuErrorModel& truth,
                         const filter::LayoutOptions& layout);

/// The unit a state is shown in (its file unit) and its size in SI: "deg/h", "ug", "ppm",
/// "arcsec", "ug/g^2", "cm", "ms"; navigation states "arcsec", "m/s", "m".
struct StateUnit {
  const char* name;
  double si;  ///< 1 unit in SI
};
StateUnit state_unit(const StateLayout& layout, int state);

}  // namespace rinskit::calib
