#include "rinskit/imu/rest_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rinskit/math/so3.hpp"

namespace rinskit::imu {
namespace {

// Angle of the rotation between two attitudes [rad], in [0, π].
double angle_between(const Quat& a, const Quat& b) {
  const Quat r = a.conjugate() * b;
  return 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

}  // namespace

std::string RestDetectorOptions::invalid_reason() const {
  if (!(window > 0.0) || !std::isfinite(window)) return "the detection window must be > 0 s";
  if (!(step > 0.0) || !std::isfinite(step)) return "the step must be > 0 s";
  if (!(step <= window)) return "the step must not be longer than the detection window";
  if (!(turn_angle > 0.0) || !(turn_angle < 3.0)) return "the turn angle must be in (0, 3) rad";
  if (!(edge_angle > 0.0) || !(edge_angle < turn_angle))
    return "the edge angle must be > 0 and below the turn angle";
  return {};
}

RestDetector::RestDetector(double dt, const RestDetectorOptions& options) : o_(options), dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("RestDetector: dt must be > 0");
  if (const std::string r = o_.invalid_reason(); !r.empty())
    throw std::invalid_argument("RestDetector: " + r);
  per_step_ = std::max<std::int64_t>(1, std::llround(o_.step / dt));
}

void RestDetector::push(const ImuSample& s) {
  if (att_.empty()) {
    // Boundary 0: the start of the first sample's interval.
    att_.push_back(Quat::Identity());
    times_.push_back(s.t - dt_);
  }
  // C_p0_pk = C_p0_pk-1 · exp([Δθ×]); the coning term is far below the thresholds.
  q_ = (q_ * rv2q(s.dtheta)).normalized();
  if (++in_step_ < per_step_) return;
  in_step_ = 0;
  att_.push_back(q_);
  times_.push_back(s.t);
}

MotionSegments RestDetector::segments() const {
  MotionSegments out;
  const std::int64_t n = static_cast<std::int64_t>(att_.size());  // boundaries
  if (n == 0) return out;
  out.start = times_.front();
  out.end = times_.back();
  const std::int64_t m =
      std::max<std::int64_t>(1, std::llround(o_.window / (static_cast<double>(per_step_) * dt_)));
  // Turn cores: spans [k − m, k] of the windows whose net rotation exceeds the threshold, merged
  // when they overlap or leave less than one window between them (a rest must last a window).
  struct Span {
    std::int64_t a, b;
  };
  std::vector<Span> cores;
  for (std::int64_t k = m; k < n; ++k) {
    if (!(angle_between(att_[k - m], att_[k]) > o_.turn_angle)) continue;
    if (!cores.empty() && k - m <= cores.back().b + m)
      cores.back().b = k;
    else
      cores.push_back({k - m, k});
  }
  // Edges: the turn starts at the last boundary whose attitude is within edge_angle of the
  // core's first, and ends at the first within edge_angle of the attitude one window after it.
  std::vector<Span> turns;
  for (const Span& c : cores) {
    std::int64_t s = c.a;
    for (std::int64_t j = c.a + 1; j <= c.b; ++j)
      if (angle_between(att_[c.a], att_[j]) > o_.edge_angle) {
        s = j - 1;
        break;
      }
    const std::int64_t ref = std::min(c.b + m, n - 1);
    std::int64_t e = ref;
    for (std::int64_t j = ref - 1; j >= s; --j)
      if (angle_between(att_[j], att_[ref]) > o_.edge_angle) {
        e = j + 1;
        break;
      }
    if (!turns.empty()) s = std::max(s, turns.back().b);
    turns.push_back({s, std::max(e, s + 1)});
  }
  std::int64_t rest_from = 0;
  for (const Span& t : turns) {
    if (t.a > rest_from) out.rests.push_back({times_[rest_from], times_[t.a]});
    Turn tu;
    tu.start = times_[t.a];
    tu.end = times_[t.b];
    tu.rotation_p = q2rv(att_[t.a].conjugate() * att_[t.b]);
    out.turns.push_back(tu);
    rest_from = t.b;
  }
  if (n - 1 > rest_from) out.rests.push_back({times_[rest_from], times_[n - 1]});
  return out;
}

MotionSegments segment_motion(const std::vector<ImuSample>& samples, double dt,
                              const RestDetectorOptions& options) {
  RestDetector d(dt, options);
  for (const ImuSample& s : samples) d.push(s);
  return d.segments();
}

}  // namespace rinskit::imu
