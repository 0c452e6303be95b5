#include "rinskit/synthesis/linear_model.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/increments.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::synthesis {
namespace {

using filter::kNumNavStates;
using filter::StateMat;

// Times closer than this [s] are the same cut of a rotation.
constexpr double kTimeTol = 1e-12;

BlockTransition blocks_of(const StateMat& Phi) {
  BlockTransition t;
  t.nav = Phi.topLeftCorner<kNumNavStates, kNumNavStates>();
  t.gamma = Phi.topRightCorner<kNumNavStates, kNumSensorStates>();
  return t;
}

// The linearisation point of the IMU at attitude C_n_p turning at w_bp_p on the site.
filter::LinearizationPoint point_at(const Mat3& C_n_p, const Vec3& w_bp_p, const analysis::SiteOptions& site) {
  analysis::Segment seg;
  seg.C_n_p = C_n_p;
  seg.w_ip_p = w_bp_p + C_n_p.transpose() * earth::w_ie_n(site.latitude);
  return analysis::segment_point(seg, site);
}

}  // namespace

BlockTransition BlockTransition::then(const BlockTransition& next) const {
  BlockTransition out;
  out.nav = next.nav * nav;
  out.gamma = next.nav * gamma + next.gamma;
  return out;
}

filter::StateMat BlockTransition::full() const {
  StateMat Phi = StateMat::Identity();
  Phi.topLeftCorner<kNumNavStates, kNumNavStates>() = nav;
  Phi.topRightCorner<kNumNavStates, kNumSensorStates>() = gamma;
  return Phi;
}

filter::StateMat model_matrix(const filter::LinearizationPoint& p, bool hold_vertical) {
  StateMat A = filter::system_matrix(p);
  if (hold_vertical) {
    A.row(filter::kVel + 2).setZero();
    A.row(filter::kHeight).setZero();
  }
  return A;
}

BlockTransition dwell_transition(const Mat3& C_n_p, double duration, const analysis::SiteOptions& site,
                                 bool hold_vertical) {
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("a dwell must last a finite, non-negative time");
  const StateMat A = model_matrix(point_at(C_n_p, Vec3::Zero(), site), hold_vertical);
  return blocks_of(filter::transition_matrix(A, duration));
}

NavExponential::NavExponential(const analysis::SiteOptions& site, bool hold_vertical)
    : A_(model_matrix(point_at(Mat3::Identity(), Vec3::Zero(), site), hold_vertical)) {}

const NavMat& NavExponential::operator()(double x) {
  auto it = cache_.find(x);
  if (it == cache_.end())
    it = cache_.emplace(x, filter::transition_matrix(A_, x).topLeftCorner<kNumNavStates, kNumNavStates>()).first;
  return it->second;
}

std::vector<BlockTransition> rotation_transitions(const Mat3& C_n_p0, const Vec3& u_p, const rotation::TrapezoidProfile& p,
                                                  const std::vector<double>& times, const analysis::SiteOptions& site,
                                                  const LinearModelOptions& opt, NavExponential* exp_f) {
  if (!(opt.max_piece_angle > 0.0) || opt.gauss_points < 1 || opt.gauss_points > imu::kMaxGaussPoints)
    throw std::invalid_argument("the quadrature needs a positive piece angle and 1 to 12 points");
  const double T = p.duration();
  for (size_t i = 0; i < times.size(); ++i)
    if (!(times[i] >= -kTimeTol && times[i] <= T + kTimeTol) || (i > 0 && times[i] < times[i - 1]))
      throw std::invalid_argument(fmt::format("rotation times must be ascending within [0, {} s]", T));

  // F is the same at every attitude and rate (static base); exp(F·x) is needed for a few
  // distinct x only (piece lengths and node offsets), so they are kept.
  std::optional<NavExponential> own;
  if (!exp_f) exp_f = &own.emplace(site, opt.hold_vertical);
  NavExponential& expF = *exp_f;
  auto G_at = [&](double s) -> NavSensorMat {
    const rotation::ProfileSample ps = rotation::sample(p, s);
    const Mat3 C = C_n_p0 * rotation_matrix(u_p, ps.angle);
    const StateMat A = model_matrix(point_at(C, ps.rate * u_p, site), opt.hold_vertical);
    return A.topRightCorner<kNumNavStates, kNumSensorStates>();
  };
  // The rate of a trapezoid keeps its sign: θ in the rotation's sense grows in magnitude.
  const double sense = p.angle < 0.0 ? -1.0 : 1.0;

  std::vector<double> cuts = {0.0, p.t_accel, p.t_accel + p.t_cruise, T};
  for (double t : times) cuts.push_back(std::clamp(t, 0.0, T));
  std::sort(cuts.begin(), cuts.end());
  const imu::GaussLegendre& gl = imu::gauss_legendre(opt.gauss_points);

  std::vector<BlockTransition> out;
  out.reserve(times.size());
  NavSensorMat gamma = NavSensorMat::Zero();
  double t = 0.0;
  size_t next_time = 0;
  auto emit = [&] {
    while (next_time < times.size() && std::abs(std::clamp(times[next_time], 0.0, T) - t) <= kTimeTol) {
      BlockTransition b;
      b.nav = expF(t);
      b.gamma = gamma;
      out.push_back(b);
      ++next_time;
    }
  };
  emit();
  for (size_t c = 1; c < cuts.size(); ++c) {
    const double a = t, b = cuts[c];
    if (b - a <= kTimeTol) continue;
    const double span = sense * (rotation::sample(p, b).angle - rotation::sample(p, a).angle);
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(span) / opt.max_piece_angle)));
    const double h = (b - a) / pieces;
    for (int k = 0; k < pieces; ++k) {
      const double lo = a + k * h, mid = lo + 0.5 * h;
      NavSensorMat piece = NavSensorMat::Zero();
      for (int q = 0; q < gl.n; ++q) {
        const double s = mid + 0.5 * h * gl.x[static_cast<size_t>(q)];
        // Key the exponential by the offset within a piece: the same for every piece of length h.
        piece.noalias() += (0.5 * h * gl.w[static_cast<size_t>(q)]) * (expF(0.5 * h * (1.0 - gl.x[static_cast<size_t>(q)])) * G_at(s));
      }
      gamma = expF(h) * gamma + piece;
    }
    t = b;
    emit();
  }
  return out;
}

InitialErrors initial_errors(const imu::ImuErrorModel& model, const Mat3& C_n_p0) {
  using namespace imu;
  InitialErrors out;
  const ErrorMask active = model.active();
  const ErrorMask held = kGyroBias | kGyroScaleFactor | kGyroMisalignment | kAccelBias | kAccelScaleFactor |
                         kAccelMisalignment;
  out.modelled = active & held;
  out.not_modelled = active & ~held;
  auto part = [](const Mat3& M, bool diag, bool off) {
    Mat3 o = Mat3::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if ((i == j && diag) || (i != j && off)) o(i, j) = M(i, j);
    return o;
  };
  const Mat3 E = part(model.gyro.E, active & kGyroScaleFactor, active & kGyroMisalignment);
  const Mat3 K = part(model.accel.K, active & kAccelScaleFactor, active & kAccelMisalignment);
  // E = L + S: S = U − Uᵀ from the strict upper triangle U, L = E − S lower triangular.
  const Mat3 U = E.triangularView<Eigen::StrictlyUpper>();
  const Mat3 S = U - U.transpose();
  const Mat3 L = E - S;
  const Vec3 sigma(S(2, 1), S(0, 2), S(1, 0));  // S = [σ×]
  filter::StateVec& x = out.x0;
  x.segment<3>(filter::kAtt) = -C_n_p0 * sigma;
  if (active & kGyroBias) x.segment<3>(filter::kGyroBias) = model.gyro.bias;
  if (active & kAccelBias) x.segment<3>(filter::kAccelBias) = model.accel.bias;
  filter::set_sensor_matrices(L, K - S, &x);
  return out;
}

double horizontal_error(const NavVec& x, const analysis::SiteOptions& site) {
  const double north = x(filter::kLat) * (earth::meridian_radius(site.latitude) + site.height);
  const double east =
      x(filter::kLon) * (earth::prime_vertical_radius(site.latitude) + site.height) * std::cos(site.latitude);
  return std::hypot(east, north);
}

NavigationErrors propagate_navigation(const rotation::Scheme& scheme, const analysis::SiteOptions& site,
                                      const filter::StateVec& x0, double duration, double dwell_sample,
                                      const LinearModelOptions& opt) {
  if (!(duration > 0.0) || !std::isfinite(duration)) throw std::invalid_argument("the duration must be positive");
  if (!(dwell_sample > 0.0)) throw std::invalid_argument("the dwell sampling interval must be positive");
  const rotation::TurntableMotion motion(scheme);
  const auto& steps = motion.steps();
  const Mat3 C_b_p0 = motion.C_b_p(0.0, 0.0);
  const Mat3 C_map = site.C_n_p0 ? Mat3(*site.C_n_p0 * C_b_p0.transpose()) : Mat3::Identity();
  if (!steps.empty() && (steps.back().C_b_p_end - steps.front().C_b_p_start).cwiseAbs().maxCoeff() > 1e-9)
    throw std::invalid_argument(fmt::format("scheme '{}' does not return to its start attitude; the fast model "
                                            "needs every period to repeat the first",
                                            scheme.name));
  // One period's transitions: rotation, then the dwell in equal pieces of at most dwell_sample.
  struct Piece {
    BlockTransition tr;
    double dt = 0.0;
    int step = 0;
    bool rotation = false;
    bool sample = true;  // errors compared at its end
  };
  std::vector<Piece> period;
  for (size_t k = 0; k < steps.size(); ++k) {
    const rotation::ResolvedStep& r = steps[k];
    const rotation::TrapezoidProfile prof = rotation::make_profile(r.step.angle, r.step.rate, r.step.acceleration);
    if (r.step.angle != 0.0)
      period.push_back({rotation_transitions(C_map * r.C_b_p_start, r.axis_p, prof, {prof.duration()}, site, opt).back(),
                        prof.duration(), static_cast<int>(k), true, !(r.step.dwell > 0.0)});
    if (r.step.dwell > 0.0) {
      const int n = std::max(1, static_cast<int>(std::ceil(r.step.dwell / dwell_sample - 1e-9)));
      const BlockTransition d = dwell_transition(C_map * r.C_b_p_end, r.step.dwell / n, site, opt.hold_vertical);
      for (int j = 0; j < n; ++j) period.push_back({d, r.step.dwell / n, static_cast<int>(k), false, true});
    }
  }
  const SensorVec s = x0.tail<kNumSensorStates>();
  NavVec x = x0.head<kNumNavStates>();
  NavigationErrors out;
  auto record = [&] {
    out.max_abs_dv = out.max_abs_dv.cwiseMax(x.segment<3>(filter::kVel).cwiseAbs());
    out.final_horizontal = horizontal_error(x, site);
    out.max_horizontal = std::max(out.max_horizontal, out.final_horizontal);
    ++out.samples;
  };
  record();
  if (period.empty()) {  // no motion: one dwell at the start attitude
    const int n = std::max(1, static_cast<int>(std::ceil(duration / dwell_sample)));
    const BlockTransition d = dwell_transition(C_map * C_b_p0, duration / n, site, opt.hold_vertical);
    for (int j = 0; j < n; ++j) {
      x = d.nav * x + d.gamma * s;
      record();
    }
    return out;
  }
  double t = 0.0;
  for (size_t i = 0;; i = (i + 1) % period.size()) {
    const Piece& pc = period[i];
    if (t + pc.dt > duration * (1.0 + 1e-15)) {
      // The run ends within this piece: its part up to the end.
      const double rest = duration - t;
      if (rest > kTimeTol) {
        const rotation::ResolvedStep& r = steps[static_cast<size_t>(pc.step)];
        BlockTransition part;
        if (pc.rotation) {
          const rotation::TrapezoidProfile prof = rotation::make_profile(r.step.angle, r.step.rate, r.step.acceleration);
          part = rotation_transitions(C_map * r.C_b_p_start, r.axis_p, prof, {rest}, site, opt).back();
        } else {
          part = dwell_transition(C_map * r.C_b_p_end, rest, site, opt.hold_vertical);
        }
        x = part.nav * x + part.gamma * s;
        record();
      }
      break;
    }
    x = pc.tr.nav * x + pc.tr.gamma * s;
    t += pc.dt;
    if (pc.sample) record();
  }
  return out;
}

}  // namespace rinskit::synthesis
