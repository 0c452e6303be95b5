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

TEST(BodyAttitude, ComposesWithTheGimbals) {
  const Mat3 C_n_b = a2m(Vec3(0.01, 0.02, -1.0));
  const Mat3 C_b_p = rotation_matrix(Vec3::UnitX(), 0.5 * M_PI);
  EXPECT_MAT_NEAR(body_attitude(m2q(C_n_b * C_b_p), C_b_p), C_n_b, 1e-15);
}

}  // namespace
}  // namespace rinskit::nav
