#include "rinskit/math/so3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "support/eigen_matchers.hpp"

namespace rinskit {
namespace {
constexpr double kPi = std::numbers::pi;
// Round-off of a few 3x3 products of unit-size numbers.
constexpr double kTight = 32 * 2.2e-16;

TEST(So3, SkewIsCrossProduct) {
  const Vec3 a(1.0, -2.0, 3.0), b(0.5, 4.0, -1.0);
  EXPECT_MAT_NEAR(skew(a) * b, a.cross(b), kTight);
}

TEST(So3, QuarterTurnAboutZMapsXToY) {
  const Mat3 R = rotation_matrix(Vec3::UnitZ(), kPi / 2);
  EXPECT_MAT_NEAR(R * Vec3::UnitX(), Vec3::UnitY(), kTight);
  EXPECT_MAT_NEAR(R * Vec3::UnitY(), -Vec3::UnitX(), kTight);
}

TEST(So3, QuarterTurnAboutXMapsZToMinusY) {
  EXPECT_MAT_NEAR(rotation_matrix(Vec3::UnitX(), kPi / 2) * Vec3::UnitZ(), -Vec3::UnitY(), kTight);
}

TEST(So3, ExpLogRoundTripOverSweepIncludingZeroAndPi) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01;
  const double angles[] = {0.0, 1e-12, 1e-8, 1e-4, 0.1, 1.0, 3.0, kPi - 1e-6, kPi - 1e-10, kPi};
  for (double th : angles) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 u = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
      const Vec3 rv = u * th;
      const Mat3 C = rv2m(rv);
      EXPECT_LT(orthonormality_error(C), kTight);
      EXPECT_NEAR(C.determinant(), 1.0, kTight);
      const Vec3 back = m2rv(C);
      if (th < kPi - 1e-9) {
        EXPECT_MAT_NEAR(back, rv, 1e-15 + 1e-13 * th) << "theta " << th;
      } else {
        // At π, rv and −rv are the same rotation.
        EXPECT_MAT_NEAR(rv2m(back), C, 1e-9);
      }
      EXPECT_MAT_NEAR(q2m(rv2q(rv)), C, kTight);
      EXPECT_QUAT_NEAR(m2q(C), rv2q(rv), 1e-13);
    }
  }
}

TEST(So3, SmallAngleSeriesMatchesClosedForm) {
  const Vec3 rv(3e-5, -2e-5, 1e-5);
  const Mat3 C = rv2m(rv);
  // Second-order expansion I + S + S²/2 is exact to O(θ³) ≈ 1e-14.
  const Mat3 S = skew(rv);
  EXPECT_MAT_NEAR(C, Mat3::Identity() + S + 0.5 * S * S, 1e-14);
  EXPECT_MAT_NEAR(q2rv(rv2q(rv)), rv, 1e-20);
}

TEST(So3, AttitudeAnglesRoundTrip) {
  const Vec3 att(0.1, -0.7, 2.5);
  EXPECT_MAT_NEAR(m2a(a2m(att)), att, 1e-14);
  // Definition: C_n_b = Rz(yaw) Rx(pitch) Ry(roll).
  const Mat3 ref = rotation_matrix(Vec3::UnitZ(), att.z()) * rotation_matrix(Vec3::UnitX(), att.x()) *
                   rotation_matrix(Vec3::UnitY(), att.y());
  EXPECT_MAT_NEAR(a2m(att), ref, kTight);
}

TEST(So3, HeadingIsClockwiseFromNorth) {
  // Yaw +90° turns the body's forward axis (y) from North to West: heading 270°.
  const Mat3 C = a2m(Vec3(0, 0, kPi / 2));
  EXPECT_MAT_NEAR(C * Vec3::UnitY(), -Vec3::UnitX(), kTight);
  EXPECT_NEAR(yaw_to_heading(kPi / 2), 1.5 * kPi, 1e-15);
  EXPECT_NEAR(heading_to_yaw(kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(yaw_to_heading(0.0), 0.0, 0.0);
}

TEST(So3, OrthonormalizeRemovesSmallPerturbation) {
  Mat3 C = rv2m(Vec3(0.3, 0.2, -0.1));
  Mat3 P = C;
  P(0, 1) += 1e-6;
  const Mat3 O = orthonormalize(P);
  EXPECT_LT(orthonormality_error(O), kTight);
  EXPECT_MAT_NEAR(O, C, 1e-6);
}

TEST(So3, WrapPi) {
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(-kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(0.5), 0.5, 0.0);
}

}  // namespace
}  // namespace rinskit
