#pragma once
/// @file
/// Alignment of a window of an IMU log (`rinskit align`, `rinskit navigate --init align`):
/// skip to the window start, coarse-align on its first part, then fine-align over the whole
/// window (the coarse samples are replayed from memory). On a turning IMU (the log has encoder
/// angles and a scheme names its turntable) the coarse part works in the body frame b, which is
/// at rest, and the fine filter works in p as always (nav/alignment.hpp, docs/alignment.md).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/rest_detector.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/nav/alignment.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::pipeline {

/// The gimbal attitude C_b_p of a log's records: from the encoder angles through the scheme's
/// turntable, or the identity for a fixed IMU (no angles, or no scheme named).
class GimbalAttitude {
 public:
  GimbalAttitude() = default;
  explicit GimbalAttitude(const rotation::Scheme& scheme);
  /// The turntable of `scheme_name` (or, if empty, of the scheme the header names) when the
  /// log carries encoder angles; else a fixed IMU. @throws io::InputError for an unknown scheme.
  static GimbalAttitude of_log(const io::ImuHeader& header, const std::string& scheme_name);
  bool turning() const { return tt_ != nullptr; }
  /// C_b_p at the end of a sample (identity without a turntable or without angles).
  Mat3 at(const imu::ImuSample& s) const;
  /// C_b_p at zero gimbal angles: the attitude before the first record.
  Mat3 at_zero() const;
  const rotation::TurntableMotion* turntable() const { return tt_.get(); }

 private:
  std::shared_ptr<const rotation::TurntableMotion> tt_;
};

/// The alignment window. Times [s] from the log's first sample.
struct AlignWindowOptions {
  double start = 0.0;      ///< window start [s], >= 0
  double length = 300.0;   ///< window length [s], >= coarse
  double coarse = 60.0;    ///< coarse (static) part at the window start [s], > 0
  int samples_per_update = 2;  ///< strapdown samples per update, 1-4
  /// A log without encoder angles must rest over the window (imu/rest_detector.hpp). If it
  /// turns inside: with this set (the default: the length is the default one) the window ends
  /// where the rest ends and says so; cleared (a length the user gave) align_window throws
  /// naming where the turning starts.
  bool shorten_to_rest = true;
  imu::RestDetectorOptions rest;  ///< what counts as turning
  /// Added to WGS-84 normal gravity [m/s²]: a surveyed gravity g_site is g_site − γ(site).
  double gravity_offset = 0.0;
  /// @throws io::InputError (origin "alignment options", field = member name) if invalid.
  void validate() const;
};

/// The outcome of aligning a window.
struct WindowAlignment {
  nav::AlignmentResult result;  ///< attitude, biases, 1σ at the window end
  nav::NavState state;          ///< navigator state at the window end (index counts from the log start)
  std::int64_t samples = 0;     ///< samples consumed from the log
  double t_end = 0.0;           ///< [s], log time of the window end
  Mat3 C_b_p_end = Mat3::Identity();  ///< gimbal attitude at the window end
  /// Where the window was cut [s from the log's first sample] when the IMU turned inside a
  /// default-length window (shorten_to_rest); nullopt if it was not.
  std::optional<double> shortened_at;
  double turn_start = 0.0;      ///< with shortened_at: where the turning starts [s from the log start]
  /// Samples read beyond a shortened window's end, in order: a navigator replays them first.
  std::vector<imu::ImuSample> unread;
  /// One line for the user when the window was shortened, else empty.
  std::string note;
};

/// Align over the window, reading the log from its current position (its start). A log without
/// encoder angles is checked for turns over the window first (options.shorten_to_rest).
/// @param origin  the log's name for messages
/// @param progress  called now and then (samples read, 0); return false to stop (may be empty)
/// @throws io::InputError if the options are invalid, the log ends inside the window, or the
///         IMU turns inside it (origin "alignment options", field "length"; field "coarse" if a
///         shortened window leaves less than the coarse part); Cancelled if progress returned false.
WindowAlignment align_window(io::ImuReader& log, const earth::Geodetic& site, const AlignWindowOptions& options,
                             const GimbalAttitude& gimbal, const std::string& origin, const ProgressFn& progress = {});

/// Pitch, roll, heading errors [rad] of an alignment against a body attitude (heading = −yaw).
Vec3 alignment_error(const nav::AlignmentResult& r, const Mat3& C_n_b_true);

}  // namespace rinskit::pipeline
