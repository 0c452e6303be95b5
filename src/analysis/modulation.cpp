#include "rinskit/analysis/modulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "rinskit/math/conventions.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {
namespace {
using rotation::ResolvedStep;
using rotation::TrapezoidProfile;
using rotation::TurntableMotion;

// Gauss-Legendre rule of kGaussOrder points on [-1, 1], computed once by Newton's method.
constexpr int kGaussOrder = 12;
struct GaussRule {
  std::array<double, kGaussOrder> x{}, w{};
};
const GaussRule& gauss_rule() {
  static const GaussRule rule = [] {
    GaussRule g;
    const int n = kGaussOrder;
    for (int i = 0; i < n; ++i) {
      double x = std::cos(units::pi * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1.0);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      g.x[i] = x;
      g.w[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    return g;
  }();
  return rule;
}

// Largest change of θ on one quadrature piece: cos and sin vary little there, so the
// 12-point rule is exact to rounding.
constexpr double kMaxPieceAngle = 0.25;  // rad

// Unit vectors closer than this to an axis count as that axis (names, principle checks).
constexpr double kAxisTol = 1e-9;
}  // namespace

std::string e_name(int index) { return fmt::format("E{}{}", index / 3 + 1, index % 3 + 1); }

Vec9 e_vector(const Mat3& E) {
  Vec9 e;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e(e_index(i, j)) = E(i, j);
  return e;
}

Mat3 rotation_angle_integral(const Vec3& u, double alpha) {
  const double s = std::sin(alpha), c = std::cos(alpha);
  return s * Mat3::Identity() + (alpha - s) * u * u.transpose() + (1.0 - c) * skew(u);
}

namespace {
// The 3×9 map e ↦ A·E·u: column (i, j) is u_j·A(:, i).
Mat3x9 map_of(const Mat3& A, const Vec3& u) {
  Mat3x9 M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M.col(e_index(i, j)) = u(j) * A.col(i);
  return M;
}
}  // namespace

Mat3x9 delta_phi_map(const Mat3& C_n_p0, const Vec3& u_p, double alpha) {
  return map_of(C_n_p0 * rotation_angle_integral(u_p, alpha), u_p);
}

ProfileMoments profile_moments(const TrapezoidProfile& p, double tau) {
  ProfileMoments m;
  const double T = p.duration();
  tau = std::clamp(tau, 0.0, T);
  if (tau <= 0.0) return m;
  const GaussRule& g = gauss_rule();
  // The three phases (ramp, cruise, ramp); θ is smooth within each.
  const double bounds[4] = {0.0, p.t_accel, p.t_accel + p.t_cruise, T};
  for (int ph = 0; ph < 3; ++ph) {
    const double a = bounds[ph], b = std::min(bounds[ph + 1], tau);
    if (b <= a) continue;
    const double span = std::abs(rotation::sample(p, b).angle - rotation::sample(p, a).angle);
    const int pieces = std::max(1, static_cast<int>(std::ceil(span / kMaxPieceAngle)));
    const double h = (b - a) / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double lo = a + k * h, mid = lo + 0.5 * h;
      for (int q = 0; q < kGaussOrder; ++q) {
        const double t = mid + 0.5 * h * g.x[q];
        const double w = 0.5 * h * g.w[q];
        const double th = rotation::sample(p, t).angle;
        m.theta += w * th;
        m.cos_theta += w * std::cos(th);
        m.sin_theta += w * std::sin(th);
      }
    }
  }
  m.time = tau;
  return m;
}

ProfileMoments profile_moments(const TrapezoidProfile& p) { return profile_moments(p, p.duration()); }

Mat3 rotation_time_integral(const Vec3& u, const ProfileMoments& m) {
  const Mat3 uu = u * u.transpose();
  return m.time * uu + m.cos_theta * (Mat3::Identity() - uu) + m.sin_theta * skew(u);
}

Mat3 rotation_angle_integral_time_integral(const Vec3& u, const ProfileMoments& m) {
  return m.sin_theta * Mat3::Identity() + (m.theta - m.sin_theta) * u * u.transpose() +
         (m.time - m.cos_theta) * skew(u);
}

namespace {
// The step's own profile, in the step's angle sense (same timing as the gimbal profile).
TrapezoidProfile step_profile(const ResolvedStep& r) {
  return rotation::make_profile(r.step.angle, r.step.rate, r.step.acceleration);
}
}  // namespace

std::vector<SequenceAnalysis> analyze_sequences(const TurntableMotion& motion) {
  std::vector<SequenceAnalysis> out;
  for (size_t k = 0; k < motion.steps().size(); ++k) {
    const ResolvedStep& r = motion.steps()[k];
    SequenceAnalysis s;
    s.index = static_cast<int>(k) + 1;
    s.axis_p = r.axis_p;
    s.axis_n = r.axis_b;  // n = b
    s.angle = r.step.angle;
    s.rate = r.step.rate;
    s.acceleration = r.step.acceleration;
    s.t_start = r.t_start;
    s.t_dwell = r.t_dwell;
    s.t_end = r.t_end;
    s.C_n_p_start = r.C_b_p_start;
    s.C_n_p_end = r.C_b_p_end;
    s.delta_phi = delta_phi_map(r.C_b_p_start, r.axis_p, r.step.angle);
    const ProfileMoments m = profile_moments(step_profile(r));
    s.drift_rotation = r.C_b_p_start * rotation_time_integral(r.axis_p, m);
    s.drift_dwell = (r.t_end - r.t_dwell) * r.C_b_p_end;
    s.phi_time_rotation = map_of(r.C_b_p_start * rotation_angle_integral_time_integral(r.axis_p, m), r.axis_p);
    out.push_back(s);
  }
  return out;
}

Mat3x9 delta_phi_between(const TurntableMotion& motion, double t0, double t1) {
  Mat3x9 sum = Mat3x9::Zero();
  for (const ResolvedStep& r : motion.steps()) {
    const double a = std::max(t0, r.t_start), b = std::min(t1, r.t_dwell);
    if (b <= a) continue;
    const TrapezoidProfile p = step_profile(r);
    const double th_a = rotation::sample(p, a - r.t_start).angle;
    const double th_b = rotation::sample(p, b - r.t_start).angle;
    sum += map_of(r.C_b_p_start * (rotation_angle_integral(r.axis_p, th_b) -
                                   rotation_angle_integral(r.axis_p, th_a)),
                  r.axis_p);
  }
  return sum;
}

void sawtooth(const std::vector<SequenceAnalysis>& seq, double ts, bool finite_rate,
              std::vector<Vec9>* east, std::vector<Vec9>* north) {
  east->clear();
  north->clear();
  Mat3x9 phi = Mat3x9::Zero();
  Vec9 ve = Vec9::Zero(), vn = Vec9::Zero();
  for (const SequenceAnalysis& s : seq) {
    if (finite_rate) {
      // While rotating: ∫φ dt = φ_before·t_rot + ∫(φ − φ_before) dt.
      const Mat3x9 phi_dt = phi * (s.t_dwell - s.t_start) + s.phi_time_rotation;
      ve += phi_dt.row(conventions::kNorth).transpose() / ts;
      vn -= phi_dt.row(conventions::kEast).transpose() / ts;
    }
    phi += s.delta_phi;
    const double k = (s.t_end - s.t_dwell) / ts;  // the dwell in units of T_S
    ve += k * phi.row(conventions::kNorth).transpose();
    vn -= k * phi.row(conventions::kEast).transpose();
    east->push_back(ve);
    north->push_back(vn);
  }
}

ModulationReport analyze_modulation(const rotation::Scheme& scheme, const ModulationOptions& options) {
  const TurntableMotion motion(scheme);
  ModulationReport rep;
  rep.scheme_name = scheme.name;
  rep.period = motion.period();
  rep.sequences = analyze_sequences(motion);
  const Mat3 C_first = motion.steps().empty() ? scheme.turntable.C_b_p0 : motion.steps().front().C_b_p_start;
  const Mat3 C_last = motion.steps().empty() ? C_first : motion.steps().back().C_b_p_end;
  rep.closes = (C_last - C_first).cwiseAbs().maxCoeff() < kAxisTol;
  for (const SequenceAnalysis& s : rep.sequences) {
    rep.delta_phi_period += s.delta_phi;
    rep.drift_integral_dwell += s.drift_dwell;
    rep.drift_integral_rotation += s.drift_rotation;
  }
  rep.drift_integral = rep.drift_integral_dwell + rep.drift_integral_rotation;
  rep.delta_phi_half_period = delta_phi_between(motion, 0.0, 0.5 * rep.period);
  rep.delta_phi_second_half_period = delta_phi_between(motion, 0.5 * rep.period, rep.period);

  double ts = 0.0;
  for (const SequenceAnalysis& s : rep.sequences) {
    const double d = s.t_end - s.t_dwell;
    if (d > 0.0 && (ts == 0.0 || d < ts)) ts = d;
  }
  rep.ts = options.ts.value_or(ts > 0.0 ? ts : 1.0);
  if (!(rep.ts > 0.0) || !std::isfinite(rep.ts))
    throw std::invalid_argument("T_S must be a positive, finite time");
  rep.finite_rate = options.finite_rate;
  sawtooth(rep.sequences, rep.ts, rep.finite_rate, &rep.sawtooth_east, &rep.sawtooth_north);
  double total_dwell = 0.0;
  for (const SequenceAnalysis& s : rep.sequences) total_dwell += s.t_end - s.t_dwell;
  rep.sawtooth_sequences = total_dwell / rep.ts;
  if (!rep.sawtooth_east.empty() && rep.sawtooth_sequences > 0.0) {
    rep.sawtooth_east_mean = rep.sawtooth_east.back() / rep.sawtooth_sequences;
    rep.sawtooth_north_mean = rep.sawtooth_north.back() / rep.sawtooth_sequences;
  }
  rep.principles = check_principles(motion, rep.sequences, options.tolerance);
  return rep;
}

namespace {
// One step as it runs in a given period: for a scheme that does not close, later periods
// start elsewhere, and an outer-gimbal step's axis in p changes with the attitude.
struct StepRun {
  Mat3 C0 = Mat3::Identity();
  Mat3 C_end = Mat3::Identity();
  Vec3 u = Vec3::UnitX();
  TrapezoidProfile profile;
  double t_start = 0.0, t_dwell = 0.0, t_end = 0.0;
  Vec3 dphi_rotation = Vec3::Zero();  // φ change over the whole rotation
  Vec3 dphi_step = Vec3::Zero();      // φ change over rotation and dwell
};

StepRun make_run(const TurntableMotion& motion, const ResolvedStep& r, long period,
                 const MisalignmentOptions& o) {
  StepRun s;
  const double offset = static_cast<double>(period) * motion.period();
  s.t_start = offset + r.t_start;
  s.t_dwell = offset + r.t_dwell;
  s.t_end = offset + r.t_end;
  s.profile = step_profile(r);
  if (period == 0 || (motion.net_inner() == 0.0 && motion.net_outer() == 0.0)) {
    s.C0 = r.C_b_p_start;
    s.u = r.axis_p;
  } else {
    s.C0 = motion.C_b_p(r.inner_start + period * motion.net_inner(), r.outer_start + period * motion.net_outer());
    s.u = r.gimbal == rotation::Gimbal::kInner ? r.axis_p : Vec3(s.C0.transpose() * r.axis_b);
  }
  s.C_end = s.C0 * rotation_matrix(s.u, r.step.angle);
  s.dphi_rotation = s.C0 * (rotation_angle_integral(s.u, r.step.angle) * (o.E * s.u) +
                            rotation_time_integral(s.u, profile_moments(s.profile)) * o.bias_p);
  s.dphi_step = s.dphi_rotation + (r.t_end - r.t_dwell) * (s.C_end * o.bias_p);
  return s;
}

// φ change from the start of the step to time t within it.
Vec3 dphi_within(const StepRun& s, double t, const MisalignmentOptions& o) {
  const double tau = t - s.t_start;
  const double rot = s.t_dwell - s.t_start;
  if (tau >= rot) return s.dphi_rotation + (t - s.t_dwell) * (s.C_end * o.bias_p);
  const double th = rotation::sample(s.profile, tau).angle;
  return s.C0 * (rotation_angle_integral(s.u, th) * (o.E * s.u) +
                 rotation_time_integral(s.u, profile_moments(s.profile, tau)) * o.bias_p);
}
}  // namespace

std::vector<MisalignmentSample> misalignment_series(const TurntableMotion& motion,
                                                    const MisalignmentOptions& o) {
  if (!(o.interval > 0.0) || !std::isfinite(o.interval) || !(o.duration >= 0.0) || !std::isfinite(o.duration))
    throw std::invalid_argument("the output interval must be positive and the duration finite and non-negative");
  std::vector<MisalignmentSample> out;
  const long n = static_cast<long>(std::floor(o.duration / o.interval * (1.0 + 1e-12)));
  out.reserve(static_cast<size_t>(n) + 1);
  const auto& steps = motion.steps();
  if (steps.empty() || motion.period() <= 0.0) {
    const Vec3 rate_n = motion.scheme().turntable.C_b_p0 * o.bias_p;
    for (long k = 0; k <= n; ++k) out.push_back({k * o.interval, (k * o.interval) * rate_n});
    return out;
  }
  long period = 0;
  size_t idx = 0;
  StepRun run = make_run(motion, steps[0], 0, o);
  Vec3 phi_start = Vec3::Zero();
  for (long k = 0; k <= n; ++k) {
    const double t = k * o.interval;
    while (t >= run.t_end) {
      phi_start += run.dphi_step;
      if (++idx == steps.size()) {
        idx = 0;
        ++period;
      }
      run = make_run(motion, steps[idx], period, o);
    }
    out.push_back({t, phi_start + dphi_within(run, t, o)});
  }
  return out;
}

}  // namespace rinskit::analysis
