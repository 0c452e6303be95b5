#pragma once
/// @file
/// What a user checks before trusting an IMU record (`rinskit inspect`): its rate and length,
/// gaps and repeated or backward time stamps, saturated channels, spikes, the rests and turns
/// the rest detector finds (imu/rest_detector.hpp), and, given a scheme, each of the scheme's
/// moves matched, missing or wrong against the turns. Pure maths on samples, fed one at a time
/// (memory: the detector's 20 attitudes per second, one second of samples, the findings).
/// docs/inspect.md.
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/imu/rest_detector.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {

/// Thresholds of the inspection (docs/inspect.md says why each default).
struct InspectionOptions {
  imu::RestDetectorOptions rest;  ///< rests and turns
  double gap_factor = 1.5;        ///< a gap: a time step above this × dt
  /// Saturation: a run of at least this many identical values at the channel's extreme over the
  /// record, whose magnitude is at least saturation_rms × the channel's RMS (a noise-free
  /// simulation repeats its values exactly while it rests or cruises, at a level near its RMS).
  int saturation_run = 5;
  double saturation_rms = 2.0;
  /// Spikes: within each block of this length [s], a rate or specific force further from the
  /// block's median than spike_sigmas robust σ (1.4826·MAD) and than the floor below.
  double spike_block = 1.0;
  double spike_sigmas = 10.0;
  double spike_floor_rate = 5.0 * units::deg_per_s;  ///< 5× the worst shake of the laser-gyro record
  double spike_floor_force = 3.0;                    ///< [m/s²], 5× that record's worst
  double spike_guard = 1.0;  ///< [s] spikes this close to a turn are the turn's, not spikes
  /// Matching turns with a scheme's moves.
  double axis_tolerance = 3.0 * units::deg;   ///< angle between the expected and found axes
  double angle_tolerance = 1.0 * units::deg;  ///< |found − expected| rotation angle
  double dwell_tolerance = 2.0;               ///< [s] |found − expected| dwell
  std::size_t max_listed = 100;               ///< findings kept per kind (all are counted)
  /// Returns why the options are unusable, or an empty string.
  std::string invalid_reason() const;
};

/// A time-stamp fault: Δt = t_k − t_{k−1} zero (repeated) or negative (backward), or, from the
/// last stamp that went forward j records before, above (j − 1 + gap_factor)·dt (a gap).
struct TimeFault {
  enum class Kind { kGap, kRepeated, kBackward };
  Kind kind = Kind::kGap;
  std::int64_t record = 0;  ///< 1-based record number of the sample at t
  double t = 0.0;           ///< its time stamp [s]
  double step = 0.0;        ///< Δt [s] (for a gap: from the last stamp that went forward)
  double missing = 0.0;     ///< for a gap: about how many records are missing (Δt/dt − 1)
};

/// Channels: 0-2 gyro x, y, z (rate, rad/s), 3-5 accelerometer x, y, z (specific force, m/s²).
const char* channel_name(int channel);

/// A run of identical values at a channel's extreme.
struct Saturation {
  int channel = 0;
  std::int64_t first_record = 0;  ///< 1-based
  std::int64_t length = 0;        ///< records
  double t = 0.0;                 ///< time stamp of the first [s]
  double value = 0.0;             ///< the held rate [rad/s] or specific force [m/s²]
};

/// A sample far from its neighbours in one channel.
struct Spike {
  int channel = 0;
  std::int64_t record = 0;  ///< 1-based
  double t = 0.0;           ///< [s]
  double value = 0.0;       ///< rate [rad/s] or specific force [m/s²]
  double median = 0.0;      ///< of its block, same unit
  double sigmas = 0.0;      ///< |value − median| / (1.4826·MAD); infinite when MAD = 0
};

/// One scheme move (or one turn no move explains) against the turns found.
struct MoveCheck {
  enum class Status { kMatched, kMissing, kWrong, kUnexpected };
  Status status = Status::kMatched;
  int step = -1;                   ///< 0-based step of the scheme (−1: an unexpected turn)
  long period = 0;                 ///< which repetition of the scheme
  int turn = -1;                   ///< index of the turn found (−1: missing)
  Vec3 expected_p = Vec3::Zero();  ///< rotation vector of the move in p at its start [rad]
  Vec3 found_p = Vec3::Zero();     ///< the turn's (imu::Turn::rotation_p) [rad]
  double axis_error = 0.0;         ///< angle between the axes [rad] (up to sign for a half turn)
  bool reversed = false;           ///< the turn goes the other way about the move's axis
  double angle_error = 0.0;        ///< |found| − |expected| [rad]
  bool dwell_known = false;        ///< false for the last turn (the record may end inside its dwell)
  double dwell_expected = 0.0, dwell_found = 0.0;  ///< [s]
  std::string what;                                ///< what differs, in words (empty when matched)
};

/// Everything the inspection found.
struct RecordInspection {
  std::int64_t samples = 0;
  double dt = 0.0;                ///< stated sampling interval [s]
  double start = 0.0, end = 0.0;  ///< first sample's start, last sample's end [s, stamps]
  double duration() const { return end - start; }
  bool explicit_time = true;  ///< the format carries time stamps (else only dt: none checked)
  std::int64_t gaps = 0, repeated = 0, backward = 0;
  std::vector<TimeFault> time_faults;  ///< the first max_listed
  std::int64_t saturated_samples = 0;
  std::vector<Saturation> saturation;  ///< the first max_listed runs
  std::int64_t spike_count = 0;
  std::vector<Spike> spikes;       ///< the first max_listed
  Vec3 peak_rate = Vec3::Zero();   ///< max |ω| per gyro [rad/s]
  Vec3 peak_force = Vec3::Zero();  ///< max |f| per accelerometer [m/s²]
  imu::MotionSegments motion;      ///< rests and turns
  bool scheme_checked = false;
  std::string scheme;            ///< its name, with one
  std::vector<MoveCheck> moves;  ///< in time order, with a scheme
  int matched = 0, missing = 0, wrong = 0, unexpected = 0;
  /// No time fault, saturation, spike, and (with a scheme) every move matched.
  bool sound() const;
};

/// The inspection, fed sample by sample.
class RecordInspector {
 public:
  /// @param dt             stated sampling interval [s], > 0
  /// @param explicit_time  the samples' t are the file's own stamps (CSV, .bin); false for a
  ///                       format with implicit time (PSINS .imu: t = t0 + k·dt), not checked
  /// @throws std::invalid_argument for a bad dt or options (invalid_reason()).
  RecordInspector(double dt, bool explicit_time, const InspectionOptions& options = {});
  void push(const imu::ImuSample& s);
  /// The findings so far; with a scheme, the turns are matched with its moves.
  RecordInspection finish(const rotation::TurntableMotion* scheme = nullptr) const;

 private:
  struct Run {
    double value = 0.0;
    std::int64_t first = 0, length = 0;
    double t = 0.0;
  };
  struct Channel {
    double max = -1e300, min = 1e300, sum_sq = 0.0;
    Run cur;
    std::vector<Run> at_max, at_min;  // runs long enough at the running max, min
  };
  void end_run(int c);
  void scan_block();
  InspectionOptions o_;
  double dt_;
  bool explicit_time_;
  imu::RestDetector det_;
  std::int64_t n_ = 0;
  double first_t_ = 0.0, last_t_ = 0.0;
  double good_t_ = 0.0;      // last stamp that went forward
  std::int64_t good_n_ = 0;  // its record number
  std::int64_t gaps_ = 0, repeated_ = 0, backward_ = 0;
  std::vector<TimeFault> faults_;
  Channel ch_[6];
  Vec3 peak_rate_ = Vec3::Zero(), peak_force_ = Vec3::Zero();
  std::int64_t per_block_ = 1;
  std::vector<imu::ImuSample> block_;
  std::vector<Spike> spike_candidates_;  // before the turns are known
  std::int64_t spike_candidates_dropped_ = 0;
};

/// Match turns with a scheme's moves in order: a turn like the next move matches it (or is
/// wrong on its dwell); a turn like the move after it makes the next one missing; a turn like
/// nothing expected, followed by one like the next move, is unexpected; else the move is wrong.
/// Moves are expected while turns remain, and after the last turn as far as the record's rest
/// leaves time for them. @param record_end  end of the record [s]
std::vector<MoveCheck> match_moves(const std::vector<imu::Turn>& turns, double record_end,
                                   const rotation::TurntableMotion& scheme, const InspectionOptions& options);

const char* status_name(MoveCheck::Status s);

}  // namespace rinskit::analysis
