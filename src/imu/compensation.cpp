#include "rinskit/imu/compensation.hpp"

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "rinskit/math/so3.hpp"

namespace rinskit::imu {

Compensator::Compensator(const ImuErrorModel& cal, double dt) : dt_(dt), inv_dt_(1.0 / dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("compensation: dt must be positive and finite");
  std::string why;
  if (!cal.is_valid(&why)) throw std::invalid_argument("compensation: " + why);
  const ErrorMask on = cal.active();
  auto has = [&](ErrorTerm t) { return (on & t) != 0; };
  Mat3 E = Mat3::Zero(), K = Mat3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j ? has(kGyroScaleFactor) : has(kGyroMisalignment)) E(i, j) = cal.gyro.E(i, j);
      if (i == j ? has(kAccelScaleFactor) : has(kAccelMisalignment)) K(i, j) = cal.accel.K(i, j);
    }
  const Mat3 I = Mat3::Identity();
  if (std::abs((I + E).determinant()) < 1e-6 || std::abs((I + K).determinant()) < 1e-6)
    throw std::invalid_argument("compensation: the scale-factor matrix I + E_g or I + K_a is singular");
  E_inv_ = (I + E).inverse();
  K_ = I + K;
  K_inv_ = K_.inverse();
  if (has(kGyroBias)) eps_ = cal.gyro.bias;
  if (has(kAccelBias)) nabla_ = cal.accel.bias;
  nonlin_ = has(kAccelNonlinearity);
  if (nonlin_) k2_ = cal.accel.nonlinearity;
  lever_on_ = has(kAccelLeverArm);
  if (lever_on_) lever_ = cal.accel.lever_arm;
  if (has(kAccelTimeOffset)) tau_ = cal.accel.time_offset;
}

void Compensator::apply(Vec3* dtheta, Vec3* dv) {
  // Products by 1/dt, not divisions by dt: a division's latency stalled a third of this
  // function (perf, bench/aided_bench).
  const double h = dt_, inv_h = inv_dt_;
  const Vec3 dth = E_inv_ * (*dtheta - eps_ * h);
  // The two mean rates before this one, for α (angular_acceleration()).
  if (have_prev_) {
    w_prev2_ = w_prev_;
    w_prev_ = w_;
  }
  w_ = dth * inv_h;
  if (!have_prev_) w_prev_ = w_prev2_ = w_;
  have_prev_ = true;

  Vec3 y = *dv - nabla_ * h;
  if (!nonlin_ && !lever_on_ && tau_ == 0.0) {
    // The common case (a calibrated IMU without the optional terms): one product.
    const Vec3 out = K_inv_ * y;
    f_ = out * inv_h;
    *dtheta = dth;
    *dv = out;
    return;
  }
  f_ = K_inv_ * y * inv_h;
  if (nonlin_) {
    // The nonlinearity acts on the sensed force s: y/h = (I + K_a)·s + K2 ⊙ s². One fixed-point
    // step takes the error of s from K2·f² (≈ 3e-4 m/s²) to (K2·f)² of that.
    f_ = K_inv_ * (y * inv_h - k2_.cwiseProduct(f_.cwiseProduct(f_)));
    y -= k2_.cwiseProduct(f_.cwiseProduct(f_)) * h;
  }
  const Vec3 alpha = angular_acceleration();
  if (lever_on_) {
    // Accelerometer k senses e_k·(α×r_k + ω×(ω×r_k)) through row k of I + K_a.
    for (int k = 0; k < 3; ++k) {
      const Vec3 r = lever_.col(k);
      const Vec3 l = alpha.cross(r) + w_.cross(w_.cross(r));
      y(k) -= K_.row(k).dot(l) * h;
    }
  }
  Vec3 out = K_inv_ * y;
  if (tau_ != 0.0) {
    // The accelerometers saw the specific force τ earlier, resolved in the IMU axes of then:
    // f(t − τ) = f − τ·ḟ + ½τ²·f̈ with ḟ = −ω×f and f̈ = −α×f + ω×(ω×f) (f^n constant), so
    // f = f̃ − τω×f̃ + ½τ²(ω×(ω×f̃) + α×f̃) to second order (the third is below 1e-9 of f at
    // 5 ms and 10°/s).
    const Vec3 a = w_ * tau_;
    const Vec3 c = a.cross(out);
    out += -c + 0.5 * a.cross(c) + (0.5 * tau_ * tau_) * alpha.cross(out);
  }
  *dtheta = dth;
  *dv = out;
}

}  // namespace rinskit::imu
