#include "rinskit/rotation/scheme.hpp"

#include <cmath>
#include <fmt/format.h>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::rotation {

std::string to_string(const AxisSpec& a) {
  const char sign = a.sign < 0 ? '-' : '+';
  switch (a.kind) {
    case AxisKind::kInner: return fmt::format("{}inner", sign);
    case AxisKind::kOuter: return fmt::format("{}outer", sign);
    case AxisKind::kImu: return fmt::format("{}{}", sign, "xyz"[a.index]);
    case AxisKind::kBody: return fmt::format("{}{}", sign, "ENU"[a.index]);
  }
  return "?";
}

std::optional<AxisSpec> parse_axis(const std::string& text) {
  std::string s = text;
  AxisSpec a;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    a.sign = s[0] == '-' ? -1 : +1;
    s = s.substr(1);
  }
  if (s == "inner") { a.kind = AxisKind::kInner; return a; }
  if (s == "outer") { a.kind = AxisKind::kOuter; return a; }
  if (s.size() != 1) return std::nullopt;
  switch (s[0]) {
    case 'x': case 'X': a.kind = AxisKind::kImu; a.index = 0; return a;
    case 'y': case 'Y': a.kind = AxisKind::kImu; a.index = 1; return a;
    case 'z': case 'Z': a.kind = AxisKind::kImu; a.index = 2; return a;
    case 'E': a.kind = AxisKind::kBody; a.index = 0; return a;
    case 'N': a.kind = AxisKind::kBody; a.index = 1; return a;
    case 'U': a.kind = AxisKind::kBody; a.index = 2; return a;
    default: return std::nullopt;
  }
}

void validate(const Scheme& scheme) {
  const Turntable& tt = scheme.turntable;
  if (std::abs(tt.inner_axis_p.norm() - 1.0) > 1e-9)
    throw SchemeError(-1, "inner_axis", "the inner gimbal axis must be a unit vector");
  if (std::abs(tt.outer_axis_b.norm() - 1.0) > 1e-9)
    throw SchemeError(-1, "outer_axis", "the outer gimbal axis must be a unit vector");
  if (orthonormality_error(tt.C_b_p0) > 1e-9 || tt.C_b_p0.determinant() < 0)
    throw SchemeError(-1, "initial_attitude", "the IMU's initial attitude must be a proper rotation");
  if (!(tt.max_rate > 0))
    throw SchemeError(-1, "max_rate", "the turntable's maximum rate must be positive");
  if (!(tt.max_acceleration > 0))
    throw SchemeError(-1, "max_acceleration", "the turntable's maximum acceleration must be positive");
  if (!std::isfinite(scheme.start_after) || scheme.start_after < 0 || scheme.start_after > kMaxDwell)
    throw SchemeError(-1, "start_after",
                      fmt::format("expected a time before the first step from 0 to {:.0f} days, got {:.6g} s",
                                  kMaxDwell / 86400.0, scheme.start_after));
  if (scheme.steps.size() > static_cast<size_t>(kMaxSteps))
    throw SchemeError(-1, "step", fmt::format("{} steps: a scheme may have at most {}", scheme.steps.size(), kMaxSteps));
  for (size_t i = 0; i < scheme.steps.size(); ++i) {
    const Step& s = scheme.steps[i];
    const int k = static_cast<int>(i);
    if (!std::isfinite(s.angle)) throw SchemeError(k, "angle", "expected a finite angle");
    if (std::abs(s.angle) > kMaxAngle)
      throw SchemeError(k, "angle",
                        fmt::format("angle {:.6g} deg is beyond ±{:.0f} deg ({:.0f} turns); a longer rotation is a "
                                    "step repeated",
                                    s.angle / units::deg, kMaxAngle / units::deg, kMaxAngle / (2.0 * M_PI)));
    if (!std::isfinite(s.rate) || s.rate <= 0)
      throw SchemeError(k, "rate", "expected a positive, finite rotation rate");
    if (!std::isfinite(s.acceleration) || s.acceleration <= 0)
      throw SchemeError(k, "acceleration", "expected a positive, finite angular acceleration");
    if (!std::isfinite(s.dwell) || s.dwell < 0 || s.dwell > kMaxDwell)
      throw SchemeError(k, "dwell",
                        fmt::format("expected a dwell time from 0 to {:.0f} days, got {:.6g} s", kMaxDwell / 86400.0,
                                    s.dwell));
    if (s.rate > tt.max_rate * (1 + 1e-12))
      throw SchemeError(k, "rate",
                        fmt::format("rate {:.6g} deg/s exceeds the turntable's limit of {:.6g} deg/s",
                                    s.rate / units::deg, tt.max_rate / units::deg));
    if (s.acceleration > tt.max_acceleration * (1 + 1e-12))
      throw SchemeError(
          k, "acceleration",
          fmt::format("acceleration {:.6g} deg/s^2 exceeds the turntable's limit of {:.6g} deg/s^2",
                      s.acceleration / units::deg, tt.max_acceleration / units::deg));
  }
}

Scheme with_timing(Scheme scheme, const TimingOverride& timing) {
  for (Step& s : scheme.steps) {
    if (timing.rate) s.rate = *timing.rate;
    if (timing.acceleration) s.acceleration = *timing.acceleration;
    if (timing.dwell) s.dwell = *timing.dwell;
  }
  if (timing.start_after) scheme.start_after = *timing.start_after;
  return scheme;
}

std::vector<Step> inverse_path(const std::vector<Step>& steps, int first, int last) {
  const int n = static_cast<int>(steps.size());
  if (first < 1 || last > n || first > last)
    throw SchemeError(n, "inverse",
                      fmt::format("inverse path {}..{} is outside the {} steps defined before it",
                                  first, last, n));
  std::vector<Step> out;
  for (int i = last; i >= first; --i) {
    Step s = steps[i - 1];
    s.angle = -s.angle;
    out.push_back(s);
  }
  return out;
}

}  // namespace rinskit::rotation
