#include "rinskit/imu/increments.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

#include "rinskit/math/so3.hpp"

namespace rinskit::imu {
namespace {

GaussLegendre make_rule(int n) {
  GaussLegendre g;
  g.n = n;
  for (int i = 0; i < n; ++i) {
    long double x = std::cos(std::numbers::pi_v<long double> * (i + 0.75L) / (n + 0.5L));
    long double dp = 1.0L;
    for (int it = 0; it < 100; ++it) {
      long double p0 = 1.0L, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1.0L;
      dp = n * (x * p1 - p0) / (x * x - 1.0L);
      const long double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-19L) break;
    }
    // Recompute the derivative at the converged node for the weight.
    long double p0 = 1.0L, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = n * (x * p1 - p0) / (x * x - 1.0L);
    g.x[i] = static_cast<double>(x);
    g.w[i] = static_cast<double>(2.0L / ((1.0L - x * x) * dp * dp));
  }
  return g;
}

// sin(x)/x. Below 0.1 its Taylor series to x⁸ (next term x¹⁰/11! < 3e-18) is exact in
// double precision and much cheaper than sin; at 100 Hz every cruise interval is there.
double sinc(double x) {
  const double x2 = x * x;
  if (x2 < 1e-2) return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0)));
  return std::sin(x) / x;
}

// α + β cos θ + γ sin θ = R(a, θ)ᵀ·v.
void decompose(const Vec3& a, const Vec3& v, Vec3* alpha, Vec3* beta, Vec3* gamma) {
  *alpha = a * a.dot(v);
  *beta = v - *alpha;
  *gamma = -a.cross(v);
}

}  // namespace

const GaussLegendre& gauss_legendre(int n) {
  static const std::array<GaussLegendre, kMaxGaussPoints> rules = [] {
    std::array<GaussLegendre, kMaxGaussPoints> r;
    for (int k = 1; k <= kMaxGaussPoints; ++k) r[k - 1] = make_rule(k);
    return r;
  }();
  if (n < 1 || n > kMaxGaussPoints)
    throw std::invalid_argument(fmt::format("Gauss-Legendre points must be 1..{}, got {}", kMaxGaussPoints, n));
  return rules[n - 1];
}

bool IntegratorOptions::is_valid(std::string* why) const {
  if (quadrature_points < 1 || quadrature_points > kMaxGaussPoints) {
    if (why) *why = fmt::format("quadrature_points must be 1..{}, got {}", kMaxGaussPoints, quadrature_points);
    return false;
  }
  return true;
}

IncrementIntegrator::IncrementIntegrator(const RinsScenario& scenario, const Mat3& lever_arm,
                                         const IntegratorOptions& options)
    : scenario_(scenario), lever_arm_(lever_arm), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument("integrator: " + why);
  gl_ = &gauss_legendre(options_.quadrature_points);
  lever_ = !lever_arm_.isZero(0.0);
  static_base_ = scenario_.base().is_static() && !scenario_.moving();
  const BaseMotion& b = scenario_.base();
  C_n_b0_ = a2m(Vec3(b.pitch, b.roll, heading_to_yaw(b.heading)));
  const rotation::TurntableMotion& tm = scenario_.turntable();
  period_ = tm.period();
  rotating_ = !tm.steps().empty() && period_ > 0.0;
  closes_ = tm.net_inner() == 0.0 && tm.net_outer() == 0.0;
  if (!rotating_) {
    // One step that dwells forever at the initial attitude.
    StepCache s;
    s.C_b_p_start = tm.scheme().turntable.C_b_p0;
    s.b4 = s.b3 = s.b2 = s.b1 = s.b0 = 0.0;
    steps_.assign(1, s);
    cache_period_ = -2;  // filled below
  }
  prepare_period(0);
  start_after_ = tm.start_after();
  rest_.C_b_p_start = tm.scheme().turntable.C_b_p0;
  fill_static_cache(&rest_);
  inner_ = rotating_ ? steps_[0].inner_start : 0.0;
  outer_ = rotating_ ? steps_[0].outer_start : 0.0;
}

void IncrementIntegrator::fill_static_cache(StepCache* cp, double delta) const {
  StepCache& c = *cp;
  const Vec3& w_ie_n = scenario_.w_ie_n();
  const Vec3& f_n = scenario_.f_n();
  const Mat3 C_p_n = c.C_b_p_start.transpose() * C_n_b0_.transpose();
  decompose(c.a, C_p_n * w_ie_n, &c.wa, &c.wb, &c.wc);
  decompose(c.a, C_p_n * f_n, &c.fa, &c.fb, &c.fc);
  const double cd = std::cos(delta), sd = std::sin(delta);
  c.w_dwell = c.wa + c.wb * cd + c.wc * sd;
  c.f_dwell = c.fa + c.fb * cd + c.fc * sd;
  for (int k = 0; k < 3; ++k) {
    const Vec3 r = lever_arm_.col(k);
    c.lever_dwell.col(k) = c.w_dwell.cross(c.w_dwell.cross(r));
    const double fk = c.f_dwell(k) + c.lever_dwell(k, k);
    c.f2_dwell(k) = fk * fk;
  }
}

void IncrementIntegrator::prepare_period(long period) {
  const rotation::TurntableMotion& tm = scenario_.turntable();
  const rotation::Turntable& geo = tm.scheme().turntable;
  auto fill_static = [&](StepCache& c, double delta) { fill_static_cache(&c, delta); };
  if (!rotating_) {
    if (cache_period_ == -2) fill_static(steps_[0], 0.0);
    cache_period_ = 0;
    return;
  }
  if (cache_period_ >= 0 && (closes_ || cache_period_ == period)) return;
  const auto& rs = tm.steps();
  steps_.resize(rs.size());
  for (size_t i = 0; i < rs.size(); ++i) {
    const rotation::ResolvedStep& r = rs[i];
    StepCache& c = steps_[i];
    c.profile = r.profile;
    c.sign = r.profile.angle < 0 ? -1.0 : 1.0;
    c.half_acc = 0.5 * r.profile.acceleration;
    c.cruise0 = 0.5 * r.profile.acceleration * r.profile.t_accel * r.profile.t_accel;
    c.t_rot = r.profile.duration();
    c.abs_angle = std::abs(r.profile.angle);
    c.b0 = r.t_start;
    c.b1 = r.t_start + r.profile.t_accel;
    c.b2 = c.b1 + r.profile.t_cruise;
    c.b3 = r.t_dwell;
    c.b4 = r.t_end;
    c.inner_gimbal = r.gimbal == rotation::Gimbal::kInner;
    c.inner_start = r.inner_start + static_cast<double>(period) * tm.net_inner();
    c.outer_start = r.outer_start + static_cast<double>(period) * tm.net_outer();
    c.C_b_p_start = tm.C_b_p(c.inner_start, c.outer_start);
    // Inner: C_b_p = C_s·R(i_p, θ). Outer: C_b_p = R(o_b, θ)·C_s = C_s·R(C_sᵀ o_b, θ).
    c.a = c.inner_gimbal ? Vec3(geo.inner_axis_p) : Vec3(c.C_b_p_start.transpose() * geo.outer_axis_b);
    fill_static(c, r.profile.angle);
  }
  cache_period_ = period;
}

void IncrementIntegrator::locate(double t) {
  if (!rotating_) return;
  double tp = t - T0_;
  if (!(tp >= 0.0 && tp < period_)) {
    long np = static_cast<long>(std::floor(t / period_));
    if (t - static_cast<double>(np) * period_ >= period_) ++np;
    if (np < 0) np = 0;
    cur_period_ = np;
    T0_ = static_cast<double>(np) * period_;
    prepare_period(np);
    tp = std::max(0.0, t - T0_);
    cur_step_ = 0;
  }
  // Forward scan from the cursor when moving on; binary search otherwise.
  if (tp < steps_[cur_step_].b0) {
    auto it = std::upper_bound(steps_.begin(), steps_.end(), tp,
                               [](double v, const StepCache& s) { return v < s.b4; });
    cur_step_ = it == steps_.end() ? static_cast<int>(steps_.size()) - 1 : static_cast<int>(it - steps_.begin());
  } else {
    while (cur_step_ + 1 < static_cast<int>(steps_.size()) && tp >= steps_[cur_step_].b4) ++cur_step_;
  }
}

IntervalIntegrals IncrementIntegrator::integrate(double t0, double t1) {
  // A NaN or infinite bound would loop over periods forever or cast NaN to an integer.
  if (!(t0 >= -kMaxTime) || !(t1 >= t0) || !(t1 <= kMaxTime))
    throw std::invalid_argument(
        fmt::format("increment integrator: expected -{0:g} <= t0 <= t1 <= {0:g} s, got [{1}, {2}] s", kMaxTime, t0, t1));
  IntervalIntegrals acc;
  if (!(t1 > t0)) return acc;
  bool first = true;
  if (!rotating_ || t0 < start_after_) {
    // At rest at zero gimbal angles: step-local time is absolute time (rest_.b0 = 0).
    const double e = rotating_ ? std::min(t1, start_after_) : t1;
    piece(rest_, Piece::kDwell, t0, e, 0.0, &acc, true);
    first = false;
    inner_ = outer_ = 0.0;
    if (e >= t1) {
      if (scenario_.heading_isolation()) {
        double d, dd, ddd;
        scenario_.isolation(t1, &d, &dd, &ddd);
        outer_ = d;
      }
      return acc;
    }
    t0 = e;
  }
  integrate_running(t0 - start_after_, t1 - start_after_, &acc, first);
  if (scenario_.heading_isolation()) {
    double d, dd, ddd;
    scenario_.isolation(t1, &d, &dd, &ddd);
    outer_ += d;
  }
  return acc;
}

void IncrementIntegrator::integrate_running(double t0, double t1, IntervalIntegrals* acc, bool first) {
  locate(t0);
  double pa = std::max(0.0, t0 - T0_);
  for (;;) {
    const StepCache& s = steps_[cur_step_];
    const double pb = t1 - T0_;
    if (!(pb > pa)) break;
    Piece kind;
    double end;
    if (pa < s.b1) {
      kind = Piece::kRampUp, end = s.b1;
    } else if (pa < s.b2) {
      kind = Piece::kCruise, end = s.b2;
    } else if (pa < s.b3) {
      kind = Piece::kRampDown, end = s.b3;
    } else {
      kind = Piece::kDwell, end = s.b4;
    }
    const bool last_step = cur_step_ + 1 == static_cast<int>(steps_.size());
    if (last_step && kind == Piece::kDwell) end = period_;
    const double e = std::min(pb, end);
    if (e > pa) {
      piece(s, kind, pa, e, start_after_ + T0_ + s.b0, acc, first);
      first = false;
    }
    if (pb <= end) break;
    pa = end;
    if (kind == Piece::kDwell) {  // the step ends: on to the next, or the next period
      if (!last_step) {
        ++cur_step_;
      } else {
        ++cur_period_;
        T0_ = static_cast<double>(cur_period_) * period_;
        prepare_period(cur_period_);
        cur_step_ = 0;
        pa = 0.0;
      }
    }
  }
  // Gimbal angles at t1.
  const StepCache& s = steps_[cur_step_];
  const double th = theta(s, (t1 - T0_) - s.b0);
  inner_ = s.inner_start + (s.inner_gimbal ? th : 0.0);
  outer_ = s.outer_start + (s.inner_gimbal ? 0.0 : th);
}

void IncrementIntegrator::piece(const StepCache& s, Piece kind, double pa, double pb, double base_t0,
                                IntervalIntegrals* acc, bool first) const {
  // The first piece of an interval is stored, later ones added: reading back freshly zeroed
  // memory would stall on store forwarding in the common one-piece case.
  const bool fast = options_.closed_form && static_base_;
  IntervalIntegrals r;
  if (fast && kind == Piece::kDwell) {
    const double L = pb - pa;
    if (first) {
      acc->dtheta = s.w_dwell * L;
      acc->dv = s.f_dwell * L;
      acc->f2 = s.f2_dwell * L;
      if (lever_) acc->dv_lever = s.lever_dwell * L;
    } else {
      acc->dtheta += s.w_dwell * L;
      acc->dv += s.f_dwell * L;
      acc->f2 += s.f2_dwell * L;
      if (lever_) acc->dv_lever += s.lever_dwell * L;
    }
    return;
  }
  if (scenario_.moving()) {
    piece_moving(s, pa, pb, base_t0, first ? acc : &r);
  } else if (fast && !lever_) {
    piece_moments(s, kind, pa, pb, first ? acc : &r);
  } else {
    piece_quadrature(s, pa, pb, base_t0, first ? acc : &r);
  }
  if (!first) {
    acc->dtheta += r.dtheta;
    acc->dv += r.dv;
    acc->f2 += r.f2;
    acc->dv_lever += r.dv_lever;
  }
}

// The profile angle τ into a step, by the formulas of rotation::sample() written in the same
// order, so the values are the same doubles, without its clamping and branching.
double IncrementIntegrator::theta(const StepCache& s, Piece kind, double tau) {
  const rotation::TrapezoidProfile& p = s.profile;
  switch (kind) {
    case Piece::kRampUp: return s.sign * (s.half_acc * tau * tau);
    case Piece::kCruise: return s.sign * (s.cruise0 + p.peak_rate * (tau - p.t_accel));
    case Piece::kRampDown: {
      const double r = s.t_rot - tau;
      return s.sign * (s.abs_angle - s.half_acc * r * r);
    }
    case Piece::kDwell: break;
  }
  return p.angle;
}

double IncrementIntegrator::theta(const StepCache& s, double tau) {
  const rotation::TrapezoidProfile& p = s.profile;
  if (s.t_rot == 0.0) return p.angle;
  if (tau < p.t_accel) return theta(s, Piece::kRampUp, tau);
  if (tau <= p.t_accel + p.t_cruise) return theta(s, Piece::kCruise, tau);
  if (tau < s.t_rot) return theta(s, Piece::kRampDown, tau);
  return p.angle;
}

void IncrementIntegrator::piece_moments(const StepCache& s, Piece kind, double pa, double pb,
                                        IntervalIntegrals* acc) const {
  const double L = pb - pa;
  const double ta = pa - s.b0, tb = pb - s.b0;
  const double tha = theta(s, kind, ta), thb = theta(s, kind, tb);
  double C1 = 0, S1 = 0, C2 = 0, S2 = 0;
  if (kind == Piece::kCruise) {
    // θ linear: ∫cos θ = L cos m sinc δ, ∫cos 2θ = L cos 2m sinc 2δ (m mid-angle, δ half-sweep).
    const double m = 0.5 * (tha + thb), d = 0.5 * (thb - tha);
    const double sm = std::sin(m), cm = std::cos(m);
    const double k1 = L * sinc(d), k2 = L * sinc(2.0 * d);
    C1 = k1 * cm;
    S1 = k1 * sm;
    C2 = k2 * (cm - sm) * (cm + sm);
    S2 = k2 * 2.0 * sm * cm;
  } else {
    const double mid = 0.5 * (ta + tb), half = 0.5 * L;
    for (int j = 0; j < gl_->n; ++j) {
      const double th = theta(s, kind, mid + half * gl_->x[j]);
      const double sn = std::sin(th), cs = std::cos(th);
      const double w = half * gl_->w[j];
      C1 += w * cs;
      S1 += w * sn;
      C2 += w * (cs - sn) * (cs + sn);
      S2 += w * 2.0 * sn * cs;
    }
  }
  acc->dtheta = s.wa * L + s.wb * C1 + s.wc * S1 + s.a * (thb - tha);
  acc->dv = s.fa * L + s.fb * C1 + s.fc * S1;
  for (int k = 0; k < 3; ++k) {
    const double al = s.fa(k), be = s.fb(k), ga = s.fc(k);
    acc->f2(k) = (al * al + 0.5 * (be * be + ga * ga)) * L + 0.5 * (be * be - ga * ga) * C2 + be * ga * S2 +
                  2.0 * al * be * C1 + 2.0 * al * ga * S1;
  }
}

void IncrementIntegrator::piece_quadrature(const StepCache& s, double pa, double pb, double base_t0,
                                           IntervalIntegrals* acc) const {
  // Nodes in step-local time τ = p − b0, whose rounding is that of τ, not of the period time.
  const double ta = pa - s.b0, tb = pb - s.b0;
  const double mid = 0.5 * (ta + tb), half = 0.5 * (pb - pa);
  const Vec3& w_ie_n = scenario_.w_ie_n();
  const Vec3& f_n = scenario_.f_n();
  Vec3 dtheta = Vec3::Zero(), dv = Vec3::Zero(), f2 = Vec3::Zero();
  Mat3 dv_lever = Mat3::Zero();
  for (int j = 0; j < gl_->n; ++j) {
    const double tau = mid + half * gl_->x[j];
    const double w = half * gl_->w[j];
    // Turntable: C_b_p = C_s·R(a, θ), ω_bp^p = θ̇ a, ω̇_bp^p = θ̈ a.
    Mat3 C_b_p = s.C_b_p_start;
    Vec3 w_bp = Vec3::Zero(), dw_bp = Vec3::Zero();
    if (rotating_ && s.t_rot > 0.0) {
      const rotation::ProfileSample ps = rotation::sample(s.profile, tau);
      C_b_p = s.C_b_p_start * rotation_matrix(s.a, ps.angle);
      w_bp = ps.rate * s.a;
      dw_bp = ps.acceleration * s.a;
    }
    // Base: ω_ib^b = C_b_n ω_ie^n + ω_nb^b, ω̇_ib^b = −ω_nb^b × (C_b_n ω_ie^n) + ω̇_nb^b.
    Mat3 C_n_b = C_n_b0_;
    Vec3 w_nb = Vec3::Zero(), dw_nb = Vec3::Zero();
    if (!static_base_) {
      const BaseState b = base_state(scenario_.base(), base_t0 + tau);
      C_n_b = b.C_n_b;
      w_nb = b.w_nb_b;
      dw_nb = b.dw_nb_b;
    }
    const Vec3 w_ie_b = C_n_b.transpose() * w_ie_n;
    const Vec3 w_ib_p = C_b_p.transpose() * (w_ie_b + w_nb);
    const Vec3 om = w_ib_p + w_bp;
    const Vec3 f = C_b_p.transpose() * (C_n_b.transpose() * f_n);
    dtheta += w * om;
    dv += w * f;
    if (lever_) {
      const Vec3 al = C_b_p.transpose() * (dw_nb - w_nb.cross(w_ie_b)) - w_bp.cross(w_ib_p) + dw_bp;
      for (int k = 0; k < 3; ++k) {
        const Vec3 r = lever_arm_.col(k);
        const Vec3 l = al.cross(r) + om.cross(om.cross(r));
        dv_lever.col(k) += w * l;
        const double fk = f(k) + l(k);
        f2(k) += w * fk * fk;
      }
    } else {
      f2 += w * f.cwiseProduct(f);
    }
  }
  acc->dtheta = dtheta;
  acc->dv = dv;
  acc->f2 = f2;
  acc->dv_lever = dv_lever;
}

void IncrementIntegrator::piece_moving(const StepCache& s, double pa, double pb, double base_t0,
                                       IntervalIntegrals* acc) const {
  const traj::Trajectory& tr = *scenario_.trajectory();
  const Vec3& o_b = scenario_.turntable().scheme().turntable.outer_axis_b;
  const bool isolate = scenario_.heading_isolation();
  const double ta = pa - s.b0, tb = pb - s.b0;
  Vec3 dtheta = Vec3::Zero(), dv = Vec3::Zero(), f2 = Vec3::Zero();
  Mat3 dv_lever = Mat3::Zero();
  double lo = ta;
  while (lo < tb) {
    // Split at the trajectory's knots, where its third derivative jumps (the rule is exact only
    // on smooth pieces).
    double hi = tb;
    const double k = tr.next_knot(base_t0 + lo) - base_t0;
    if (k > lo && k < tb) hi = k;
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    for (int j = 0; j < gl_->n; ++j) {
      const double tau = mid + half * gl_->x[j];
      const double w = half * gl_->w[j];
      Mat3 C_b_p = s.C_b_p_start;
      Vec3 w_bp = Vec3::Zero(), dw_bp = Vec3::Zero();
      if (rotating_ && s.t_rot > 0.0) {
        const rotation::ProfileSample ps = rotation::sample(s.profile, tau);
        C_b_p = s.C_b_p_start * rotation_matrix(s.a, ps.angle);
        w_bp = ps.rate * s.a;
        dw_bp = ps.acceleration * s.a;
      }
      const double t = base_t0 + tau;
      if (isolate) {
        // C_b_p ← R(o_b, δ)·C_b_p: ω_bp^p gains δ̇·u, u = C_p_b·o_b (unchanged by R(o_b, δ)), and
        // its derivative δ̈·u − δ̇·ω_s × u (ω_s the scheme's own rate).
        double d, dd, ddd;
        scenario_.isolation(t, &d, &dd, &ddd);
        const Vec3 u = C_b_p.transpose() * o_b;
        dw_bp += ddd * u - dd * w_bp.cross(u);
        w_bp += dd * u;
        C_b_p = rotation_matrix(o_b, d) * C_b_p;
      }
      const traj::VehicleState v = tr.at(t);
      const Vec3 w_ib_p = C_b_p.transpose() * v.w_ib_b;
      const Vec3 om = w_ib_p + w_bp;
      const Vec3 f = C_b_p.transpose() * v.f_b;
      dtheta += w * om;
      dv += w * f;
      if (lever_) {
        const Vec3 al = C_b_p.transpose() * v.dw_ib_b - w_bp.cross(w_ib_p) + dw_bp;
        for (int c = 0; c < 3; ++c) {
          const Vec3 r = lever_arm_.col(c);
          const Vec3 l = al.cross(r) + om.cross(om.cross(r));
          dv_lever.col(c) += w * l;
          const double fk = f(c) + l(c);
          f2(c) += w * fk * fk;
        }
      } else {
        f2 += w * f.cwiseProduct(f);
      }
    }
    lo = hi;
  }
  acc->dtheta = dtheta;
  acc->dv = dv;
  acc->f2 = f2;
  acc->dv_lever = dv_lever;
}

}  // namespace rinskit::imu
