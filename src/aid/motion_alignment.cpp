#include "rinskit/aid/motion_alignment.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <limits>
#include <cmath>
#include <stdexcept>

#include "rinskit/math/so3.hpp"

namespace rinskit::aid {

namespace {
// ω_ie×v − g^n with g^n = (0, 0, −γ).
Vec3 integrand(const Vec3& v_n, const earth::Geodetic& pos) {
  return earth::w_ie_n(pos.lat).cross(v_n) + Vec3(0.0, 0.0, earth::normal_gravity(pos.lat, pos.h));
}
}  // namespace

InMotionAligner::InMotionAligner(double dt) : dt_(dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("in-motion alignment: dt must be > 0");
}

void InMotionAligner::push(const Vec3& dtheta, const Vec3& dv) {
  if (!started_) return;
  // α += C_p0_p(t_{k−1})·(Δv + ½Δθ×Δv): the specific force at mid-sample, to second order.
  alpha_ += q_p0_p_ * (dv + 0.5 * dtheta.cross(dv));
  q_p0_p_ = (q_p0_p_ * rv2q(dtheta)).normalized();
  samples_since_fix_ += 1.0;
}

void InMotionAligner::add_fix(const Vec3& v_n, const earth::Geodetic& pos) {
  if (!v_n.allFinite() || !std::isfinite(pos.lat) || !std::isfinite(pos.h) || std::abs(pos.lat) > 1.5707)
    throw std::invalid_argument("in-motion alignment: a fix must be finite and off the poles");
  const Vec3 w_in = earth::w_ie_n(pos.lat) + earth::w_en_n(pos, v_n);
  const Vec3 term = integrand(v_n, pos);
  if (!started_) {
    started_ = true;
  } else {
    const double T = samples_since_fix_ * dt_;
    if (T <= 0.0) return;  // two fixes at one sample
    // n turns at ω_in^n (trapezoid over the interval), then the integrand's trapezoid in n(0).
    const Quat q_prev = q_n0_n_;
    q_n0_n_ = (q_n0_n_ * rv2q(0.5 * (last_w_in_ + w_in) * T)).normalized();
    integral_ += 0.5 * (q_prev * last_term_ + q_n0_n_ * term) * T;
  }
  samples_since_fix_ = 0.0;
  last_term_ = term;
  last_w_in_ = w_in;
  const Vec3 beta = q_n0_n_ * v_n + integral_;
  sum_ba_ += beta * alpha_.transpose();
  sum_bbt_ += beta * beta.transpose();
  sum_b_ += beta;
  sum_a_ += alpha_;
  sum_aa_ += alpha_.squaredNorm();
  ++pairs_;
}

Mat3 InMotionAligner::B() const { return sum_ba_ - sum_b_ * sum_a_.transpose() / pairs_; }

Mat3 InMotionAligner::F() const {
  const Mat3 bbt = sum_bbt_ - sum_b_ * sum_b_.transpose() / pairs_;
  return bbt.trace() * Mat3::Identity() - bbt;
}

namespace {
Mat3 best_rotation(const Mat3& B, Vec3* sv, double* trace) {
  const Eigen::JacobiSVD<Mat3> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Vec3 s = svd.singularValues();
  if (sv) *sv = s;
  if (trace) *trace = s(0) + s(1) + d * s(2);
  return svd.matrixU() * Vec3(1.0, 1.0, d).asDiagonal() * svd.matrixV().transpose();
}
}  // namespace

Mat3 InMotionAligner::C_n_p() const {
  if (pairs_ < 3) throw std::logic_error("in-motion alignment: at least three fixes are needed");
  const Mat3 C_n0_p0 = best_rotation(B(), nullptr, nullptr);
  return orthonormalize(q_n0_n_.toRotationMatrix().transpose() * C_n0_p0 * q_p0_p_.toRotationMatrix());
}

Vec3 InMotionAligner::singular_values() const {
  Vec3 s = Vec3::Zero();
  if (pairs_ > 0) best_rotation(B(), &s, nullptr);
  return s;
}

double InMotionAligner::residual() const {
  if (pairs_ < 3) return 0.0;
  double tr = 0.0;
  best_rotation(B(), nullptr, &tr);
  const double bb = (sum_bbt_ - sum_b_ * sum_b_.transpose() / pairs_).trace();
  const double aa = sum_aa_ - sum_a_.squaredNorm() / pairs_;
  // Three degrees of freedom of the rotation and three of v(0) are fitted.
  return std::sqrt(std::max(0.0, (bb + aa - 2.0 * tr) / std::max(1, pairs_ - 2)));
}

Vec3 InMotionAligner::sigma() const {
  const double inf = std::numeric_limits<double>::infinity();
  if (pairs_ < 3) return Vec3::Constant(inf);
  const Mat3 F = this->F();
  const Eigen::SelfAdjointEigenSolver<Mat3> es(F);
  const Vec3 ev = es.eigenvalues();
  if (!(ev(0) > 1e-12 * ev(2))) {
    // The axis of the smallest information is undetermined; the others from the rest.
    Vec3 s;
    const Mat3 V = es.eigenvectors();
    for (int i = 0; i < 3; ++i) s(i) = std::abs(V(i, 0)) > 1e-3 ? inf : 0.0;
    const double m = residual() / std::sqrt(3.0);
    for (int i = 0; i < 3; ++i)
      if (s(i) == 0.0) s(i) = m / std::sqrt(std::max(ev(1), 1e-300));
    return s;
  }
  const Mat3 P = (residual() * residual() / 3.0) * F.inverse();
  return P.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace rinskit::aid
