#include "rinskit/imu/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "imu/imu_test_support.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::imu {
namespace {
using units::deg;

// Central differences: step 1e-4 s gives truncation ~ h²·ω³ ≈ 1e-10 relative and round-off
// ~ eps/h ≈ 1e-12 (Ceres numerical_derivatives.rst); tolerances sit above both.
constexpr double kH = 1e-4;
constexpr double kRateTol = 1e-10;   // [rad/s]
constexpr double kAccTol = 1e-7;     // [rad/s²]: differences of differences

BaseMotion swaying() {
  BaseMotion b = test::site();
  b.pitch = 2 * deg;
  b.roll = -1 * deg;
  b.heading = 120 * deg;
  b.sway_pitch = {4 * deg, 9.0, 0.2};
  b.sway_roll = {8 * deg, 12.0, 1.1};
  b.sway_heading = {3 * deg, 15.0, -0.4};
  return b;
}

// ω from the change of a DCM: log(C(t−h)ᵀ C(t+h)) / 2h.
Vec3 rate_from(const Mat3& Ca, const Mat3& Cb) { return m2rv(Ca.transpose() * Cb) / (2 * kH); }

TEST(BaseState, SwayRateMatchesFiniteDifferencesOfAttitude) {
  const BaseMotion b = swaying();
  for (double t : {0.0, 1.3, 4.0, 7.7, 33.3}) {
    const BaseState s = base_state(b, t);
    EXPECT_MAT_NEAR(s.w_nb_b, rate_from(base_state(b, t - kH).C_n_b, base_state(b, t + kH).C_n_b), kRateTol) << t;
    const Vec3 dw = (base_state(b, t + kH).w_nb_b - base_state(b, t - kH).w_nb_b) / (2 * kH);
    EXPECT_MAT_NEAR(s.dw_nb_b, dw, kAccTol) << t;
    EXPECT_MAT_NEAR(s.C_n_b, a2m(s.att), 0.0);
  }
  // Mean attitude: heading is clockwise, so yaw = −heading.
  BaseMotion still = test::site();
  still.heading = 90 * deg;
  EXPECT_MAT_NEAR(base_state(still, 5.0).C_n_b * Vec3::UnitY(), Vec3(1, 0, 0), 1e-15);  // body y points East
}

// ω_ip^p against the inertial attitude C_i_p = C_i_e(t)·C_e_n·C_n_p(t), C_i_e = Rz(Ωt).
TEST(RinsScenario, ImuRateAndAccelerationMatchFiniteDifferences) {
  const RinsScenario sc(swaying(), io::load_scheme("fan48"));
  const double W = sc.base().earth_rate;
  const Mat3 C_e_n = earth::C_e_n(sc.base().position.lat, sc.base().position.lon);
  auto C_i_p = [&](double t) { return Mat3(rotation_matrix(Vec3::UnitZ(), W * t) * C_e_n * sc.at(t).C_n_p); };
  // A ramp, a cruise, a dwell, an outer-gimbal cruise, a later period.
  for (double t : {0.5, 4.0, 15.0, 24.0, 1000.0 + 4.0}) {
    const TruthState s = sc.at(t);
    EXPECT_MAT_NEAR(s.w_ip_p, rate_from(C_i_p(t - kH), C_i_p(t + kH)), kRateTol) << t;
    const Vec3 dw = (sc.at(t + kH).w_ip_p - sc.at(t - kH).w_ip_p) / (2 * kH);
    EXPECT_MAT_NEAR(s.dw_ip_p, dw, kAccTol) << t;
    EXPECT_MAT_NEAR(s.C_n_p, s.C_n_b * s.C_b_p, 1e-15);
    EXPECT_MAT_NEAR(s.f_ip_p, s.C_n_p.transpose() * sc.f_n(), 1e-14);
  }
}

TEST(RinsScenario, StaticBaseIsStaticAndOnTheGeoid) {
  BaseMotion b = test::site(34.0);
  b.heading = 45 * deg;
  const RinsScenario sc(b, io::load_scheme("none"));
  const TruthState s = sc.at(123.0);
  EXPECT_NEAR(s.f_ip_p.norm(), earth::normal_gravity(b.position.lat, b.position.h), 1e-14);
  EXPECT_MAT_NEAR(s.v_n, Vec3::Zero(), 0.0);
  EXPECT_MAT_NEAR(s.w_ip_p, s.C_n_p.transpose() * earth::w_ie_n(b.position.lat), 1e-20);
  EXPECT_NEAR(yaw_to_heading(m2a(s.C_n_b).z()), 45 * deg, 1e-15);
}

// A vehicle that accelerates, turns and climbs in a moderate sea.
std::shared_ptr<const traj::Trajectory> moving(bool sea = true) {
  traj::TrajectorySpec t;
  t.start.position = {34 * deg, 108.9 * deg, 5.0};
  t.start.heading = 60 * deg;
  traj::Segment a;
  a.kind = traj::SegmentKind::kAccelerate;
  a.speed = 8.0, a.duration = 30.0;
  traj::Segment turn;
  turn.kind = traj::SegmentKind::kTurn;
  turn.angle = 120 * deg, turn.rate = 3 * deg;
  traj::Segment c;
  c.kind = traj::SegmentKind::kCruise;
  c.duration = 1e4;
  t.segments = {a, turn, c};
  if (sea) traj::named_sea_state("moderate", &t.sea);
  return std::make_shared<const traj::Trajectory>(t);
}

// On a trajectory: ω_ip^p against C_i_p = C_i_e(t)·C_e_n(L(t), λ(t))·C_n_p(t), which checks the
// composition with the gimbals, the transport rate and heading isolation's added outer rate.
TEST(RinsScenario, MovingBaseRatesMatchFiniteDifferences) {
  for (const char* name : {"fan48", "yuan16"}) {
    rotation::Scheme scheme = io::load_scheme(name);
    scheme.turntable.heading_isolation = std::string(name) == "yuan16";
    const RinsScenario sc(moving(), scheme);
    ASSERT_TRUE(sc.moving());
    EXPECT_EQ(sc.heading_isolation(), scheme.turntable.heading_isolation);
    const double W = sc.base().earth_rate;
    auto C_i_p = [&](double t) {
      const TruthState s = sc.at(t);
      return Mat3(rotation_matrix(Vec3::UnitZ(), W * t) * earth::C_e_n(s.position.lat, s.position.lon) * s.C_n_p);
    };
    for (double t : {0.5, 4.3, 15.2, 33.3, 45.1, 81.7, 1007.3}) {  // off the profile corners
      const TruthState s = sc.at(t);
      EXPECT_MAT_NEAR(s.w_ip_p, rate_from(C_i_p(t - kH), C_i_p(t + kH)), kRateTol) << name << " " << t;
      const Vec3 dw = (sc.at(t + kH).w_ip_p - sc.at(t - kH).w_ip_p) / (2 * kH);
      EXPECT_MAT_NEAR(s.dw_ip_p, dw, kAccTol) << name << " " << t;
      EXPECT_MAT_NEAR(s.C_n_p, s.C_n_b * s.C_b_p, 1e-15);
      const traj::VehicleState v = sc.trajectory()->at(t);
      EXPECT_MAT_NEAR(s.f_ip_p, s.C_n_p.transpose() * v.f_n, 1e-13);
      EXPECT_MAT_NEAR(s.v_n, v.v_n, 0.0);
    }
  }
}

// Heading isolation on a level vehicle (no sea): the IMU's attitude in n is the bench scheme's
// at the start heading, exactly, however the vehicle turns.
TEST(RinsScenario, HeadingIsolationKeepsTheBenchAttitudeInN) {
  rotation::Scheme scheme = io::load_scheme("yuan16");
  scheme.turntable.heading_isolation = true;
  const RinsScenario sc(moving(false), scheme);
  BaseMotion bench = test::site();
  bench.heading = 60 * deg;
  const RinsScenario fixed(bench, io::load_scheme("yuan16"));
  double max_dev = 0;
  for (double t = 0; t < 300; t += 0.7) {
    const Mat3 d = sc.at(t).C_n_p * fixed.at(t).C_n_p.transpose();
    max_dev = std::max(max_dev, m2rv(d).norm());
  }
  EXPECT_LT(max_dev, 1e-13);  // round-off of the angles (π-sized) only
  // Without isolation the vehicle's 120° turn shows in full.
  const RinsScenario plain(moving(false), io::load_scheme("yuan16"));
  EXPECT_NEAR(m2rv(plain.at(250.0).C_n_p * fixed.at(250.0).C_n_p.transpose()).norm(), 120 * deg, 1e-9);
  // The isolation angle is the yaw change, about U (yuan16's outer axis is +U): δ = −Δyaw = +Δheading.
  EXPECT_NEAR(sc.at(250.0).isolation, 120 * deg, 1e-12);
}

TEST(RinsScenario, HeadingIsolationNeedsAVerticalOuterAxisAndTheRates) {
  rotation::Scheme fan = io::load_scheme("fan48");  // outer axis N: cannot isolate yaw
  fan.turntable.heading_isolation = true;
  try {
    RinsScenario sc(moving(), fan);
    ADD_FAILURE();
  } catch (const rotation::SchemeError& e) {
    EXPECT_EQ(e.field(), "heading_isolation");
    EXPECT_NE(std::string(e.what()).find("vertical"), std::string::npos) << e.what();
  }
  rotation::Scheme yuan = io::load_scheme("yuan16");
  yuan.turntable.heading_isolation = true;
  yuan.turntable.max_rate = 11 * deg;  // the scheme's 10°/s plus the 3°/s turn does not fit
  try {
    RinsScenario sc(moving(false), yuan);
    ADD_FAILURE();
  } catch (const rotation::SchemeError& e) {
    EXPECT_EQ(e.field(), "max_rate");
    EXPECT_NE(std::string(e.what()).find("max_rate 11 deg/s"), std::string::npos) << e.what();
  }
}

TEST(BaseMotion, RejectsInvalid) {
  BaseMotion b = test::site();
  std::string why;
  EXPECT_TRUE(b.is_valid(&why));
  b.sway_roll = {1 * deg, 0.0, 0.0};
  EXPECT_FALSE(b.is_valid(&why));
  EXPECT_NE(why.find("roll"), std::string::npos);
  b = test::site();
  b.position.lat = 2.0;
  EXPECT_FALSE(b.is_valid(&why));
  EXPECT_THROW(RinsScenario(b, io::load_scheme("none")), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::imu
