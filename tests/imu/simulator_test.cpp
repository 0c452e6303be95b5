#include "rinskit/imu/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "imu/imu_test_support.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::imu {
namespace {
using units::deg;

ImuErrorModel table6_like() {
  ImuErrorModel m = perfect_imu();
  m.gyro.bias = Vec3::Constant(0.01 * units::deg_per_h);
  m.gyro.E = Mat3::Constant(5 * units::arcsec);
  m.gyro.E.diagonal() = Vec3::Constant(1 * units::ppm);
  m.gyro.angle_random_walk = Vec3::Constant(0.002 * units::deg_per_sqrt_h);
  m.accel.bias = Vec3::Constant(10 * units::ug);
  m.accel.K = Mat3::Constant(5 * units::arcsec);
  m.accel.K.diagonal() = Vec3::Constant(5 * units::ppm);
  m.accel.nonlinearity = Vec3::Constant(5 * units::ug_per_g2);
  m.accel.velocity_random_walk = Vec3::Constant(5 * units::ug_per_sqrt_hz);
  return m;
}

TEST(ImuSimulator, PerfectImuStreamsTheExactIncrementsWithTimeAndGimbals) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  SimulatorOptions opt;
  opt.t0 = 2.0;
  ImuSimulator sim(sc, perfect_imu(), opt);
  IncrementIntegrator ref(sc, Mat3::Zero());
  ImuSample s;
  for (int k = 1; k <= 3000; ++k) {
    sim.next(&s);
    ASSERT_EQ(s.index, k);
    ASSERT_EQ(s.t, 2.0 + k * 0.01);  // t0 + k·dt, not accumulated
    const IntervalIntegrals r = ref.integrate(2.0 + (k - 1) * 0.01, s.t);
    ASSERT_EQ(s.dtheta, r.dtheta);
    ASSERT_EQ(s.dv, r.dv);
    if (k % 97 == 0) {
      const TruthState t = sc.at(s.t);
      ASSERT_NEAR(s.inner, t.inner, 1e-13) << s.t;
      ASSERT_NEAR(s.outer, t.outer, 1e-13) << s.t;
    }
  }
  EXPECT_TRUE(s.has_gimbal());
  EXPECT_EQ(sim.count(), 3000);
  EXPECT_NEAR(sim.truth().t, 32.0, 1e-12);
}

TEST(ImuSimulator, NoiseOffGivesTheDeterministicModelExactly) {
  const RinsScenario sc(test::site(), io::load_scheme("yuan16"));
  const ImuErrorModel m = table6_like();
  SimulatorOptions opt;
  opt.noise = false;
  ImuSimulator sim(sc, m, opt);
  ImuSample s;
  for (int k = 0; k < 2000; ++k) {
    sim.next(&s);
    const IntervalIntegrals& r = sim.last_exact();
    const Vec3 th = r.dtheta + m.gyro.E * r.dtheta + m.gyro.bias * opt.dt;
    const Vec3 dv = r.dv + m.accel.K * r.dv + m.accel.bias * opt.dt + m.accel.nonlinearity.cwiseProduct(r.f2);
    // A few ulps of |Δθ| ≤ 1.75e-3 rad and |Δv| ≈ 0.1 m/s.
    ASSERT_TRUE(rinskit::test::MatrixNear(s.dtheta, th, 1e-18));
    ASSERT_TRUE(rinskit::test::MatrixNear(s.dv, dv, 1e-16));
  }
}

TEST(ImuSimulator, SeedsReproduceBitForBitAndDiffer) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  SimulatorOptions a, c;
  a.seed = 17;
  c.seed = 18;
  ImuSimulator s1(sc, table6_like(), a), s2(sc, table6_like(), a), s3(sc, table6_like(), c);
  ImuSample x, y, z;
  int same = 0;
  for (int k = 0; k < 5000; ++k) {
    s1.next(&x);
    s2.next(&y);
    s3.next(&z);
    ASSERT_EQ(x.dtheta, y.dtheta);
    ASSERT_EQ(x.dv, y.dv);
    same += x.dtheta == z.dtheta;
  }
  EXPECT_EQ(same, 0);
}

TEST(ImuSimulator, AngleRandomWalkAroundTheDeterministicOutput) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  const ImuErrorModel m = table6_like();
  SimulatorOptions on, off;
  off.noise = false;
  ImuSimulator noisy(sc, m, on), clean(sc, m, off);
  const int n = 100000;
  Vec3 s2 = Vec3::Zero();
  ImuSample a, b;
  for (int k = 0; k < n; ++k) {
    noisy.next(&a);
    clean.next(&b);
    const Vec3 e = a.dtheta - b.dtheta;
    s2 += e.cwiseProduct(e);
  }
  const double sigma = 0.002 * units::deg_per_sqrt_h * std::sqrt(on.dt);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(std::sqrt(s2(j) / n) / sigma, 1.0, 5.0 * std::sqrt(0.5 / n));
}

TEST(ImuSimulator, LeverArmsAddTheSizeEffect) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  ImuErrorModel m = perfect_imu();
  m.accel.lever_arm.col(1) = Vec3(0, 0.05, 0);  // the y accelerometer 5 cm along y
  ImuSimulator sim(sc, m);
  ImuSample s;
  for (int k = 0; k < 500; ++k) sim.next(&s);  // t = 5 s: cruise about the inner axis x at 10°/s
  const double w = 10 * deg;
  EXPECT_NEAR(s.dv.y() - sim.last_exact().dv.y(), -w * w * 0.05 * 0.01, 1e-9);
  // Switched off by the mask: no size effect.
  m.mask &= ~kAccelLeverArm;
  ImuSimulator off(sc, m);
  for (int k = 0; k < 500; ++k) off.next(&s);
  EXPECT_EQ(s.dv, off.last_exact().dv);
}

// A perfect IMU round trip for the attitude: integrate the inertial attitude C_i_p from the
// increments with the two-sample coning algorithm, φ = Δθ1 + Δθ2 + (2/3)Δθ1×Δθ2, and compare
// with the truth C_i_p = Rz(Ωt)·C_e_n·C_n_p(t) after a whole fan48 period on the rotating Earth.
// The propagation runs in long double: in double, rounding the same near-identity update
// 48 000 times alone leaves 3e-13 rad (measured with no rotation at all).
using LMat3 = Eigen::Matrix<long double, 3, 3>;
LMat3 rodrigues(const Vec3& phi) {
  const Eigen::Matrix<long double, 3, 1> p = phi.cast<long double>();
  const long double t = p.norm();
  LMat3 S;
  S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  const long double a = t < 1e-6L ? 1 - t * t / 6 : std::sin(t) / t;
  const long double b = t < 1e-6L ? 0.5L - t * t / 24 : (1 - std::cos(t)) / (t * t);
  return LMat3::Identity() + a * S + b * S * S;
}

double attitude_round_trip(const BaseMotion& base) {
  const RinsScenario sc(base, io::load_scheme("fan48"));
  ImuSimulator sim(sc, perfect_imu());
  const Mat3 C_e_n = earth::C_e_n(base.position.lat, base.position.lon);
  LMat3 C = (C_e_n * sc.at(0.0).C_n_p).cast<long double>();
  const int pairs = static_cast<int>(std::lround(sc.turntable().period() / 0.02));
  ImuSample a, b;
  for (int k = 0; k < pairs; ++k) {
    sim.next(&a);
    sim.next(&b);
    C = C * rodrigues(a.dtheta + b.dtheta + (2.0 / 3.0) * a.dtheta.cross(b.dtheta));
  }
  const double t = sim.time();
  const Mat3 truth = rotation_matrix(Vec3::UnitZ(), base.earth_rate * t) * C_e_n * sc.at(t).C_n_p;
  return m2rv(truth.transpose() * C.cast<double>()).norm();
}

TEST(ImuSimulator, PerfectImuAttitudeRoundTripOverAFan48Period) {
  // Fixed-axis rotations leave the two-sample algorithm no error of its own beyond (ω_ie·ω·h²)²
  // terms, so what is left is the increments' rounding: ulps of gimbal angles (≈4e-16 rad)
  // per sample, random over 96 000 samples: 1e-13 rad allows 1e-15 each. 1e-13 rad = 2e-8″.
  EXPECT_LT(attitude_round_trip(test::site()), 1e-13);
  BaseMotion b = test::site(-60.0);
  b.heading = 123 * deg;
  EXPECT_LT(attitude_round_trip(b), 1e-13);
}

TEST(ImuSimulator, TimeOffsetShiftsTheAccelerometersInterval) {
  // The accelerometers' increment stamped (t − dt, t] is that of (t − dt − τ, t − τ]; the gyros'
  // and the gimbal angles stay at t. The first sample reaches before t = 0, where the IMU rests.
  rotation::Scheme s = io::load_scheme("fan48");
  const RinsScenario sc(test::site(), s);
  ImuErrorModel m = perfect_imu();
  m.accel.time_offset = 0.005;
  SimulatorOptions opt;
  ImuSimulator sim(sc, m, opt);
  IncrementIntegrator ref(sc, Mat3::Zero());
  for (int k = 1; k <= 400; ++k) {
    ImuSample x;
    sim.next(&x);
    const double ta = (k - 1) * opt.dt, tb = k * opt.dt;
    const IntervalIntegrals acc = ref.integrate(ta - 0.005, tb - 0.005);
    const IntervalIntegrals gyr = ref.integrate(ta, tb);
    ASSERT_TRUE(::rinskit::test::MatrixNear(x.dv, acc.dv, 1e-17)) << k;
    ASSERT_TRUE(::rinskit::test::MatrixNear(x.dtheta, gyr.dtheta, 1e-18)) << k;
    ASSERT_NEAR(x.inner, ref.inner(), 1e-15);
  }
  EXPECT_NE(m.active() & kAccelTimeOffset, 0u);
}

TEST(ImuSimulator, RejectsBadOptions) {
  const RinsScenario sc(test::site(), io::load_scheme("none"));
  SimulatorOptions opt;
  opt.dt = 0.0;
  EXPECT_THROW(ImuSimulator(sc, perfect_imu(), opt), std::invalid_argument);
  opt = {};
  opt.integrator.quadrature_points = 0;
  EXPECT_THROW(ImuSimulator(sc, perfect_imu(), opt), std::invalid_argument);
  ImuErrorModel bad = perfect_imu();
  bad.gyro.angle_random_walk.x() = -1;
  EXPECT_THROW(ImuSimulator(sc, bad), std::invalid_argument);
}

// A bank of seeds integrates the truth once for all: each seed's samples are bit for bit those of
// its own simulator, with every error term acting (the lever arms and the accelerometers' time
// offset change which integrals the errors see), and the random terms on.
TEST(SeedBankSimulator, EachSeedIsItsOwnSimulatorBitForBit) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  ImuErrorModel m = table6_like();
  m.accel.lever_arm.col(0) = Vec3(0.04, 0.01, 0);
  m.accel.lever_arm.col(1) = Vec3(0, 0.05, 0.02);
  m.accel.time_offset = 0.003;
  m.gyro.bias_instability = Vec3::Constant(0.003 * units::deg_per_h);
  m.gyro.correlation_time = Vec3::Constant(100.0);
  SimulatorOptions opt;
  opt.t0 = 1.0;
  const std::vector<std::uint64_t> seeds = {7, 3, 7, 1000};
  SeedBankSimulator bank(sc, m, opt, seeds);
  EXPECT_EQ(bank.seeds(), 4u);
  std::vector<ImuSimulator> own;
  for (const std::uint64_t seed : seeds) {
    SimulatorOptions o = opt;
    o.seed = seed;
    own.emplace_back(sc, m, o);
  }
  std::vector<ImuSample> b(seeds.size());
  ImuSample s;
  for (int k = 1; k <= 6000; ++k) {  // a minute: rests and turns
    bank.next(b.data());
    for (std::size_t j = 0; j < seeds.size(); ++j) {
      own[j].next(&s);
      ASSERT_EQ(b[j].dtheta, s.dtheta) << "seed " << seeds[j] << ", sample " << k;
      ASSERT_EQ(b[j].dv, s.dv);
      ASSERT_EQ(b[j].t, s.t);
      ASSERT_EQ(b[j].index, s.index);
      ASSERT_EQ(b[j].inner, s.inner);
      ASSERT_EQ(b[j].outer, s.outer);
    }
    ASSERT_EQ(b[0].dtheta, b[2].dtheta);  // the same seed twice
    ASSERT_NE(b[0].dtheta, b[1].dtheta);
  }
  EXPECT_EQ(bank.count(), 6000);
  EXPECT_THROW(SeedBankSimulator(sc, m, opt, {}), std::invalid_argument);
  opt.dt = -1.0;
  EXPECT_THROW(SeedBankSimulator(sc, m, opt, {1}), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::imu
