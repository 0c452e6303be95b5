#pragma once
/// @file
/// Exact turntable kinematics of a scheme run repeatedly: at any time t, the gimbal angles
/// and rates, C_b_p(t), ω_bp^p(t) and its derivative, the step and its phase.
#include <vector>

#include "rinskit/math/types.hpp"
#include "rinskit/rotation/profile.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::rotation {

enum class Gimbal { kInner = 0, kOuter = 1 };
enum class Phase { kRotating, kDwelling };

/// A step of a scheme resolved to a gimbal and timed within the period.
struct ResolvedStep {
  Step step;
  Gimbal gimbal = Gimbal::kInner;
  double gimbal_delta = 0.0;   ///< signed change of that gimbal's angle [rad]
  TrapezoidProfile profile;    ///< in gimbal-angle units
  double t_start = 0.0;        ///< rotation starts [s from period start]
  double t_dwell = 0.0;        ///< rotation ends, dwell starts
  double t_end = 0.0;          ///< dwell ends
  double inner_start = 0.0;    ///< gimbal angles at the start of the step [rad]
  double outer_start = 0.0;
  Mat3 C_b_p_start = Mat3::Identity();
  Mat3 C_b_p_end = Mat3::Identity();
  Vec3 axis_b = Vec3::Zero();  ///< signed rotation axis in b (rotation = angle about it)
  Vec3 axis_p = Vec3::Zero();  ///< the same axis in p (constant during the step)
};

/// State of the turntable at one instant.
struct TurntableState {
  int step = -1;                    ///< index of the step in the period, −1 if none
  long period_index = 0;            ///< how many whole periods have passed
  Phase phase = Phase::kDwelling;
  double inner = 0.0, outer = 0.0;  ///< gimbal angles [rad], accumulated over periods
  double inner_rate = 0.0, outer_rate = 0.0;
  double inner_acc = 0.0, outer_acc = 0.0;
  Mat3 C_b_p = Mat3::Identity();
  Vec3 w_bp_p = Vec3::Zero();       ///< [rad/s]
  Vec3 dw_bp_p = Vec3::Zero();      ///< d/dt of w_bp_p [rad/s²]
};

/// Kinematics of a scheme: at rest at zero gimbal angles before scheme.start_after (also for
/// t < 0), then the steps repeated forever. A pure function of time.
class TurntableMotion {
 public:
  /// @throws SchemeError if the scheme is invalid or a step's axis is along no gimbal axis.
  explicit TurntableMotion(const Scheme& scheme);

  const Scheme& scheme() const { return scheme_; }
  const std::vector<ResolvedStep>& steps() const { return steps_; }
  /// Period T [s]; 0 for a scheme with no steps (the IMU never moves).
  double period() const { return period_; }
  /// Latest time at() accepts [s] (about 3 million years).
  static constexpr double kMaxTime = 1e14;
  /// State at time |t| ≤ kMaxTime [s]; before start_after (also for t < 0) the turntable rests
  /// (step −1, dwelling). @throws std::invalid_argument otherwise (or for NaN).
  TurntableState at(double t) const;
  /// The static start [s] (scheme.start_after): the repeated period begins here.
  double start_after() const { return scheme_.start_after; }
  /// C_b_p from gimbal angles.
  Mat3 C_b_p(double inner, double outer) const;
  /// Net gimbal angle change over one period (inner, outer) [rad].
  double net_inner() const { return net_inner_; }
  double net_outer() const { return net_outer_; }
  /// Range each gimbal sweeps over one period [min, max] from the start: the cable wrap.
  double inner_min() const { return inner_min_; }
  double inner_max() const { return inner_max_; }
  double outer_min() const { return outer_min_; }
  double outer_max() const { return outer_max_; }

 private:
  TurntableState at_running(double t) const;  // t from the end of the static start
  Scheme scheme_;
  std::vector<ResolvedStep> steps_;
  double period_ = 0.0;
  double net_inner_ = 0.0, net_outer_ = 0.0;
  double inner_min_ = 0.0, inner_max_ = 0.0, outer_min_ = 0.0, outer_max_ = 0.0;
};

/// Text of where the IMU axes point in the body, e.g. "x:E y:-U z:N" ("?" for oblique axes).
std::string describe_attitude(const Mat3& C_b_p);

/// Resolve an axis name like "N,E,D" or "E,N,U" (the body/nav directions of IMU x, y, z)
/// into C_b_p. D, S, W are the negatives of U, N, E. Returns false if not a proper rotation.
bool attitude_from_axes(const std::string& text, Mat3* C_b_p);

}  // namespace rinskit::rotation
