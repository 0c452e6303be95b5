#include "rinskit/nav/alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <fstream>
#include <random>
#include <vector>

#include "exact_motion.hpp"
#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/io/psins_imu.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::nav {
namespace {

using units::deg;

const earth::Geodetic kSite{34.246 * deg, 108.91 * deg, 380.0};

TEST(CoarseAlignment, ExactStaticDataGivesTheTrueAttitude) {
  for (const Vec3& att : {Vec3(1.0 * deg, -2.0 * deg, 30.0 * deg), Vec3(-10.0 * deg, 5.0 * deg, -150.0 * deg),
                          Vec3(0.0, 0.0, 90.0 * deg)}) {
    const Mat3 C = a2m(att);
    test::StaticMotion m{kSite, C, 0.01};
    CoarseAligner ca;
    for (int k = 0; k < 100; ++k) ca.push(m.dtheta(), m.dv());
    // Round-off of the normalised cross products only.
    EXPECT_LT(misalignment(ca.C_n_p(kSite.lat, 0.01), C).norm(), 1e-12);
  }
}

TEST(CoarseAlignment, TurningImuWithKnownGimbalAttitude) {
  // The IMU turns at 10°/s about its x axis on a static body; the turntable attitude
  // C_b_p(t) = R(x, r·t) is known, as from an encoder. 60 s of exact data.
  const double dt = 0.01, rate = 10.0 * deg;
  const Mat3 C_n_b = a2m(Vec3(0.5 * deg, -1.0 * deg, 70.0 * deg));
  test::RotatingMotion m{kSite, C_n_b, Vec3::UnitX(), rate, dt};
  CoarseAligner ca;
  Vec3 th, v;
  const long n = 6000;
  for (long k = 0; k < n; ++k) {
    m.increments(k, th, v);
    ca.push_turning(th, v, rotation_matrix(Vec3::UnitX(), rate * dt * k),
                    rotation_matrix(Vec3::UnitX(), rate * dt * (k + 1)));
  }
  const Mat3 C_b_p_end = rotation_matrix(Vec3::UnitX(), rate * dt * n);
  const Vec3 phi = misalignment(ca.C_n_p(kSite.lat, dt, C_b_p_end), m.C_n_p(n - 1));
  // Bounds from the worst case of the midpoint resolution of Δv, (ωh)²/8 ≈ 4e-7 relative:
  // tilt 1e-6 rad, heading (which divides by Ω cos L) 1e-3 rad. Measured: 1e-8 and 8e-8 rad.
  EXPECT_LT(phi.head<2>().norm(), 1e-6) << phi.transpose();
  EXPECT_LT(std::abs(phi.z()), 1e-3) << phi.transpose();
}

TEST(AttitudeSigma, LevelBodyMapsPhiToAngles) {
  // Level and heading North: pitch error = φ_E, roll error = φ_N, yaw error = φ_U.
  const Mat3 P = Vec3(1e-8, 4e-8, 9e-6).asDiagonal();
  const Vec3 s = attitude_sigma(Mat3::Identity(), P);
  EXPECT_NEAR(s(0), 1e-4, 1e-10);
  EXPECT_NEAR(s(1), 2e-4, 1e-10);
  EXPECT_NEAR(s(2), 3e-3, 1e-9);
}

// Gaussian draw from mt19937_64 by Box-Muller (reproducible everywhere).
double gauss(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

struct AlignRun {
  AlignmentResult r;
  Vec3 att_err;  // estimate − truth, pitch roll yaw [rad]
};

AlignRun align_static(const Mat3& C_true, const Vec3& gyro_bias, const Vec3& accel_bias, bool noise,
                      double seconds = 300.0) {
  const double dt = 0.01;
  test::StaticMotion m{kSite, C_true, dt};
  FineAlignmentOptions opt;
  std::mt19937_64 rng(12345);
  const double arw = opt.angle_random_walk * std::sqrt(dt), vrw = opt.velocity_random_walk * std::sqrt(dt);
  auto sample = [&](Vec3& th, Vec3& v) {
    th = m.dtheta() + gyro_bias * dt;
    v = m.dv() + accel_bias * dt;
    if (noise)
      for (int i = 0; i < 3; ++i) {
        th(i) += arw * gauss(rng);
        v(i) += vrw * gauss(rng);
      }
  };
  CoarseAligner ca;
  Vec3 th, v;
  const int coarse = 6000;  // 60 s
  for (int k = 0; k < coarse; ++k) {
    sample(th, v);
    ca.push(th, v);
  }
  FineAligner fa(ca.C_n_p(kSite.lat, dt), kSite, dt, opt);
  const long n = std::lround(seconds / dt);
  for (long k = 0; k < n; ++k) {
    sample(th, v);
    fa.push(th, v);
  }
  AlignRun out;
  out.r = fa.result();
  const Vec3 a_true = m2a(C_true);
  for (int i = 0; i < 3; ++i) out.att_err(i) = wrap_pi(out.r.att(i) - a_true(i));
  return out;
}

TEST(FineAlignment, ExactStaticDataRecoversTheTrueAttitudeWithinSigma) {
  const Mat3 C = a2m(Vec3(1.0 * deg, -2.0 * deg, 120.0 * deg));
  const AlignRun a = align_static(C, Vec3::Zero(), Vec3::Zero(), false);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(a.att_err(i)), a.r.sigma_att(i)) << i;
  }
  // With exact data the estimate is far better than its σ: the filter has nothing to undo.
  EXPECT_LT(a.att_err.cwiseAbs().maxCoeff(), 1e-6);
  // The σ follow the classic limits: tilt ≈ σ_∇/g, heading ≈ σ_ε,E/(Ω cos L).
  const FineAlignmentOptions o;
  const double tilt_limit = o.accel_bias_sigma / 9.8;
  const double heading_limit = o.gyro_bias_sigma / (earth::kOmegaIe * std::cos(kSite.lat));
  EXPECT_NEAR(a.r.sigma_att(0), tilt_limit, 0.3 * tilt_limit);
  EXPECT_NEAR(a.r.sigma_att(2), heading_limit, 0.5 * heading_limit);
}

TEST(FineAlignment, BiasedNoisyDataErrorStaysWithinThreeSigma) {
  // Biases drawn at about 1σ of the prior and Table 6 noise, fixed seed.
  const Mat3 C = a2m(Vec3(-0.5 * deg, 0.8 * deg, -60.0 * deg));
  const FineAlignmentOptions o;
  const Vec3 eps = o.gyro_bias_sigma * Vec3(0.8, -1.0, 0.5);
  const Vec3 nab = o.accel_bias_sigma * Vec3(-0.7, 0.9, 1.0);
  const AlignRun a = align_static(C, eps, nab, true);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(a.att_err(i)), 3.0 * a.r.sigma_att(i)) << i;
  }
  // The vertical accelerometer bias is observable: it is estimated to a fraction of its prior.
  EXPECT_NEAR(a.r.accel_bias_p.z(), nab.z(), 0.2 * o.accel_bias_sigma);
}

TEST(FineAlignment, RotatingImuIsAlignedInP) {
  // The IMU turns at 10°/s about its own x axis from the start; coarse alignment uses the
  // true attitude perturbed by (0.05°, −0.05°, 1°), the filter runs on the turning IMU.
  const double dt = 0.01;
  test::RotatingMotion m{kSite, a2m(Vec3(0.3 * deg, -0.2 * deg, 45.0 * deg)), Vec3::UnitX(), 10.0 * deg, dt};
  const Mat3 C0 = rv2m(Vec3(0.05 * deg, -0.05 * deg, 1.0 * deg)) * m.C_n_p0;
  FineAligner fa(C0, kSite, dt);
  Vec3 th, v;
  long n = 30000;
  for (long k = 0; k < n; ++k) {
    m.increments(k, th, v);
    fa.push(th, v);
  }
  const AlignmentResult r = fa.result();
  const Vec3 phi = misalignment(r.q_n_p.toRotationMatrix(), m.C_n_p(n - 1));
  // With exact data what is left of the initial error is the share of the prior that 300 s of
  // data have not removed: a few percent of σ at most (measured: 0.05% tilt, 1.3% heading).
  constexpr double kExactDataShareOfSigma = 0.05;
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(std::abs(phi(i)), kExactDataShareOfSigma * std::sqrt(r.P_phi(i, i)))
        << i << ": " << phi.transpose() << " sigma " << r.P_phi.diagonal().cwiseSqrt().transpose();
}

// On the real recording: 5-minute windows starting at 0 and at 1 minute agree within 1σ.
AlignmentResult align_lasergyro(double start_s, double length_s) {
  const std::string path = rinskit::test::recording("lasergyro.imu");
  auto rd = io::open_psins_imu(path);
  const double dt = rd->header().dt;
  const earth::Geodetic site = *rd->header().site;
  const long skip = std::lround(start_s / dt), coarse = std::lround(60.0 / dt);
  const long total = std::lround(length_s / dt);
  imu::ImuSample s;
  CoarseAligner ca;
  long k = 0;
  while (k < skip && rd->next(s)) ++k;
  // Coarse over the first minute of the window, fine over the whole window (the coarse
  // minute is replayed into the filter from memory: 6000 samples).
  std::vector<imu::ImuSample> first;
  for (long i = 0; i < coarse && rd->next(s); ++i) {
    ca.push(s.dtheta, s.dv);
    first.push_back(s);
  }
  FineAligner fa(ca.C_n_p(site.lat, dt), site, dt);
  for (const auto& x : first) fa.push(x.dtheta, x.dv);
  for (long i = coarse; i < total && rd->next(s); ++i) fa.push(s.dtheta, s.dv);
  return fa.result();
}

TEST(FineAlignment, LaserGyroRecordingIsStable) {
  // The vehicle's tilt moves by up to 0.1° during the first 10 minutes (people, engine: see
  // docs/alignment.md), a real motion larger than the alignment's σ; the quiet stretch from
  // 570 s to 990 s is where stability can be judged. Windows of 5 minutes from 600 s and 660 s.
  const AlignmentResult a = align_lasergyro(600.0, 300.0);
  const AlignmentResult b = align_lasergyro(660.0, 300.0);
  for (int i = 0; i < 3; ++i) {
    const double sigma = std::max(a.sigma_att(i), b.sigma_att(i));
    EXPECT_LT(std::abs(wrap_pi(a.att(i) - b.att(i))), sigma)
        << i << ": " << a.att(i) / deg << " vs " << b.att(i) / deg << " sigma " << sigma / deg;
  }
  // The README's heading: about −90.6° in PSINS's yaw, i.e. heading ≈ 90.6°.
  EXPECT_NEAR(yaw_to_heading(a.att(2)) / deg, 90.6, 1.0);
  std::printf("lasergyro: pitch %.5f roll %.5f yaw %.5f deg; sigma %.5f %.5f %.5f deg\n", a.att(0) / deg,
              a.att(1) / deg, a.att(2) / deg, a.sigma_att(0) / deg, a.sigma_att(1) / deg,
              a.sigma_att(2) / deg);
  std::printf("lasergyro +1 min: pitch %.5f roll %.5f yaw %.5f deg\n", b.att(0) / deg, b.att(1) / deg,
              b.att(2) / deg);
}

// Preconditions in every build type (they were asserts, compiled out in Release): no samples,
// degenerate vectors and bad options gave a matrix of NaN or zeros instead of an error.
TEST(AlignmentPreconditions, CoarseWithoutSamplesOrWithDegenerateDataThrows) {
  CoarseAligner empty;
  EXPECT_THROW(empty.C_n_p(kSite.lat, 0.01), std::invalid_argument);
  test::StaticMotion m{kSite, Mat3::Identity(), 0.01};
  CoarseAligner ca;
  ca.push(m.dtheta(), m.dv());
  EXPECT_THROW(ca.C_n_p(kSite.lat, 0.0), std::invalid_argument);
  EXPECT_NO_THROW(ca.C_n_p(kSite.lat, 0.01));
  const Vec3 w = m.dtheta() / 0.01, f = m.dv() / 0.01;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(coarse_alignment(w, Vec3::Zero(), kSite.lat), std::invalid_argument);  // no specific force
  EXPECT_THROW(coarse_alignment(Vec3::Zero(), f, kSite.lat), std::invalid_argument);  // no rate
  EXPECT_THROW(coarse_alignment(f * 1e-6, f, kSite.lat), std::invalid_argument);      // parallel: a pole
  EXPECT_THROW(coarse_alignment(w, Vec3(nan, 0.0, 9.8), kSite.lat), std::invalid_argument);
  EXPECT_THROW(coarse_alignment(w, f, 90.0 * deg), std::invalid_argument);
}

TEST(AlignmentPreconditions, FineAlignerRejectsBadOptionsAndInputs) {
  const double inf = std::numeric_limits<double>::infinity();
  FineAlignmentOptions spu;
  spu.samples_per_update = 5;
  FineAlignmentOptions noise;
  noise.velocity_noise = 0.0;
  FineAlignmentOptions interval;
  interval.measurement_interval = inf;
  FineAlignmentOptions sigma;
  sigma.gyro_bias_sigma = inf;
  for (const FineAlignmentOptions& o : {spu, noise, interval, sigma}) {
    try {
      FineAligner fa(Mat3::Identity(), kSite, 0.01, o);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("fine alignment: ", 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(FineAligner(Mat3::Identity(), kSite, 0.0), std::invalid_argument);
  EXPECT_THROW(FineAligner(Mat3::Identity(), earth::Geodetic{90.0 * deg, 0.0, 0.0}, 0.01), std::invalid_argument);
  EXPECT_THROW(FineAligner(Mat3::Constant(std::nan("")), kSite, 0.01), std::invalid_argument);
}

TEST(FineAlignment, ErrorModelIsTheStaticPartOfTheSystemMatrix) {
  // The fine alignment's 12-state model against the 30-state model of filter::system_matrix
  // (eq. 12, itself checked against finite differences of the navigation equations) at a static
  // point: every entry among φ, δv, ε, ∇ must agree; the states the aligner leaves out (position,
  // which it knows, and the scale-factor matrices, which it does not estimate) are not compared.
  constexpr int kMap[FineAligner::kStates] = {filter::kAtt + 0,       filter::kAtt + 1,       filter::kAtt + 2,
                                              filter::kVel + 0,       filter::kVel + 1,       filter::kVel + 2,
                                              filter::kGyroBias + 0,  filter::kGyroBias + 1,  filter::kGyroBias + 2,
                                              filter::kAccelBias + 0, filter::kAccelBias + 1, filter::kAccelBias + 2};
  for (const Vec3& att : {Vec3(1.0 * deg, -2.0 * deg, 30.0 * deg), Vec3(20.0 * deg, 170.0 * deg, -100.0 * deg)}) {
    for (const earth::Geodetic& pos : {kSite, earth::Geodetic{-63.0 * deg, -20.0 * deg, 2500.0}}) {
      const Mat3 C = a2m(att);
      const double g = earth::normal_gravity(pos.lat, pos.h);
      const FineAligner::StateMat F =
          FineAligner::error_model(C, pos, g);
      const filter::StateMat A = filter::system_matrix(filter::static_point(C, pos.lat, pos.h, g));
      FineAligner::StateMat A12;
      for (int i = 0; i < FineAligner::kStates; ++i)
        for (int j = 0; j < FineAligner::kStates; ++j) A12(i, j) = A(kMap[i], kMap[j]);
      EXPECT_MAT_NEAR(F, A12, 1e-15 * A12.cwiseAbs().maxCoeff()) << att.transpose() << " " << pos.lat / deg;
    }
  }
}

}  // namespace
}  // namespace rinskit::nav
