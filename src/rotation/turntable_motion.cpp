#include "rinskit/rotation/turntable_motion.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "rinskit/math/so3.hpp"

namespace rinskit::rotation {
namespace {
// Two unit vectors count as parallel when their cross product is below this.
constexpr double kParallelTol = 1e-9;

// +1 or −1 if a is parallel or anti-parallel to b, 0 otherwise.
int parallel_sign(const Vec3& a, const Vec3& b) {
  if (a.cross(b).norm() > kParallelTol) return 0;
  return a.dot(b) > 0 ? +1 : -1;
}

// "+x", "-z" for a unit vector along an axis, the components otherwise (for messages).
std::string axis_text(const Vec3& v, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(v(j)) - 1.0) < kParallelTol) return fmt::format("{}{}", v(j) > 0 ? '+' : '-', names[j]);
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", v(0), v(1), v(2));
}
}  // namespace

TurntableMotion::TurntableMotion(const Scheme& scheme) : scheme_(scheme) {
  validate(scheme_);
  const Turntable& tt = scheme_.turntable;
  double inner = 0.0, outer = 0.0, t = 0.0;
  Mat3 C = C_b_p(0.0, 0.0);
  for (size_t i = 0; i < scheme_.steps.size(); ++i) {
    const Step& s = scheme_.steps[i];
    ResolvedStep r;
    r.step = s;
    // The rotation axis in p for the step, from its spec and the attitude now.
    const Vec3 outer_p = C.transpose() * tt.outer_axis_b;
    Vec3 axis_p = Vec3::Zero();
    switch (s.axis.kind) {
      case AxisKind::kInner: axis_p = tt.inner_axis_p; break;
      case AxisKind::kOuter: axis_p = outer_p; break;
      case AxisKind::kImu: axis_p = Vec3::Unit(s.axis.index); break;
      case AxisKind::kBody: axis_p = C.transpose() * Vec3::Unit(s.axis.index); break;
    }
    axis_p *= s.axis.sign;
    if (const int k = parallel_sign(axis_p, tt.inner_axis_p)) {
      r.gimbal = Gimbal::kInner;
      r.gimbal_delta = k * s.angle;
    } else if (const int k2 = parallel_sign(axis_p, outer_p)) {
      r.gimbal = Gimbal::kOuter;
      r.gimbal_delta = k2 * s.angle;
    } else {
      throw SchemeError(static_cast<int>(i), "axis",
                        fmt::format("axis {} is along neither gimbal axis at this attitude ({}); "
                                    "the inner axis is along IMU {}, the outer along IMU {}",
                                    to_string(s.axis), describe_attitude(C), axis_text(tt.inner_axis_p, "xyz"),
                                    axis_text(outer_p, "xyz")));
    }
    r.profile = make_profile(r.gimbal_delta, s.rate, s.acceleration);
    r.t_start = t;
    r.t_dwell = t + r.profile.duration();
    r.t_end = r.t_dwell + s.dwell;
    r.inner_start = inner;
    r.outer_start = outer;
    r.C_b_p_start = C;
    r.axis_p = axis_p;
    r.axis_b = C * axis_p;
    (r.gimbal == Gimbal::kInner ? inner : outer) += r.gimbal_delta;
    inner_min_ = std::min(inner_min_, inner);
    inner_max_ = std::max(inner_max_, inner);
    outer_min_ = std::min(outer_min_, outer);
    outer_max_ = std::max(outer_max_, outer);
    C = C_b_p(inner, outer);
    r.C_b_p_end = C;
    t = r.t_end;
    steps_.push_back(r);
  }
  period_ = t;
  net_inner_ = inner;
  net_outer_ = outer;
}

Mat3 TurntableMotion::C_b_p(double inner, double outer) const {
  const Turntable& tt = scheme_.turntable;
  return rotation_matrix(tt.outer_axis_b, outer) * tt.C_b_p0 * rotation_matrix(tt.inner_axis_p, inner);
}

TurntableState TurntableMotion::at(double t) const {
  // NaN or a huge t would make the period count below an integer overflow (undefined).
  if (!(std::abs(t) <= kMaxTime))
    throw std::invalid_argument(fmt::format("turntable motion: the time must be within ±{:g} s, got {} s", kMaxTime, t));
  if (t < scheme_.start_after || steps_.empty() || period_ <= 0.0) {
    TurntableState st;
    st.C_b_p = scheme_.turntable.C_b_p0;
    return st;
  }
  return at_running(t - scheme_.start_after);
}

TurntableState TurntableMotion::at_running(double t) const {
  TurntableState st;
  if (steps_.empty() || period_ <= 0.0) {
    st.C_b_p = scheme_.turntable.C_b_p0;
    return st;
  }
  const double np = std::floor(t / period_);
  double tp = t - np * period_;
  if (tp >= period_) tp = std::nextafter(period_, 0.0);
  if (tp < 0.0) tp = 0.0;
  st.period_index = static_cast<long>(np);
  // Binary search for the step whose [t_start, t_end) holds tp.
  auto it = std::upper_bound(steps_.begin(), steps_.end(), tp,
                             [](double v, const ResolvedStep& r) { return v < r.t_end; });
  if (it == steps_.end()) --it;
  const ResolvedStep& r = *it;
  st.step = static_cast<int>(it - steps_.begin());
  const ProfileSample ps = sample(r.profile, tp - r.t_start);
  st.phase = tp < r.t_dwell ? Phase::kRotating : Phase::kDwelling;
  st.inner = r.inner_start + st.period_index * net_inner_;
  st.outer = r.outer_start + st.period_index * net_outer_;
  if (r.gimbal == Gimbal::kInner) {
    st.inner += ps.angle;
    st.inner_rate = ps.rate;
    st.inner_acc = ps.acceleration;
  } else {
    st.outer += ps.angle;
    st.outer_rate = ps.rate;
    st.outer_acc = ps.acceleration;
  }
  // One gimbal moves at a time, about an axis fixed in p during the step:
  // C_b_p = C_start·R(axis_p, θ), ω = θ̇·axis_p, ω̇ = θ̈·axis_p, with θ in the step's sense.
  if (r.step.angle != 0.0) {
    const double sense = r.step.angle / r.gimbal_delta;  // ±1
    st.C_b_p = r.C_b_p_start * rotation_matrix(r.axis_p, sense * ps.angle);
    st.w_bp_p = (sense * ps.rate) * r.axis_p;
    st.dw_bp_p = (sense * ps.acceleration) * r.axis_p;
  } else {
    st.C_b_p = r.C_b_p_start;
  }
  // A scheme that does not close on itself: compose from the accumulated gimbal angles.
  // The outer axis is fixed in b, so in p it depends on the inner angle, which differs from
  // period to period: take it from the attitude now (constant during the step).
  if (st.period_index != 0 && (net_inner_ != 0.0 || net_outer_ != 0.0)) {
    st.C_b_p = C_b_p(st.inner, st.outer);
    if (r.gimbal == Gimbal::kOuter && r.step.angle != 0.0) {
      const double sense = r.step.angle / r.gimbal_delta;
      const Vec3 axis_p = st.C_b_p.transpose() * r.axis_b;
      st.w_bp_p = (sense * ps.rate) * axis_p;
      st.dw_bp_p = (sense * ps.acceleration) * axis_p;
    }
  }
  return st;
}

std::string describe_attitude(const Mat3& C_b_p) {
  std::string out;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = C_b_p.col(k);
    std::string name = "?";
    for (int j = 0; j < 3; ++j) {
      if (std::abs(std::abs(a(j)) - 1.0) < 1e-9) {
        name = std::string(a(j) > 0 ? "" : "-") + "ENU"[j];
      }
    }
    if (!out.empty()) out += ' ';
    out += fmt::format("{}:{}", "xyz"[k], name);
  }
  return out;
}

bool attitude_from_axes(const std::string& text, Mat3* C_b_p) {
  Mat3 C = Mat3::Zero();
  int col = 0;
  size_t i = 0;
  while (i < text.size() && col < 3) {
    while (i < text.size() && (text[i] == ',' || text[i] == ' ')) ++i;
    if (i >= text.size()) break;
    int sign = 1;
    if (text[i] == '+' || text[i] == '-') {
      sign = text[i] == '-' ? -1 : 1;
      ++i;
    }
    if (i >= text.size()) return false;
    int row = -1;
    switch (text[i]) {
      case 'E': row = 0; break;
      case 'W': row = 0; sign = -sign; break;
      case 'N': row = 1; break;
      case 'S': row = 1; sign = -sign; break;
      case 'U': row = 2; break;
      case 'D': row = 2; sign = -sign; break;
      default: return false;
    }
    C(row, col++) = sign;
    ++i;
  }
  while (i < text.size() && text[i] == ' ') ++i;
  if (col != 3 || i != text.size()) return false;
  if (orthonormality_error(C) > 1e-12 || C.determinant() < 0) return false;
  *C_b_p = C;
  return true;
}

}  // namespace rinskit::rotation
