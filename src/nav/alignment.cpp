#include "rinskit/nav/alignment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/math/so3.hpp"

namespace rinskit::nav {

Mat3 coarse_alignment(const Vec3& w_ip_p, const Vec3& f_p, double lat) {
  if (!w_ip_p.allFinite() || !f_p.allFinite() || !std::isfinite(lat))
    throw std::invalid_argument("coarse alignment: the mean rate, specific force and latitude must be finite");
  if (!(std::abs(lat) < 0.5 * M_PI))
    throw std::invalid_argument(fmt::format("coarse alignment: latitude {} deg is at or beyond a pole", lat * 180.0 / M_PI));
  // Both vectors and their cross product must be non-zero, else the frame B is undefined (and
  // Eigen's normalized() would leave a zero column: a "rotation" that is not one).
  if (!(f_p.norm() > 0.0) || !(w_ip_p.norm() > 0.0) || !(f_p.cross(w_ip_p).norm() > 0.0))
    throw std::invalid_argument(
        "coarse alignment: the mean angular rate is zero or parallel to the mean specific force, so the heading "
        "is undefined: too few samples in the coarse window (lengthen it), a log without rotation data, or an "
        "IMU at a pole");
  const Vec3 up(0.0, 0.0, 1.0);
  const Vec3 w_ie = earth::w_ie_n(lat);
  Mat3 A, B;
  const Vec3 a2 = up.cross(w_ie).normalized();
  A.col(0) = up;
  A.col(1) = a2;
  A.col(2) = up.cross(a2);
  const Vec3 b1 = f_p.normalized();
  const Vec3 b2 = b1.cross(w_ip_p).normalized();
  B.col(0) = b1;
  B.col(1) = b2;
  B.col(2) = b1.cross(b2);
  return A * B.transpose();
}

void CoarseAligner::push_turning(const Vec3& dtheta, const Vec3& dv, const Mat3& C_b_p0, const Mat3& C_b_p1) {
  // C_b(k−1)_b(k) = C_b_p(k−1)·C_p(k−1)_p(k)·C_p_b(k) with C_p(k−1)_p(k) ≈ R(Δθ): the turntable's
  // rotation cancels, the Earth rate remains (to the coning error of one sample, ~1e-10 rad).
  sum_dtheta_ += m2rv(C_b_p0 * rv2m(dtheta) * C_b_p1.transpose());
  // Specific force resolved at mid-interval: C_b_p(mid)·Δv ≈ ½(C_b_p0 + C_b_p1)·Δv.
  sum_dv_ += 0.5 * (C_b_p0 + C_b_p1) * dv;
  ++count_;
}

Mat3 CoarseAligner::C_n_p(double lat, double dt, const Mat3& C_b_p_end) const {
  if (count_ <= 0) throw std::invalid_argument("coarse alignment: no samples were pushed");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument(fmt::format("coarse alignment: the sampling interval must be positive and finite, got {} s", dt));
  const double T = static_cast<double>(count_) * dt;
  return coarse_alignment(sum_dtheta_ / T, sum_dv_ / T, lat) * C_b_p_end;
}

bool FineAlignmentOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (samples_per_update < 1 || samples_per_update > 4) return fail("samples_per_update must be 1 to 4");
  if (!(initial_attitude_sigma.minCoeff() > 0.0)) return fail("initial attitude sigma must be > 0");
  if (!(initial_velocity_sigma > 0.0)) return fail("initial velocity sigma must be > 0");
  if (!(gyro_bias_sigma >= 0.0) || !(accel_bias_sigma >= 0.0)) return fail("bias sigmas must be >= 0");
  if (!(angle_random_walk >= 0.0) || !(velocity_random_walk >= 0.0)) return fail("random walks must be >= 0");
  if (!(velocity_noise > 0.0)) return fail("velocity noise must be > 0");
  if (!(measurement_interval > 0.0) || !std::isfinite(measurement_interval))
    return fail("measurement interval must be > 0 and finite");
  if (!initial_attitude_sigma.allFinite() || !std::isfinite(initial_velocity_sigma) || !std::isfinite(gyro_bias_sigma) ||
      !std::isfinite(accel_bias_sigma) || !std::isfinite(angle_random_walk) || !std::isfinite(velocity_random_walk) ||
      !std::isfinite(velocity_noise) || !std::isfinite(restart_heading_sigma))
    return fail("every sigma and noise must be finite");
  if (!(restart_heading_sigma >= 0.0)) return fail("restart heading sigma must be >= 0");
  return true;
}

Vec3 attitude_sigma(const Mat3& C_n_b, const Mat3& P_phi) {
  const double h = 1e-6;  // rad: central differences of m2a, truncation ~h² ≈ 1e-12
  Mat3 J;
  for (int j = 0; j < 3; ++j) {
    const Vec3 e = Vec3::Unit(j) * h;
    Vec3 d = m2a(rv2m(e) * C_n_b) - m2a(rv2m(-e) * C_n_b);
    for (int i = 0; i < 3; ++i) d(i) = wrap_pi(d(i));
    J.col(j) = d / (2.0 * h);
  }
  const Mat3 S = J * P_phi * J.transpose();
  return S.diagonal().cwiseMax(0.0).cwiseSqrt();
}

namespace {
// Runs in FineAligner's initialiser list, before the navigator is built from the options.
StrapdownOptions strapdown_options(const FineAlignmentOptions& o, double h) {
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument("fine alignment: " + why);
  StrapdownOptions s;
  s.samples_per_update = o.samples_per_update;
  s.vertical = VerticalChannel::kFree;  // the vertical velocity is measured (zero) too
  s.reference_height = h;
  s.gravity_offset = o.gravity_offset;
  return s;
}
NavState initial_state(const Mat3& C_n_p0, const earth::Geodetic& site) {
  NavState s;
  s.q_n_p = m2q(C_n_p0);
  s.pos = site;
  return s;
}
}  // namespace

FineAligner::FineAligner(const Mat3& C_n_p0, const earth::Geodetic& site, double dt,
                         const FineAlignmentOptions& options)
    : opt_(options),
      dt_(dt),
      site_(site),
      sd_(initial_state(C_n_p0, site), dt, strapdown_options(options, site.h)) {
  reset_covariance(opt_.initial_attitude_sigma);
  updates_per_measurement_ =
      static_cast<int>(std::clamp(std::round(opt_.measurement_interval / sd_.update_interval()), 1.0, 1e9));
}

void FineAligner::reset_covariance(const Vec3& attitude_sigma) {
  P_.setZero();
  P_.block<3, 3>(kAtt, kAtt) = attitude_sigma.cwiseAbs2().asDiagonal();
  P_.block<3, 3>(kVel, kVel) = Mat3::Identity() * (opt_.initial_velocity_sigma * opt_.initial_velocity_sigma);
  P_.block<3, 3>(kGyro, kGyro) = Mat3::Identity() * (opt_.gyro_bias_sigma * opt_.gyro_bias_sigma);
  P_.block<3, 3>(kAccel, kAccel) = Mat3::Identity() * (opt_.accel_bias_sigma * opt_.accel_bias_sigma);
}

void FineAligner::push(const Vec3& dtheta, const Vec3& dv) {
  if (!sd_.push(dtheta - gyro_bias_ * dt_, dv - accel_bias_ * dt_)) return;
  predict();
  if (++since_measurement_ >= updates_per_measurement_) {
    since_measurement_ = 0;
    measure();
  }
}

FineAligner::StateMat FineAligner::error_model(const Mat3& C_n_p, const earth::Geodetic& pos, double gravity) {
  // The 12 states are a layout of the one error model (filter/error_dynamics.hpp): φ, δv, ε, ∇
  // on a static base at a known position. The base is static, so the specific force in n is
  // (0, 0, γ): the measured f_n of one update carries the base's vibration, which would make
  // the tilt look observable (as in a manoeuvre) and the filter overconfident.
  static const filter::StateLayout kLayout = filter::StateLayout::alignment();
  static_assert(kAtt == 0 && kVel == 3 && kGyro == 6 && kAccel == 9 && kStates == 12);
  return filter::system_matrix(filter::static_point(C_n_p, pos.lat, pos.h, gravity), kLayout);
}

void FineAligner::predict() {
  // Φ = I + F·T (first order; |F·T| < 1e-4).
  const double T = sd_.update_interval();
  const StateMat F = error_model(sd_.state().q_n_p.toRotationMatrix(), sd_.state().pos, sd_.gravity());
  const StateMat Phi = StateMat::Identity() + F * T;
  P_ = Phi * P_ * Phi.transpose();
  const double qa = opt_.angle_random_walk * opt_.angle_random_walk * T;
  const double qv = opt_.velocity_random_walk * opt_.velocity_random_walk * T;
  for (int i = 0; i < 3; ++i) {
    P_(kAtt + i, kAtt + i) += qa;
    P_(kVel + i, kVel + i) += qv;
  }
}

void FineAligner::measure() {
  // z = v_n − 0 = δv + noise; H = [0 I 0 0]. Joseph form keeps P symmetric positive.
  const Vec3 z = sd_.state().v_n;
  const Mat<kStates, 3> PHt = P_.block<kStates, 3>(0, kVel);
  Mat3 S = P_.block<3, 3>(kVel, kVel);
  S.diagonal().array() += opt_.velocity_noise * opt_.velocity_noise;
  const Mat<kStates, 3> K = PHt * S.inverse();
  const StateVec x = K * z;
  StateMat IKH = StateMat::Identity();
  IKH.block<kStates, 3>(0, kVel) -= K;
  P_ = IKH * P_ * IKH.transpose();
  P_ += K * (opt_.velocity_noise * opt_.velocity_noise) * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());

  // Closed-loop feedback: C_n_p ← rv2m(φ)·C_n'_p, v ← v − δv, biases accumulate; x ← 0.
  NavState s = sd_.state();
  s.q_n_p = (rv2q(x.segment<3>(kAtt)) * s.q_n_p).normalized();
  s.v_n -= x.segment<3>(kVel);
  s.pos = site_;  // the position is known
  sd_.set_state(s);
  gyro_bias_ += x.segment<3>(kGyro);
  accel_bias_ += x.segment<3>(kAccel);

  if (!restarted_ && opt_.restart_heading_sigma > 0.0 &&
      std::sqrt(P_(kAtt + 2, kAtt + 2)) < opt_.restart_heading_sigma) {
    restarted_ = true;
    gyro_bias_.setZero();
    accel_bias_.setZero();
    reset_covariance(
        Vec3(opt_.initial_attitude_sigma.x(), opt_.initial_attitude_sigma.y(), opt_.restart_heading_sigma));
  }
}

AlignmentResult FineAligner::result(const Mat3& C_b_p) const {
  AlignmentResult r;
  r.q_n_p = sd_.state().q_n_p;
  r.C_n_b = body_attitude(r.q_n_p, C_b_p);
  r.att = m2a(r.C_n_b);
  r.P_phi = P_.block<3, 3>(kAtt, kAtt);
  r.sigma_att = attitude_sigma(r.C_n_b, r.P_phi);
  r.gyro_bias_p = gyro_bias_;
  r.accel_bias_p = accel_bias_;
  r.sigma_gyro_bias = P_.block<3, 3>(kGyro, kGyro).diagonal().cwiseSqrt();
  r.sigma_accel_bias = P_.block<3, 3>(kAccel, kAccel).diagonal().cwiseSqrt();
  r.v_n = sd_.state().v_n;
  r.duration = elapsed();
  return r;
}

}  // namespace rinskit::nav
