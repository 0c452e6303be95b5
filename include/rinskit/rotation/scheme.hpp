#pragma once
/// @file
/// A rotation scheme: the turntable it runs on and the sequence of steps it drives.
/// Each step rotates the IMU about one axis by a signed angle with a trapezoidal rate
/// profile, then dwells. See docs/scheme-file.md for the file format.
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::rotation {

/// Default timing of the built-in schemes when no source gives another.
inline constexpr double kDefaultRate = 10.0 * units::deg;          ///< 10 deg/s
inline constexpr double kDefaultAcceleration = 10.0 * units::deg;  ///< 10 deg/s²
inline constexpr double kDefaultDwell = 10.0;                       ///< 10 s

/// How a step names its rotation axis.
enum class AxisKind {
  kInner,  ///< the inner gimbal axis (fixed in the IMU frame p)
  kOuter,  ///< the outer gimbal axis (fixed in the body frame b)
  kImu,    ///< an IMU-frame axis ±x, ±y, ±z (must be along a gimbal axis at that moment)
  kBody,   ///< a body-frame axis ±E, ±N, ±U (b's x, y, z)
};

/// A signed axis: kind, component (0..2 for x/y/z or E/N/U; unused for gimbals), sign ±1.
struct AxisSpec {
  AxisKind kind = AxisKind::kImu;
  int index = 0;
  int sign = +1;
  bool operator==(const AxisSpec&) const = default;
};

/// Text form used in files and tables: "+x", "-N", "+inner", "-outer".
std::string to_string(const AxisSpec& axis);
/// Parse "+x", "x", "-y", "+E", "-U", "inner", "-outer". Returns nullopt if not an axis.
std::optional<AxisSpec> parse_axis(const std::string& text);

/// One step: rotate, then dwell. All values SI, resolved (no defaults left).
struct Step {
  AxisSpec axis;
  double angle = 0.0;         ///< signed rotation angle [rad], right-handed about axis
  double rate = 0.0;          ///< cruise rate magnitude [rad/s], > 0
  double acceleration = 0.0;  ///< angular acceleration magnitude [rad/s²], > 0
  double dwell = 0.0;         ///< dwell after the rotation [s], ≥ 0
  int source_line = 0;        ///< line in the scheme file, 0 if built in (for messages)
};

/// Two-axis turntable geometry. C_b_p(θo, θi) = R(outer_axis_b, θo)·C_b_p0·R(inner_axis_p, θi).
struct Turntable {
  Vec3 inner_axis_p = Vec3::UnitX();  ///< inner gimbal axis, unit vector in p
  Vec3 outer_axis_b = Vec3::UnitY();  ///< outer gimbal axis, unit vector in b
  Mat3 C_b_p0 = Mat3::Identity();     ///< IMU attitude in the body at zero gimbal angles
  double max_rate = std::numeric_limits<double>::infinity();          ///< [rad/s]
  double max_acceleration = std::numeric_limits<double>::infinity();  ///< [rad/s²]
  /// On a moving base (a trajectory), the outer gimbal also turns against the vehicle's yaw, so
  /// the IMU's azimuth history in n is the scheme's, as on the bench (imu/scenario.hpp). Needs
  /// the outer axis vertical in the body (U or D).
  bool heading_isolation = false;
};

/// A named scheme with its provenance.
struct Scheme {
  std::string name;
  std::string description;
  std::string source;      ///< where it comes from, and any correction applied
  Turntable turntable;
  std::vector<Step> steps;
  /// The turntable rests at zero gimbal angles for this long [s] before the first step, and
  /// so at every t < start_after (also t < 0): a static start to align or calibrate on.
  /// The repeated period begins at start_after. 0 = the first step starts at t = 0.
  double start_after = 0.0;
};

/// A scheme that cannot run: which step (0-based, −1 for the scheme), which field, and why.
class SchemeError : public std::runtime_error {
 public:
  SchemeError(int step, std::string field, const std::string& what)
      : std::runtime_error(what), step_(step), field_(std::move(field)) {}
  int step() const { return step_; }
  const std::string& field() const { return field_; }

 private:
  int step_;
  std::string field_;
};

/// Largest number of steps of one period, and largest angle of one step (100 turns) [rad]: what
/// no turntable needs, and what keeps the analysis of a scheme bounded in time and memory.
inline constexpr int kMaxSteps = 10000;
inline constexpr double kMaxAngle = 36000.0 * units::deg;
/// Longest dwell of one step, and longest start_after (30 days) [s]: longer is a parked
/// turntable, not a scheme, and a scheme's period (the sum of its steps) must stay finite.
inline constexpr double kMaxDwell = 30.0 * 86400.0;

/// Check the values of a scheme: at most kMaxSteps steps, positive finite rates and
/// accelerations within the turntable's limits, finite angles within ±kMaxAngle, non-negative
/// dwells and start_after up to kMaxDwell, unit gimbal axes, orthonormal C_b_p0.
/// @throws SchemeError naming the first step and field at fault.
void validate(const Scheme& scheme);

/// Timing overrides applied to every step (the CLI's --dwell, --turn-rate, --turn-acceleration).
struct TimingOverride {
  std::optional<double> rate;
  std::optional<double> acceleration;
  std::optional<double> dwell;
  std::optional<double> start_after;  ///< --start-after
};
/// A copy of scheme with the overrides applied.
Scheme with_timing(Scheme scheme, const TimingOverride& timing);

/// Sequences i..j (1-based, inclusive) retraced: reverse order, each angle negated, timing kept.
/// This is the paper's "inverse paths of i~j sequences".
/// @throws SchemeError if the range is empty or outside 1..steps.size().
std::vector<Step> inverse_path(const std::vector<Step>& steps, int first, int last);

}  // namespace rinskit::rotation
