#include "rinskit/earth/wgs84.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::earth {
namespace {
using units::deg;

TEST(Wgs84, NormalGravityKnownAnswers) {
  // TR8350.2 Table 3.4/3.5: γ at equator and pole.
  EXPECT_NEAR(normal_gravity(0.0, 0.0), 9.7803253359, 1e-10);
  EXPECT_NEAR(normal_gravity(90 * deg, 0.0), 9.8321849378, 1e-9);
  // The 1980 international gravity series 9.780327(1 + 0.0053024 sin²L − 0.0000058 sin²2L)
  // approximates Somigliana to a few µm/s².
  for (double lat : {10.0, 34.0, 45.0, 70.0}) {
    const double s1 = std::sin(lat * deg), s2 = std::sin(2 * lat * deg);
    EXPECT_NEAR(normal_gravity(lat * deg, 0.0),
                9.780327 * (1 + 0.0053024 * s1 * s1 - 0.0000058 * s2 * s2), 5e-6);
  }
  EXPECT_NEAR(normal_gravity(45 * deg, 0.0), 9.8061977693, 1e-9);
  // Free-air gradient ≈ −3.086e-6 s⁻² at mid latitude.
  const double grad = (normal_gravity(45 * deg, 100.0) - normal_gravity(45 * deg, 0.0)) / 100.0;
  EXPECT_NEAR(grad, -3.086e-6, 0.005e-6);
}

TEST(Wgs84, RadiiKnownAnswers) {
  EXPECT_NEAR(meridian_radius(0.0), 6335439.327, 1e-3);
  EXPECT_NEAR(prime_vertical_radius(0.0), 6378137.0, 1e-6);
  EXPECT_NEAR(meridian_radius(90 * deg), prime_vertical_radius(90 * deg), 1e-6);
  EXPECT_NEAR(prime_vertical_radius(90 * deg), 6399593.626, 1e-3);
}

TEST(Wgs84, EarthRateInEnu) {
  const Vec3 w = w_ie_n(34 * deg);
  EXPECT_NEAR(w.x(), 0.0, 0.0);
  EXPECT_NEAR(w.norm(), kOmegaIe, 1e-18);
  EXPECT_NEAR(std::atan2(w.z(), w.y()), 34 * deg, 1e-15);
  // ECEF check: Ω ẑ_e expressed in ENU.
  const Mat3 Cen = C_e_n(34 * deg, 108 * deg);
  EXPECT_MAT_NEAR(Cen.transpose() * Vec3(0, 0, kOmegaIe), w, 1e-18);
}

TEST(Wgs84, TransportRateMatchesFiniteDifferenceOfPosition) {
  // Moving North at 10 m/s: the n frame rotates about −East at vN/(RM+h).
  const Geodetic p{30 * deg, 0.0, 100.0};
  const Vec3 w = w_en_n(p, Vec3(0.0, 10.0, 0.0));
  EXPECT_NEAR(w.x(), -10.0 / (meridian_radius(p.lat) + 100.0), 1e-18);
  EXPECT_NEAR(w.y(), 0.0, 0.0);
}

TEST(Wgs84, EcefOfPolesAndEquator) {
  EXPECT_MAT_NEAR(geodetic_to_ecef({0, 0, 0}), Vec3(kA, 0, 0), 1e-6);
  EXPECT_MAT_NEAR(geodetic_to_ecef({90 * deg, 0, 0}), Vec3(0, 0, kB), 1e-6);
}

}  // namespace
}  // namespace rinskit::earth
