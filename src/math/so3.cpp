#include "rinskit/math/so3.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace rinskit {
namespace {
constexpr double kPi = std::numbers::pi;

// sin(x)/x and (1 − cos x)/x², with series where the closed form loses digits.
void rodrigues_coefficients(double theta, double& a, double& b) {
  const double t2 = theta * theta;
  if (t2 < 1e-8) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / t2;
  }
}
}  // namespace

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Mat3 rotation_matrix(const Vec3& unit_axis, double angle) { return rv2m(unit_axis * angle); }

Mat3 rv2m(const Vec3& rv) {
  double a = 0.0;
  double b = 0.0;
  rodrigues_coefficients(rv.norm(), a, b);
  const Mat3 S = skew(rv);
  return Mat3::Identity() + a * S + b * S * S;
}

Vec3 m2rv(const Mat3& C) { return q2rv(m2q(C)); }

Quat rv2q(const Vec3& rv) {
  const double theta = rv.norm();
  const double half = 0.5 * theta;
  const double t2 = half * half;
  // sin(θ/2)/θ with a series near 0.
  const double s = t2 < 1e-8 ? 0.5 * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)) : std::sin(half) / theta;
  return Quat(std::cos(half), s * rv.x(), s * rv.y(), s * rv.z());
}

Vec3 q2rv(const Quat& q_in) {
  Quat q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double n = v.norm();
  // θ = 2·atan2(|v|, w) is accurate near 0 and near π, unlike acos(w).
  const double theta = 2.0 * std::atan2(n, q.w());
  if (n < 1e-12) {
    return (2.0 / q.w()) * (1.0 - n * n / (3.0 * q.w() * q.w())) * v;
  }
  return (theta / n) * v;
}

Quat m2q(const Mat3& C) {
  // Shepperd: pick the largest of w², x², y², z² to divide by.
  const double tr = C.trace();
  const double d[4] = {tr, C(0, 0), C(1, 1), C(2, 2)};
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (d[i] > d[k]) k = i;
  double w = 0.0, x = 0.0, y = 0.0, z = 0.0;
  if (k == 0) {
    w = 0.5 * std::sqrt(1.0 + tr);
    const double f = 0.25 / w;
    x = (C(2, 1) - C(1, 2)) * f;
    y = (C(0, 2) - C(2, 0)) * f;
    z = (C(1, 0) - C(0, 1)) * f;
  } else if (k == 1) {
    x = 0.5 * std::sqrt(1.0 + 2.0 * C(0, 0) - tr);
    const double f = 0.25 / x;
    w = (C(2, 1) - C(1, 2)) * f;
    y = (C(0, 1) + C(1, 0)) * f;
    z = (C(0, 2) + C(2, 0)) * f;
  } else if (k == 2) {
    y = 0.5 * std::sqrt(1.0 + 2.0 * C(1, 1) - tr);
    const double f = 0.25 / y;
    w = (C(0, 2) - C(2, 0)) * f;
    x = (C(0, 1) + C(1, 0)) * f;
    z = (C(1, 2) + C(2, 1)) * f;
  } else {
    z = 0.5 * std::sqrt(1.0 + 2.0 * C(2, 2) - tr);
    const double f = 0.25 / z;
    w = (C(1, 0) - C(0, 1)) * f;
    x = (C(0, 2) + C(2, 0)) * f;
    y = (C(1, 2) + C(2, 1)) * f;
  }
  Quat q(w, x, y, z);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  q.normalize();
  return q;
}

Mat3 q2m(const Quat& q) { return q.toRotationMatrix(); }

Mat3 a2m(const Vec3& att) {
  const double sp = std::sin(att.x()), cp = std::cos(att.x());
  const double sr = std::sin(att.y()), cr = std::cos(att.y());
  const double sy = std::sin(att.z()), cy = std::cos(att.z());
  Mat3 C;
  C << cy * cr - sy * sp * sr, -sy * cp, cy * sr + sy * sp * cr,  //
      sy * cr + cy * sp * sr, cy * cp, sy * sr - cy * sp * cr,    //
      -cp * sr, sp, cp * cr;
  return C;
}

Vec3 m2a(const Mat3& C) {
  const double pitch = std::asin(std::clamp(C(2, 1), -1.0, 1.0));
  double roll = 0.0;
  double yaw = 0.0;
  if (std::abs(C(2, 1)) < 1.0 - 1e-12) {
    roll = std::atan2(-C(2, 0), C(2, 2));
    yaw = std::atan2(-C(0, 1), C(1, 1));
  } else {
    // Pitch ±90°: roll and yaw are not separable; put it all in yaw.
    yaw = std::atan2(C(1, 0), C(0, 0));
  }
  return Vec3(pitch, roll, yaw);
}

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double yaw_to_heading(double yaw) {
  double h = std::fmod(-yaw, 2.0 * kPi);
  if (h < 0.0) h += 2.0 * kPi;
  if (h >= 2.0 * kPi) h -= 2.0 * kPi;
  return h;
}

double heading_to_yaw(double heading) { return wrap_pi(-heading); }

Mat3 orthonormalize(const Mat3& C) {
  Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

double orthonormality_error(const Mat3& C) {
  return (C.transpose() * C - Mat3::Identity()).cwiseAbs().maxCoeff();
}

}  // namespace rinskit
