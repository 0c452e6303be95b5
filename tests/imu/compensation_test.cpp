#include "rinskit/imu/compensation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "imu/imu_test_support.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::imu {
namespace {
using units::arcsec;
using units::ppm;

// Every deterministic term the compensation removes, at sizes of a navigation-grade IMU
// before calibration (the PSINS default calibration errors, in rinskit's sign).
ImuErrorModel full_errors(double time_offset) {
  ImuErrorModel m = perfect_imu();
  m.gyro.bias = Vec3(0.1, -0.2, 0.3) * units::deg_per_h;
  m.gyro.E << -10 * ppm, 10 * arcsec, 20 * arcsec, 30 * arcsec, -20 * ppm, 40 * arcsec, 50 * arcsec, 60 * arcsec,
      -30 * ppm;
  m.accel.bias = Vec3(100, -200, 300) * units::ug;
  m.accel.K << 10 * ppm, -5 * arcsec, 7 * arcsec, 10 * arcsec, 20 * ppm, 3 * arcsec, 20 * arcsec, 30 * arcsec, 30 * ppm;
  m.accel.nonlinearity = Vec3(10, 20, 30) * units::ug_per_g2;
  m.accel.lever_arm.col(0) = Vec3(0.01, 0.02, 0.03);
  m.accel.lever_arm.col(1) = Vec3(0.04, 0.05, 0.06);
  m.accel.lever_arm.col(2) = Vec3(-0.02, 0.01, 0.0);
  m.accel.time_offset = time_offset;
  return m;
}

rotation::Scheme fan48_with_start(double start_after) {
  rotation::Scheme s = io::load_scheme("fan48");
  s.start_after = start_after;
  return s;
}

TEST(Compensation, UndoesTheSimulatorsErrorsSampleBySample) {
  // The perfect IMU's increments against the compensated record, over rests and turns.
  const BaseMotion base = test::site(34.0);
  const RinsScenario sc(base, fan48_with_start(20.0));
  SimulatorOptions so;
  so.noise = false;
  const ImuErrorModel err = full_errors(0.0);
  ImuSimulator raw(sc, err, so), truth(sc, perfect_imu(), so);
  // The lever arms' tangential term uses α from extrapolated end rates: exact during a ramp,
  // off in the two samples after a breakpoint by up to α·h/2, whose sum over them vanishes. So
  // compare per sample with that bound and cumulatively when the IMU rests.
  Compensator comp(err, so.dt);
  const double a_max = 10.0 * units::deg, w_max = 10.0 * units::deg;  // fan48's profile
  const double r_max = err.accel.lever_arm.colwise().norm().maxCoeff();
  const double h = so.dt, g = 9.8, k2 = err.accel.nonlinearity.maxCoeff();
  // What increments cannot tell: the variance of ω (ramps, 2 s a step) and of f (turning, 9 s
  // a step) within a sample, through ω×(ω×r) and K2·f².
  const double per_step = 2.0 * r_max * std::pow(a_max * h, 2) / 12.0 + 9.0 * k2 * std::pow(w_max * g * h, 2) / 12.0;
  const int steps = 4;
  Vec3 sum_err = Vec3::Zero();
  double worst_theta = 0.0, worst_sum = 0.0, removed = 0.0;
  const std::int64_t n = std::llround((20.0 + steps * 19.0) / so.dt);
  for (std::int64_t k = 0; k < n; ++k) {
    ImuSample a, b;
    raw.next(&a);
    truth.next(&b);
    removed = std::max(removed, (a.dv - b.dv).norm());
    comp.apply(&a);
    worst_theta = std::max(worst_theta, (a.dtheta - b.dtheta).norm());
    const Vec3 e = a.dv - b.dv;
    ASSERT_LE(e.norm(), 0.5 * a_max * r_max * h * 1.01 + 1e-9) << "sample " << k + 1;
    sum_err += e;
    // When two whole samples are at rest, the sum is back to what increments cannot tell.
    if (sc.at(b.t).phase == rotation::Phase::kDwelling && sc.at(b.t - 2 * h).phase == rotation::Phase::kDwelling)
      worst_sum = std::max(worst_sum, sum_err.norm());
  }
  EXPECT_LT(worst_theta, 1e-15);  // Δθ ≈ 1e-3 rad: the inverse is exact to a few ulps
  EXPECT_GT(removed, 1e-5);       // [m/s per sample]
  EXPECT_LT(worst_sum, steps * per_step * 1.5 + 1e-12);
  EXPECT_GT(steps * per_step, 0.0);
}

TEST(Compensation, TimeOffsetLeavesOnlyTheEarthsTurnOfTheForce) {
  // With τ the accelerometers sample f τ earlier; rotating by −τ·ω_ip^p takes the IMU's own
  // turn out, which leaves the turn of f itself with the Earth during τ: |τ·ω_ie × f| ≤ τΩg.
  const BaseMotion base = test::site(34.0);
  const RinsScenario sc(base, fan48_with_start(5.0));
  SimulatorOptions so;
  so.noise = false;
  ImuErrorModel err = perfect_imu();
  const double tau = 0.005;
  err.accel.time_offset = tau;
  ImuSimulator raw(sc, err, so), truth(sc, perfect_imu(), so);
  Compensator comp(err, so.dt);
  const double g = earth::normal_gravity(base.position.lat, base.position.h);
  const double h = so.dt, a_max = 10.0 * units::deg;
  const double bound = tau * earth::kOmegaIe * g * h;
  // Where α jumps (a profile breakpoint) its estimate is off by up to a/2 for two samples,
  // which leaves ½τ²·(a/2)·g·h in each, undone by the next.
  const double breakpoint = bound + 0.25 * tau * tau * a_max * g * h;
  double worst = 0.0, worst_any = 0.0, worst_raw = 0.0;
  for (int k = 0; k < 3000; ++k) {
    ImuSample a, b;
    raw.next(&a);
    truth.next(&b);
    worst_raw = std::max(worst_raw, (a.dv - b.dv).norm());
    comp.apply(&a);
    const double e = (a.dv - b.dv).norm();
    worst_any = std::max(worst_any, e);
    const bool smooth = (sc.at(b.t).dw_ip_p - sc.at(b.t - 3 * h - tau).dw_ip_p).norm() < 1e-9;
    if (smooth) worst = std::max(worst, e);
  }
  EXPECT_GT(worst_raw, 100 * bound);      // the offset matters while turning …
  EXPECT_LE(worst, bound * 1.02);         // … and is gone but for the Earth's turn
  EXPECT_LE(worst_any, breakpoint * 1.02);
}

TEST(Compensation, ZeroCalibrationIsTheIdentityAndBadInputIsRejected) {
  Compensator c(perfect_imu(), 0.01);
  Vec3 th(1e-3, -2e-3, 3e-4), v(0.01, 0.02, 0.098);
  const Vec3 th0 = th, v0 = v;
  c.apply(&th, &v);
  EXPECT_MAT_NEAR(th, th0, 0.0);
  EXPECT_MAT_NEAR(v, v0, 0.0);
  EXPECT_THROW(Compensator(perfect_imu(), 0.0), std::invalid_argument);
  ImuErrorModel sing = perfect_imu();
  sing.gyro.E(0, 0) = -1.0;  // a gyro that reads nothing
  EXPECT_THROW(Compensator(sing, 0.01), std::invalid_argument);
  ImuErrorModel nan = perfect_imu();
  nan.accel.bias(1) = std::nan("");
  EXPECT_THROW(Compensator(nan, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::imu
