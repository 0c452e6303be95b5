// The body rate from Euler angles against the attitude matrix itself: skew(ω_nb^b) = C_b_n·Ċ_n_b
// by central differences of a2m, and ω̇ by central differences of ω (an independent answer).
#include "rinskit/math/euler_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/math/so3.hpp"

namespace rinskit {
namespace {

// A smooth attitude history: each angle a sum of a ramp and a sinusoid, with exact derivatives.
struct Motion {
  Vec3 at(double t) const { return Vec3(0.3 * std::sin(0.7 * t) + 0.05 * t, -0.2 * std::cos(1.3 * t), 1.1 * t + 0.4 * std::sin(0.5 * t)); }
  Vec3 rate(double t) const { return Vec3(0.21 * std::cos(0.7 * t) + 0.05, 0.26 * std::sin(1.3 * t), 1.1 + 0.2 * std::cos(0.5 * t)); }
  Vec3 accel(double t) const { return Vec3(-0.147 * std::sin(0.7 * t), 0.338 * std::cos(1.3 * t), -0.1 * std::sin(0.5 * t)); }
};

TEST(EulerKinematics, BodyRateIsTheAttitudeMatrixDerivative) {
  const Motion m;
  const double h = 1e-5;
  for (double t : {0.0, 0.4, 1.7, 3.3, 8.9}) {
    Vec3 w, dw;
    euler_body_rate(m.at(t), m.rate(t), m.accel(t), &w, &dw);
    const Mat3 dC = (a2m(m.at(t + h)) - a2m(m.at(t - h))) / (2 * h);
    const Mat3 W = a2m(m.at(t)).transpose() * dC;  // skew(ω_nb^b)
    EXPECT_NEAR(W(2, 1), w.x(), 1e-9) << t;
    EXPECT_NEAR(W(0, 2), w.y(), 1e-9) << t;
    EXPECT_NEAR(W(1, 0), w.z(), 1e-9) << t;
    EXPECT_NEAR(W(0, 1) + W(1, 0), 0.0, 1e-9) << t;  // skew-symmetric
    Vec3 wp, wm, unused;
    euler_body_rate(m.at(t + h), m.rate(t + h), m.accel(t + h), &wp, &unused);
    euler_body_rate(m.at(t - h), m.rate(t - h), m.accel(t - h), &wm, &unused);
    EXPECT_LT(((wp - wm) / (2 * h) - dw).norm(), 1e-8) << t;
  }
}

}  // namespace
}  // namespace rinskit
