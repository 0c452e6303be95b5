#include "rinskit/nav/nav_state.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::nav {
namespace {

TEST(Misalignment, SignFollowsTheConvention) {
  // C_n'_p = (I − [φ×])·C_n_p ≈ rv2m(−φ)·C_n_p: the computed frame is rotated by −φ.
  const Mat3 C = a2m(Vec3(0.1, -0.2, 0.3));
  const Vec3 phi(1e-4, -2e-4, 3e-4);
  EXPECT_MAT_NEAR(misalignment(rv2m(-phi) * C, C), phi, 1e-15);
  EXPECT_MAT_NEAR(misalignment(C, C), Vec3::Zero(), 1e-15);
}

TEST(PositionErrorEnu, MetresFromAngles) {
  const earth::Geodetic truth{30.0 * units::deg, 114.0 * units::deg, 100.0};
  earth::Geodetic est = truth;
  est.lat += 1e-6;
  est.lon -= 2e-6;
  est.h += 3.0;
  const Vec3 e = position_error_enu(est, truth);
  const double rm = earth::meridian_radius(truth.lat) + truth.h;
  const double rn = earth::prime_vertical_radius(truth.lat) + truth.h;
  EXPECT_NEAR(e.x(), -2e-6 * rn * std::cos(truth.lat), 1e-9);
  EXPECT_NEAR(e.y(), 1e-6 * rm, 1e-9);
  EXPECT_NEAR(e.z(), 3.0, 1e-12);
  // Across the ±180° meridian the longitude difference wraps.
  earth::Geodetic a{0.0, M_PI - 1e-7, 0.0}, b{0.0, -M_PI + 1e-7, 0.0};
  EXPECT_NEAR(position_error_enu(a, b).x(), -2e-7 * earth::kA, 1e-6);
}

// offset_enu is position_error_enu's inverse at p: a 12 m mast's offset comes back exactly (both
// use p's radii), the latitude step is that of the meridian radius, and going back from the
// offset point (whose radii differ by its 12 m of height) misses by the second order, |d|²/R.
TEST(OffsetEnu, InvertsPositionErrorEnu) {
  const earth::Geodetic p{36.06 * units::deg, 120.32 * units::deg, 5.0};
  const Vec3 d(0.5, -3.0, 12.0);
  const earth::Geodetic q = offset_enu(p, d);
  EXPECT_LT((position_error_enu(q, p) - d).norm(), 1e-9);
  EXPECT_NEAR(q.lat - p.lat, -3.0 / (earth::meridian_radius(p.lat) + p.h), 1e-15);  // rad (6 nm)
  EXPECT_DOUBLE_EQ(q.h, 17.0);
  const double second_order = d.squaredNorm() / earth::kA;  // 2.3e-5 m
  EXPECT_LT((position_error_enu(offset_enu(q, -d), p)).norm(), second_order);
}

TEST(BodyAttitude, ComposesWithTheGimbals) {
  const Mat3 C_n_b = a2m(Vec3(0.01, 0.02, -1.0));
  const Mat3 C_b_p = rotation_matrix(Vec3::UnitX(), 0.5 * M_PI);
  EXPECT_MAT_NEAR(body_attitude(m2q(C_n_b * C_b_p), C_b_p), C_n_b, 1e-15);
}

}  // namespace
}  // namespace rinskit::nav
