#include "rinskit/imu/scenario.hpp"

#include "rinskit/math/euler_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::imu {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Value, first and second derivative of mean + A sin(2πt/T + φ).
struct Osc {
  double x, dx, ddx;
};
Osc oscillate(double mean, const Sway& s, double t) {
  if (!s.active()) return {mean, 0.0, 0.0};
  const double w = kTwoPi / s.period;
  const double arg = w * t + s.phase;
  const double sn = std::sin(arg), cs = std::cos(arg);
  return {mean + s.amplitude * sn, s.amplitude * w * cs, -s.amplitude * w * w * sn};
}
}  // namespace

bool BaseMotion::is_valid(std::string* why) const {
  auto bad = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!std::isfinite(position.lat) || !std::isfinite(position.lon) || !std::isfinite(position.h))
    return bad("the position must be finite");
  if (std::abs(position.lat) > std::numbers::pi / 2) return bad("the latitude must be within ±90 deg");
  if (!std::isfinite(pitch) || !std::isfinite(roll) || !std::isfinite(heading))
    return bad("the attitude must be finite");
  if (!std::isfinite(earth_rate)) return bad("the Earth rate must be finite");
  const Sway* s[] = {&sway_pitch, &sway_roll, &sway_heading};
  const char* names[] = {"pitch", "roll", "heading"};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(s[k]->amplitude) || !std::isfinite(s[k]->period) || !std::isfinite(s[k]->phase))
      return bad(fmt::format("the {} sway must be finite", names[k]));
    if (s[k]->active() && !(s[k]->period > 0.0))
      return bad(fmt::format("the {} sway needs a period > 0", names[k]));
  }
  return true;
}

BaseState base_state(const BaseMotion& base, double t) {
  const Osc th = oscillate(base.pitch, base.sway_pitch, t);
  const Osc ga = oscillate(base.roll, base.sway_roll, t);
  const Osc hd = oscillate(base.heading, base.sway_heading, t);
  // yaw = −heading.
  const Osc ps{-hd.x, -hd.dx, -hd.ddx};
  BaseState s;
  s.att = Vec3(th.x, ga.x, ps.x);
  s.C_n_b = a2m(s.att);
  euler_body_rate(s.att, Vec3(th.dx, ga.dx, ps.dx), Vec3(th.ddx, ga.ddx, ps.ddx), &s.w_nb_b, &s.dw_nb_b);
  return s;
}

RinsScenario::RinsScenario(const BaseMotion& base, const rotation::Scheme& scheme)
    : base_(base), turntable_(scheme) {
  std::string why;
  if (!base_.is_valid(&why)) throw std::invalid_argument("base motion: " + why);
  const double L = base_.position.lat;
  w_ie_n_ = Vec3(0.0, base_.earth_rate * std::cos(L), base_.earth_rate * std::sin(L));
  f_n_ = Vec3(0.0, 0.0, earth::normal_gravity(L, base_.position.h));
}

RinsScenario::RinsScenario(std::shared_ptr<const traj::Trajectory> trajectory, const rotation::Scheme& scheme)
    : turntable_(scheme), trajectory_(std::move(trajectory)) {
  if (!trajectory_) throw std::invalid_argument("moving base: no trajectory");
  const traj::TrajectorySpec& sp = trajectory_->spec();
  base_.position = sp.start.position;
  base_.heading = sp.start.heading;
  base_.earth_rate = sp.earth_rate;
  const double L = base_.position.lat;
  w_ie_n_ = Vec3(0.0, base_.earth_rate * std::cos(L), base_.earth_rate * std::sin(L));
  f_n_ = Vec3(0.0, 0.0, earth::normal_gravity(L, base_.position.h));
  const rotation::Turntable& geo = scheme.turntable;
  if (!geo.heading_isolation) return;
  // The outer gimbal must turn about the vehicle's yaw axis z_b (U) for it to cancel yaw.
  const double c = geo.outer_axis_b.dot(Vec3::UnitZ());
  if (!(std::abs(std::abs(c) - 1.0) < 1e-12))
    throw rotation::SchemeError(-1, "heading_isolation",
                                fmt::format("heading isolation needs the outer gimbal axis vertical in the body (U or "
                                            "-U), but scheme '{}' has it along ({:g}, {:g}, {:g}) (E, N, U)",
                                            scheme.name, geo.outer_axis_b.x(), geo.outer_axis_b.y(),
                                            geo.outer_axis_b.z()));
  isolation_sign_ = -c;
  yaw0_ = trajectory_->at(0.0).att.z();
  // Limits: the scheme's own outer rate and acceleration plus the vehicle's yaw.
  double rate = 0.0, acc = 0.0;
  for (const rotation::ResolvedStep& r : turntable_.steps())
    if (r.gimbal == rotation::Gimbal::kOuter) {
      rate = std::max(rate, r.profile.peak_rate);
      acc = std::max(acc, r.profile.acceleration);
    }
  const double need_rate = rate + trajectory_->max_yaw_rate();
  const double need_acc = acc + trajectory_->max_yaw_acceleration();
  if (need_rate > geo.max_rate)
    throw rotation::SchemeError(
        -1, "max_rate",
        fmt::format("heading isolation: the outer gimbal would need {:.4g} deg/s (scheme {:.4g} + vehicle yaw {:.4g}), "
                    "beyond the turntable's max_rate {:.4g} deg/s",
                    need_rate / units::deg, rate / units::deg, trajectory_->max_yaw_rate() / units::deg,
                    geo.max_rate / units::deg));
  if (need_acc > geo.max_acceleration)
    throw rotation::SchemeError(
        -1, "max_acceleration",
        fmt::format("heading isolation: the outer gimbal would need {:.4g} deg/s^2 (scheme {:.4g} + vehicle yaw "
                    "{:.4g}), beyond the turntable's max_acceleration {:.4g} deg/s^2",
                    need_acc / units::deg, acc / units::deg, trajectory_->max_yaw_acceleration() / units::deg,
                    geo.max_acceleration / units::deg));
}

void RinsScenario::isolation(double t, double* d, double* dd, double* ddd) const {
  if (isolation_sign_ == 0.0) {
    *d = *dd = *ddd = 0.0;
    return;
  }
  double yaw, rate, acc;
  trajectory_->yaw(t, &yaw, &rate, &acc);
  *d = isolation_sign_ * (yaw - yaw0_);
  *dd = isolation_sign_ * rate;
  *ddd = isolation_sign_ * acc;
}

TruthState RinsScenario::at(double t) const {
  if (trajectory_) return at_moving(t);
  TruthState s;
  s.t = t;
  s.position = base_.position;
  const BaseState b = base_state(base_, t);
  s.att_b = b.att;
  s.C_n_b = b.C_n_b;
  s.w_nb_b = b.w_nb_b;
  const rotation::TurntableState tt = turntable_.at(t);
  s.inner = tt.inner;
  s.outer = tt.outer;
  s.step = tt.step;
  s.phase = tt.phase;
  s.C_b_p = tt.C_b_p;
  s.C_n_p = s.C_n_b * s.C_b_p;
  // Gimbal rates: C_b_p = R(o_b, θo)·C0·R(i_p, θi) ⇒ ω_bp^p = θ̇i·i_p + θ̇o·u, u = C_p_b·o_b,
  // and u̇ = −ω_bp^p × u, so ω̇_bp^p = θ̈i·i_p + θ̈o·u − θ̇o·θ̇i·(i_p × u).
  const rotation::Turntable& geo = turntable_.scheme().turntable;
  const Vec3 u = s.C_b_p.transpose() * geo.outer_axis_b;
  const Vec3 w_bp_p = tt.inner_rate * geo.inner_axis_p + tt.outer_rate * u;
  const Vec3 dw_bp_p = tt.inner_acc * geo.inner_axis_p + tt.outer_acc * u -
                       tt.outer_rate * tt.inner_rate * geo.inner_axis_p.cross(u);
  // ω_ib^b = C_b_n ω_ie^n + ω_nb^b, with d/dt(C_b_n) = −[ω_nb^b×]C_b_n.
  const Vec3 w_ie_b = s.C_n_b.transpose() * w_ie_n_;
  const Vec3 w_ib_b = w_ie_b + b.w_nb_b;
  const Vec3 dw_ib_b = -b.w_nb_b.cross(w_ie_b) + b.dw_nb_b;
  // ω_ip^p = C_p_b ω_ib^b + ω_bp^p, with d/dt(C_p_b) = −[ω_bp^p×]C_p_b.
  const Vec3 w_ib_p = s.C_b_p.transpose() * w_ib_b;
  s.w_ip_p = w_ib_p + w_bp_p;
  s.dw_ip_p = s.C_b_p.transpose() * dw_ib_b - w_bp_p.cross(w_ib_p) + dw_bp_p;
  s.f_ip_p = s.C_n_p.transpose() * f_n_;
  return s;
}

TruthState RinsScenario::at_moving(double t) const {
  TruthState s;
  s.t = t;
  const traj::VehicleState v = trajectory_->at(t);
  s.position = v.position;
  s.v_n = v.v_n;
  s.att_b = v.att;
  s.C_n_b = v.C_n_b;
  s.w_nb_b = v.w_nb_b;
  rotation::TurntableState tt = turntable_.at(t);
  const rotation::Turntable& geo = turntable_.scheme().turntable;
  double d = 0, dd = 0, ddd = 0;
  isolation(t, &d, &dd, &ddd);
  s.C_b_p = tt.C_b_p;
  if (d != 0.0) s.C_b_p = rotation_matrix(geo.outer_axis_b, d) * tt.C_b_p;
  // R(o_b, θo + δ) = R(o_b, δ)·R(o_b, θo): isolation adds δ to the outer angle and its rates.
  tt.outer += d;
  tt.outer_rate += dd;
  tt.outer_acc += ddd;
  s.inner = tt.inner;
  s.outer = tt.outer;
  s.isolation = d;
  s.step = tt.step;
  s.phase = tt.phase;
  s.C_n_p = s.C_n_b * s.C_b_p;
  const Vec3 u = s.C_b_p.transpose() * geo.outer_axis_b;
  const Vec3 w_bp_p = tt.inner_rate * geo.inner_axis_p + tt.outer_rate * u;
  const Vec3 dw_bp_p = tt.inner_acc * geo.inner_axis_p + tt.outer_acc * u -
                       tt.outer_rate * tt.inner_rate * geo.inner_axis_p.cross(u);
  const Vec3 w_ib_p = s.C_b_p.transpose() * v.w_ib_b;
  s.w_ip_p = w_ib_p + w_bp_p;
  s.dw_ip_p = s.C_b_p.transpose() * v.dw_ib_b - w_bp_p.cross(w_ib_p) + dw_bp_p;
  s.f_ip_p = s.C_b_p.transpose() * v.f_b;
  return s;
}

}  // namespace rinskit::imu
