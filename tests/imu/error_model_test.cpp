#include "rinskit/imu/error_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::imu {
namespace {
using units::arcsec;
using units::deg_per_h;
using units::ppm;
using units::ug;

constexpr double kH = 0.01;
// Statistical bounds are 5 standard errors (a correct model fails with p < 1e-6).
constexpr double kSigmas = 5.0;

IntervalIntegrals sample_motion() {
  IntervalIntegrals in;
  in.dtheta = Vec3(1.7e-3, -4e-7, 6e-7);
  in.dv = Vec3(0.01, -0.02, 0.0978);
  in.f2 = in.dv.cwiseProduct(in.dv) / kH;
  return in;
}

TEST(ErrorModel, PerfectImuReturnsTheExactIncrements) {
  ImuErrorProcess p(perfect_imu(), 1);
  const IntervalIntegrals in = sample_motion();
  Vec3 th, dv;
  p.apply(in, kH, &th, &dv);
  EXPECT_MAT_NEAR(th, in.dtheta, 0.0);
  EXPECT_MAT_NEAR(dv, in.dv, 0.0);
  EXPECT_EQ(perfect_imu().active(), 0u);
}

TEST(ErrorModel, DeterministicTermsMatchTheirClosedForm) {
  ImuErrorModel m = perfect_imu();
  m.gyro.bias = Vec3(0.01, -0.02, 0.03) * deg_per_h;
  m.gyro.E << 1, 0, 0, 5, 2, 0, -7, 3, 3;  // lower triangle, as the paper's eq. (13)
  m.gyro.E *= ppm;
  m.gyro.asymmetry = Vec3(2, 0, 4) * ppm;
  m.accel.bias = Vec3(10, 20, -30) * ug;
  m.accel.K << 5, 1, -2, 3, 6, 4, -1, 2, 7;
  m.accel.K *= ppm;
  m.accel.nonlinearity = Vec3(5, 6, 7) * units::ug_per_g2;
  m.accel.asymmetry = Vec3(0, 3, 1) * ppm;
  ImuErrorProcess p(m, 1);
  const IntervalIntegrals in = sample_motion();
  Vec3 th, dv;
  p.apply(in, kH, &th, &dv);
  const Vec3 th_expect = in.dtheta + m.gyro.E * in.dtheta + m.gyro.bias * kH +
                         m.gyro.asymmetry.cwiseProduct(in.dtheta.cwiseAbs());
  const Vec3 dv_expect = in.dv + m.accel.K * in.dv + m.accel.bias * kH + m.accel.nonlinearity.cwiseProduct(in.f2) +
                         m.accel.asymmetry.cwiseProduct(in.dv.cwiseAbs());
  // A few ulps of |Δθ| ≈ 1.7e-3 rad and |Δv| ≈ 0.1 m/s.
  constexpr double kThTol = 1e-18, kDvTol = 1e-16;
  EXPECT_MAT_NEAR(th, th_expect, kThTol);
  EXPECT_MAT_NEAR(dv, dv_expect, kDvTol);
  // Continuous-time form for a constant rate: the same terms per second.
  EXPECT_MAT_NEAR(gyro_error(m, in.dtheta / kH) * kH, th_expect - in.dtheta, kThTol);
  EXPECT_MAT_NEAR(accel_error(m, in.dv / kH) * kH, dv_expect - in.dv, kDvTol);
}

TEST(ErrorModel, MaskSwitchesTermsOff) {
  ImuErrorModel m = perfect_imu();
  m.gyro.bias = Vec3::Constant(0.01 * deg_per_h);
  m.gyro.E = Mat3::Constant(5 * arcsec);
  m.accel.bias = Vec3::Constant(10 * ug);
  EXPECT_EQ(m.active(), kGyroBias | kGyroScaleFactor | kGyroMisalignment | kAccelBias);
  m.mask &= ~(kGyroMisalignment | kAccelBias);
  EXPECT_EQ(m.active(), kGyroBias | kGyroScaleFactor);
  ImuErrorProcess p(m, 1);
  IntervalIntegrals in = sample_motion();
  Vec3 th, dv;
  p.apply(in, kH, &th, &dv);
  EXPECT_MAT_NEAR(th, in.dtheta + Mat3(m.gyro.E.diagonal().asDiagonal()) * in.dtheta + m.gyro.bias * kH, 1e-18);
  EXPECT_MAT_NEAR(dv, in.dv, 0.0);
  EXPECT_STREQ(term_name(kAccelLeverArm), "accel.lever_arm");
}

TEST(ErrorModel, LeverArmActsThroughEachAccelerometersOwnInput) {
  ImuErrorModel m = perfect_imu();
  m.accel.lever_arm = Mat3::Constant(0.05);
  m.accel.K << 0, 3, 0, 0, 0, 0, 0, 0, 0;
  m.accel.K *= ppm;
  IntervalIntegrals in = sample_motion();
  in.dv_lever << 1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5, 7e-5, 8e-5, 9e-5;
  ImuErrorProcess p(m, 1);
  Vec3 th, dv;
  p.apply(in, kH, &th, &dv);
  // Accelerometer x senses e_x·(Δv + column x) plus its misalignment to y of the same input.
  EXPECT_NEAR(dv.x(), in.dv.x() + 1e-5 + 3 * ppm * (in.dv.y() + 4e-5), 1e-19);
  EXPECT_NEAR(dv.y(), in.dv.y() + 5e-5, 1e-19);
  EXPECT_NEAR(dv.z(), in.dv.z() + 9e-5, 1e-19);
}

TEST(ErrorModel, CalibrationStateOrderFollowsEq13) {
  Mat3 E;
  E << 11, 12, 13, 21, 22, 23, 31, 32, 33;
  const Vec6 g = gyro_calibration_states(E);  // dSgx, dMgyx, dMgzx, dSgy, dMgzy, dSgz
  EXPECT_EQ(g, (Vec6() << 11, 21, 31, 22, 32, 33).finished());
  const Vec9 a = accel_calibration_states(E);  // dSax, dMayx, dMazx, dMaxy, dSay, dMazy, dMaxz, dMayz, dSaz
  EXPECT_EQ(a, (Vec9() << 11, 21, 31, 12, 22, 32, 13, 23, 33).finished());
  EXPECT_EQ(accel_matrix_from_states(a), E);
  Mat3 lower = E;
  lower(0, 1) = lower(0, 2) = lower(1, 2) = 0;
  EXPECT_EQ(gyro_matrix_from_states(g), lower);
}

TEST(ErrorModel, QuantizationConservesTheAccumulatedAngle) {
  ImuErrorModel m = perfect_imu();
  m.gyro.quantum = Vec3::Constant(1.0 * arcsec);
  m.accel.quantum = Vec3::Constant(1e-4);
  ImuErrorProcess p(m, 1);
  using LVec3 = Eigen::Matrix<long double, 3, 1>;  // sums without the test's own round-off
  LVec3 sum_in = LVec3::Zero(), sum_out = sum_in, sum_dv_in = sum_in, sum_dv_out = sum_in;
  IntervalIntegrals in;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    in.dtheta = Vec3(3.3e-7 * std::sin(k * 0.01), 1.1e-6, -2.5e-7);
    in.dv = Vec3(1e-5, 0.0981, -3.3e-5 * std::cos(k * 0.003));
    Vec3 th, dv;
    p.apply(in, kH, &th, &dv);
    for (int j = 0; j < 3; ++j) {
      ASSERT_NEAR(th(j) / m.gyro.quantum(j), std::nearbyint(th(j) / m.gyro.quantum(j)), 1e-6);
      ASSERT_LE(std::abs(p.gyro_remainder()(j)), 0.5 * m.gyro.quantum(j) * (1 + 1e-12));
    }
    sum_in += in.dtheta.cast<long double>();
    sum_out += th.cast<long double>();
    sum_dv_in += in.dv.cast<long double>();
    sum_dv_out += dv.cast<long double>();
  }
  // Nothing is lost: outputs plus the carried remainder equal the inputs. Each step rounds
  // s = x + remainder once, |s| ≤ |x| + q/2, so at worst n ulps of that.
  const Vec3 th_end = (sum_out + p.gyro_remainder().cast<long double>() - sum_in).cast<double>();
  const Vec3 dv_end = (sum_dv_out + p.accel_remainder().cast<long double>() - sum_dv_in).cast<double>();
  EXPECT_MAT_NEAR(th_end, Vec3::Zero(), n * 2.2e-16 * (1.1e-6 + 0.5 * m.gyro.quantum.x()));
  EXPECT_MAT_NEAR(dv_end, Vec3::Zero(), n * 2.2e-16 * (0.0981 + 0.5 * m.accel.quantum.x()));
}

TEST(ErrorModel, AngleAndVelocityRandomWalkStatistics) {
  ImuErrorModel m = perfect_imu();
  m.gyro.angle_random_walk = Vec3(0.002, 0.004, 0.001) * units::deg_per_sqrt_h;
  m.accel.velocity_random_walk = Vec3(5, 10, 20) * units::ug_per_sqrt_hz;
  ImuErrorProcess p(m, 11);
  const int n = 200000;
  Vec3 s2 = Vec3::Zero(), s2v = Vec3::Zero(), s1 = Vec3::Zero();
  IntervalIntegrals in;
  for (int k = 0; k < n; ++k) {
    Vec3 th, dv;
    p.apply(in, kH, &th, &dv);
    s1 += th;
    s2 += th.cwiseProduct(th);
    s2v += dv.cwiseProduct(dv);
  }
  // Each interval carries a random angle of σ = N·√h.
  for (int j = 0; j < 3; ++j) {
    const double sg = m.gyro.angle_random_walk(j) * std::sqrt(kH);
    const double sa = m.accel.velocity_random_walk(j) * std::sqrt(kH);
    EXPECT_NEAR(std::sqrt(s2(j) / n) / sg, 1.0, kSigmas * std::sqrt(0.5 / n));
    EXPECT_NEAR(std::sqrt(s2v(j) / n) / sa, 1.0, kSigmas * std::sqrt(0.5 / n));
    EXPECT_NEAR(s1(j) / n, 0.0, kSigmas * sg / std::sqrt(n));
  }
}

TEST(ErrorModel, GaussMarkovBiasIsStationaryWithItsCorrelationTime) {
  ImuErrorModel m = perfect_imu();
  m.gyro.bias_instability = Vec3::Constant(0.003 * deg_per_h);
  m.gyro.correlation_time = Vec3::Constant(1.0);  // 100 samples
  ImuErrorProcess p(m, 5);
  const int n = 400000, lag = 100;
  std::vector<double> b(n);
  IntervalIntegrals in;
  for (int k = 0; k < n; ++k) {
    Vec3 th, dv;
    p.apply(in, kH, &th, &dv);
    b[k] = p.gyro_random_bias().x();
  }
  double v = 0, c = 0;
  for (int k = 0; k + lag < n; ++k) {
    v += b[k] * b[k];
    c += b[k] * b[k + lag];
  }
  const double sigma = m.gyro.bias_instability.x();
  // n/(2τ/h) = 2000 independent stretches: 5 standard errors of a variance ≈ 16%.
  EXPECT_NEAR(v / (n - lag) / (sigma * sigma), 1.0, 0.16);
  EXPECT_NEAR(c / v, std::exp(-1.0), 0.1);
}

TEST(ErrorModel, RateRandomWalkGrowsAsSqrtTime) {
  ImuErrorModel m = perfect_imu();
  m.gyro.rate_random_walk = Vec3::Constant(0.001 * units::deg_per_h / 60.0);  // deg/h/√h
  ImuErrorProcess p(m, 9);
  const int n = 100000;
  double s = 0;
  Vec3 prev = Vec3::Zero();
  IntervalIntegrals in;
  for (int k = 0; k < n; ++k) {
    Vec3 th, dv;
    p.apply(in, kH, &th, &dv);
    const double d = p.gyro_random_bias().y() - prev.y();
    s += d * d;
    prev = p.gyro_random_bias();
  }
  const double K = m.gyro.rate_random_walk.y();
  EXPECT_NEAR(std::sqrt(s / n) / (K * std::sqrt(kH)), 1.0, kSigmas * std::sqrt(0.5 / n));
}

TEST(ErrorModel, SeedsReproduceAndStreamsAreIndependent) {
  ImuErrorModel m = perfect_imu();
  m.gyro.angle_random_walk = Vec3::Constant(0.002 * units::deg_per_sqrt_h);
  m.accel.velocity_random_walk = Vec3::Constant(5 * units::ug_per_sqrt_hz);
  ImuErrorModel m2 = m;
  m2.gyro.bias_instability = Vec3::Constant(0.003 * deg_per_h);  // draws from its own stream
  ImuErrorProcess a(m, 1), b(m, 1), c(m, 2), d(m2, 1);
  IntervalIntegrals in;
  int same = 0;
  for (int k = 0; k < 1000; ++k) {
    Vec3 ta, va, tb, vb, tc, vc, td, vd;
    a.apply(in, kH, &ta, &va);
    b.apply(in, kH, &tb, &vb);
    c.apply(in, kH, &tc, &vc);
    d.apply(in, kH, &td, &vd);
    ASSERT_EQ(ta, tb);
    ASSERT_EQ(va, vb);
    ASSERT_EQ(va, vd);  // the accelerometer noise does not see the gyro's Gauss–Markov term
    same += ta == tc;
  }
  EXPECT_EQ(same, 0);
}

TEST(ErrorModel, ValidationNamesTheProblem) {
  ImuErrorModel m = perfect_imu();
  std::string why;
  EXPECT_TRUE(m.is_valid(&why));
  m.accel.bias_instability.y() = 1e-5;
  m.accel.correlation_time.y() = 0.0;
  EXPECT_FALSE(m.is_valid(&why));
  EXPECT_NE(why.find("accel y"), std::string::npos) << why;
  m = perfect_imu();
  m.gyro.E(1, 2) = std::nan("");
  EXPECT_FALSE(m.is_valid(&why));
  EXPECT_NE(why.find("gyro"), std::string::npos) << why;
}

TEST(ErrorModel, ProcessRejectsAnInvalidModel) {
  // The documented precondition (model.is_valid()) was not checked: a negative noise density
  // or a NaN term went on to give NaN increments.
  ImuErrorModel m = perfect_imu();
  m.gyro.angle_random_walk.x() = -1e-6;
  EXPECT_THROW(ImuErrorProcess(m, 1), std::invalid_argument);
  m = perfect_imu();
  m.accel.bias.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ImuErrorProcess(m, 1), std::invalid_argument);
  EXPECT_NO_THROW(ImuErrorProcess(perfect_imu(), 1));
}

}  // namespace
}  // namespace rinskit::imu
