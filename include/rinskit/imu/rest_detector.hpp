#pragma once
/// @file
/// The one rest detector of rinskit: it splits an IMU record into rest intervals and turns, for
/// every command that aligns or calibrates (align, navigate, calibrate) and for the record
/// inspector. The criterion is the *accumulated* rotation over a short window (the angle of the
/// composed increments from the window's start to its end), not an instantaneous rate: a
/// vehicle that shakes (wind, engine, people aboard) oscillates and its net angle stays small
/// (0.27° at most over any 1-10 s of the shipped laser-gyro record, with peak rates of 1°/s),
/// while a turntable turn accumulates degrees (10°/s on the PSINS fan48 record). The Earth's
/// rate is not removed: it turns the IMU 0.004° per second, 4 % of the default edge angle
/// over its longest reference span (docs/alignment.md, "The rest detector").
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/imu/sample.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::imu {

/// How turning is told from rest. Defaults: a navigation- or tactical-grade IMU at 50-1000 Hz
/// on a turntable (turns at 1-50°/s) or on a vehicle that stands but shakes.
struct RestDetectorOptions {
  /// Detection window [s]: a window whose net rotation exceeds turn_angle turns.
  double window = 1.0;
  /// Net rotation over one window that marks a turn [rad]. 1°: 3.7× the worst shake of the
  /// laser-gyro record (0.27°), 1/10 of one second of the fan48 turns. The slowest turn it
  /// sees turns at turn_angle / window (1°/s).
  double turn_angle = 1.0 * units::deg;
  /// Where a turn's edges are placed [rad]: the turn starts at the last point from which the
  /// attitude has moved less than this (0.02°: 5× the Earth's rate over the 2-s reference span).
  double edge_angle = 0.02 * units::deg;
  /// Resolution of the edges [s]: attitudes are kept at this step (one sample if dt is longer).
  double step = 0.05;
  /// Returns why the options are unusable, or an empty string.
  std::string invalid_reason() const;
};

/// An interval of the record [s, the samples' time stamps].
struct RestInterval {
  double start = 0.0;  ///< start [s]
  double end = 0.0;    ///< end [s]
  double duration() const { return end - start; }
};

/// A turn: the IMU's attitude changes by more than the detection threshold.
struct Turn {
  double start = 0.0;  ///< last time at rest before the turn [s]
  double end = 0.0;    ///< first time at rest after it [s]
  /// Rotation vector of the attitude change C_ps_pe from the turn's start to its end, in the IMU
  /// frame p at the start (= at the end: the axis is invariant) [rad]. Includes the Earth's
  /// rotation over the turn (15°/h × its duration).
  Vec3 rotation_p = Vec3::Zero();
  double angle() const { return rotation_p.norm(); }  ///< [rad]
  double duration() const { return end - start; }
};

/// The record cut into rests and turns, in time order: rests[i] ends where turns[i] starts when
/// the record starts at rest (starts_at_rest).
struct MotionSegments {
  double start = 0.0, end = 0.0;  ///< the span examined [s]
  std::vector<RestInterval> rests;
  std::vector<Turn> turns;
  /// The first rest interval, if it starts where the record does.
  bool starts_at_rest() const { return !rests.empty() && rests.front().start <= start; }
  /// End of the rest the record starts with [s]; `start` if it starts turning.
  double initial_rest_end() const { return starts_at_rest() ? rests.front().end : start; }
};

/// The detector, fed sample by sample (a record of any length; it keeps one attitude per step,
/// 20 per second by default, 32 bytes each). segments() may be asked at any point.
class RestDetector {
 public:
  /// @param dt  sampling interval [s], > 0. Options must be valid (invalid_reason() empty);
  ///            @throws std::invalid_argument otherwise.
  RestDetector(double dt, const RestDetectorOptions& options = {});
  /// Add the next sample (time stamps should increase; the detector does not check them).
  void push(const ImuSample& s);
  /// The rests and turns of the samples pushed so far (a partial last step is left out).
  MotionSegments segments() const;
  /// Time of the last complete step [s].
  double time() const { return times_.empty() ? 0.0 : times_.back(); }

 private:
  RestDetectorOptions o_;
  double dt_;
  std::int64_t per_step_ = 1;  // samples per step
  std::int64_t in_step_ = 0;   // samples of the current step so far
  Quat q_ = Quat::Identity();  // attitude C_p0_p of the last sample (p0: p at the first sample's start)
  std::vector<Quat> att_;      // C_p0_p at each step boundary
  std::vector<double> times_;  // time of each step boundary [s]
};

/// Rests and turns of a buffered record.
MotionSegments segment_motion(const std::vector<ImuSample>& samples, double dt,
                              const RestDetectorOptions& options = {});

}  // namespace rinskit::imu
