#include "rinskit/imu/increments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "imu/imu_test_support.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::imu {
namespace {
using rotation::AxisKind;
using rotation::AxisSpec;
using test::make_scheme;
using test::make_step;
using units::deg;

constexpr double kDt = 0.01;
constexpr double kEps = 2.220446049250313e-16;
// Round-off floors of one interval. Within one integrator the interval ends are the same
// doubles, so only the formulas differ: a few ulps of Δv ≈ 0.1 m/s and ∫f² ≈ 0.96 m²/s³;
// Δθ carries the rounding of the gimbal angles (ulp of 2π ≈ 9e-16 rad) from which it is made.
constexpr double kAngleTol = 2e-15;  // [rad]
constexpr double kVelTol = 1e-16;    // [m/s]: 8 ulps of 0.1 m/s
constexpr double kF2Tol = 4e-15;     // [m²/s³]: 16 ulps of g²·dt ≈ 0.96
// Against brute force through absolute times, the interval ends differ by ulps of t, which
// move Δθ by ω·δt (ω ≤ 0.2 rad/s) and Δv by g·δt; gimbal angles carry ulp(θ) ≈ 1e-15 rad.
double time_tol(double t) { return 8 * kEps * std::max(t, 1.0); }
double angle_tol(double t) { return 1e-15 + 0.2 * time_tol(t); }
double vel_tol(double t) { return 1e-16 + 10 * time_tol(t); }
double f2_tol(double t) { return 2e-15 + 100 * time_tol(t); }

TEST(GaussLegendre, ExactForPolynomialsUpToDegree2nMinus1) {
  for (int n = 1; n <= kMaxGaussPoints; ++n) {
    const GaussLegendre& g = gauss_legendre(n);
    for (int d = 0; d <= 2 * n - 1; ++d) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += g.w[j] * std::pow(g.x[j], d);
      const double exact = d % 2 ? 0.0 : 2.0 / (d + 1);
      EXPECT_NEAR(s, exact, 4e-16) << "n=" << n << " degree " << d;
    }
  }
  EXPECT_THROW(gauss_legendre(0), std::invalid_argument);
  EXPECT_THROW(gauss_legendre(kMaxGaussPoints + 1), std::invalid_argument);
}

// Constant rate w about Up, IMU starting aligned with ENU: C_n_p = Rz(θ), so
// ω_ip^p = (ΩcL sin θ, ΩcL cos θ, ΩsL + w) and f^p = (0, 0, γ). Samples wholly inside the cruise.
TEST(Increments, ConstantRateAboutUpMatchesClosedForm) {
  const double w = 10 * deg, a = 1e5 * deg;  // ramps of 1e-4 s
  const auto scheme = make_scheme({make_step({AxisKind::kOuter, 0, +1}, 3600 * deg, w, a, 10.0)}, Vec3::UnitZ());
  const BaseMotion base = test::site(34.0);
  const RinsScenario sc(base, scheme);
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double W = earth::kOmegaIe, L0 = base.position.lat, g = earth::normal_gravity(L0, base.position.h);
  // θ(t) from the scheme's own profile (its rounding is what the IMU sees); the test checks
  // the integration formulas: ∫sin θ = (cos θa − cos θb)/w with w the slope over the interval.
  const auto& prof = sc.turntable().steps()[0].profile;
  auto theta = [&](double t) { return rotation::sample(prof, t).angle; };
  for (int k = 1; k < 36000; k += 997) {
    const double ta = k * kDt, tb = (k + 1) * kDt, L = tb - ta;
    const IntervalIntegrals r = integ.integrate(ta, tb);
    const double tha = theta(ta), thb = theta(tb), we = (thb - tha) / L;
    const Vec3 expect_th(W * std::cos(L0) * (std::cos(tha) - std::cos(thb)) / we,
                         W * std::cos(L0) * (std::sin(thb) - std::sin(tha)) / we, W * std::sin(L0) * L + (thb - tha));
    EXPECT_MAT_NEAR(r.dtheta, expect_th, kAngleTol) << "t=" << ta;
    EXPECT_MAT_NEAR(r.dv, Vec3(0, 0, g * L), kVelTol);
    EXPECT_MAT_NEAR(r.f2, Vec3(0, 0, g * g * L), kF2Tol);
  }
}

// Constant rate about East (inner axis x): C_n_p = Rx(θ), ω_ip^p = (w, ΩcL c + ΩsL s, ΩsL c − ΩcL s),
// f^p = γ(0, s, c).
TEST(Increments, ConstantRateAboutEastMatchesClosedForm) {
  const double w = 9 * deg, a = 1e5 * deg;
  const auto scheme = make_scheme({make_step({AxisKind::kInner, 0, +1}, 3600 * deg, w, a, 10.0)});
  const BaseMotion base = test::site(-20.0);
  const RinsScenario sc(base, scheme);
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double W = earth::kOmegaIe, L0 = base.position.lat, g = earth::normal_gravity(L0, base.position.h);
  const auto& prof = sc.turntable().steps()[0].profile;
  for (int k = 1; k < 36000; k += 1201) {
    const double ta = k * kDt, tb = (k + 1) * kDt, L = tb - ta;
    const double tha = rotation::sample(prof, ta).angle, thb = rotation::sample(prof, tb).angle;
    const double we = (thb - tha) / L;
    const double Is = (std::cos(tha) - std::cos(thb)) / we, Ic = (std::sin(thb) - std::sin(tha)) / we;
    const IntervalIntegrals r = integ.integrate(ta, tb);
    const Vec3 expect_th(thb - tha, W * std::cos(L0) * Ic + W * std::sin(L0) * Is,
                         W * std::sin(L0) * Ic - W * std::cos(L0) * Is);
    EXPECT_MAT_NEAR(r.dtheta, expect_th, kAngleTol) << "t=" << ta;
    // Is, Ic lose digits to cancellation: eps/(w·dt) ≈ 1.4e-13 relative.
    EXPECT_MAT_NEAR(r.dv, Vec3(0, g * Is, g * Ic), 2e-14);
  }
}

// One full turn at constant rate: the horizontal Earth rate and gravity average out exactly.
TEST(Increments, FullTurnAveragesHorizontalTermsToZero) {
  const double w = 10 * deg, a = 1e5 * deg;
  const auto scheme = make_scheme({make_step({AxisKind::kInner, 0, +1}, 3600 * deg, w, a, 10.0)});
  const BaseMotion base = test::site(34.0);
  const RinsScenario sc(base, scheme);
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double t1 = 1.0, T = 360 * deg / w;  // 36 s: whole samples
  Eigen::Matrix<long double, 3, 1> th = Eigen::Matrix<long double, 3, 1>::Zero(), dv = th;
  const int n = static_cast<int>(std::lround(T / kDt));
  for (int k = 0; k < n; ++k) {
    const IntervalIntegrals r = integ.integrate(t1 + k * kDt, t1 + (k + 1) * kDt);
    th += r.dtheta.cast<long double>();
    dv += r.dv.cast<long double>();
  }
  // About x = East: the East Earth rate (zero) and w stay; North and Up rotate away. The
  // window is a whole turn only to ulp(37 s) in time and ulp(2π) in angle, which leaves
  // g·(4 ulp(37) + 4 ulp(2π)/w) ≈ 5e-13 m/s of gravity; the angles keep 1e-15.
  const double g = earth::normal_gravity(base.position.lat, base.position.h);
  const double kTurnVelTol = g * (4 * kEps * 64 + 4 * kEps * 8 / w);
  EXPECT_NEAR(static_cast<double>(th.x()), w * T, 1e-15);
  EXPECT_NEAR(static_cast<double>(th.y()), 0.0, 1e-15);
  EXPECT_NEAR(static_cast<double>(th.z()), 0.0, 1e-15);
  EXPECT_NEAR(static_cast<double>(dv.y()), 0.0, kTurnVelTol);
  EXPECT_NEAR(static_cast<double>(dv.z()), 0.0, kTurnVelTol);
}

// Without Earth rate, each step's Δθ sum is its rotation vector, and composing them follows
// the scheme's attitude through a whole fan48 period back to the start.
TEST(Increments, Fan48PeriodSumsAreTheStepRotations) {
  BaseMotion base = test::site();
  base.earth_rate = 0.0;
  const RinsScenario sc(base, io::load_scheme("fan48"));
  IncrementIntegrator integ(sc, Mat3::Zero());
  const auto& steps = sc.turntable().steps();
  Mat3 C = Mat3::Identity();  // C_p0_p: the IMU attitude relative to its start
  int k = 0;
  for (const auto& r : steps) {
    Vec3 sum = Vec3::Zero();
    while ((k + 1) * kDt <= r.t_end + 1e-9) {
      sum += integ.integrate(k * kDt, (k + 1) * kDt).dtheta;
      ++k;
    }
    const Mat3 expect = r.C_b_p_start.transpose() * r.C_b_p_end;
    EXPECT_MAT_NEAR(rv2m(sum), expect, 1e-14);
    C = C * rv2m(sum);
  }
  EXPECT_MAT_NEAR(C, Mat3::Identity(), 1e-13);
}

// The fast paths (closed forms and scalar moments) against the reference Gauss–Legendre on the
// full state, and both against a brute-force integration of RinsScenario::at().
TEST(Increments, FastPathsMatchReferenceAndBruteForceOverFan48) {
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  IncrementIntegrator fast(sc, Mat3::Zero());
  IntegratorOptions ref_opt;
  ref_opt.closed_form = false;
  ref_opt.quadrature_points = 8;
  IncrementIntegrator ref(sc, Mat3::Zero(), ref_opt);
  // One period and a bit (crosses into period 2), every sample, in both integrators.
  const int n = static_cast<int>(std::lround(sc.turntable().period() / kDt)) + 300;
  for (int k = 0; k < n; ++k) {
    const double ta = k * kDt, tb = (k + 1) * kDt;
    const IntervalIntegrals a = fast.integrate(ta, tb), b = ref.integrate(ta, tb);
    ASSERT_TRUE(rinskit::test::MatrixNear(a.dtheta, b.dtheta, kAngleTol)) << "t=" << ta;
    ASSERT_TRUE(rinskit::test::MatrixNear(a.dv, b.dv, kVelTol)) << "t=" << ta;
    ASSERT_TRUE(rinskit::test::MatrixNear(a.f2, b.f2, kF2Tol)) << "t=" << ta;
    if (k % 173 == 0) {
      const IntervalIntegrals c = test::brute_force(sc, ta, tb);
      ASSERT_TRUE(rinskit::test::MatrixNear(a.dtheta, c.dtheta, angle_tol(tb))) << "t=" << ta;
      ASSERT_TRUE(rinskit::test::MatrixNear(a.dv, c.dv, vel_tol(tb))) << "t=" << ta;
    }
  }
}

// Intervals that straddle breakpoints, long intervals (1 s at 1 Hz, 7 pieces), random access.
TEST(Increments, StraddlingAndLongIntervalsMatchBruteForce) {
  const RinsScenario sc(test::site(), io::load_scheme("yuan16"));
  IncrementIntegrator fast(sc, Mat3::Zero());
  for (double ta : {0.995, 19.0, 8.5, 1234.567, 5.0 * 640.0 - 0.3}) {
    for (double h : {0.01, 0.7, 3.0}) {
      const IntervalIntegrals a = fast.integrate(ta, ta + h);
      const IntervalIntegrals c = test::brute_force(sc, ta, ta + h, Mat3::Zero(), 16);
      // Up to 7 pieces per interval, each with the tolerance of one interval.
      EXPECT_MAT_NEAR(a.dtheta, c.dtheta, 7 * angle_tol(ta + h)) << ta << " " << h;
      EXPECT_MAT_NEAR(a.dv, c.dv, 7 * vel_tol(ta + h)) << ta << " " << h;
      EXPECT_MAT_NEAR(a.f2, c.f2, 7 * f2_tol(ta + h)) << ta << " " << h;
    }
  }
}

// A scheme that does not close (net +90° on the inner gimbal each period): later periods
// start where the previous one ended.
TEST(Increments, NonClosingSchemeFollowsAccumulatedGimbalAngles) {
  const auto scheme = make_scheme({make_step({AxisKind::kInner, 0, +1}, 90 * deg, 10 * deg, 10 * deg, 5.0),
                                   make_step({AxisKind::kOuter, 0, +1}, 90 * deg, 10 * deg, 10 * deg, 5.0),
                                   make_step({AxisKind::kOuter, 0, -1}, 90 * deg, 10 * deg, 10 * deg, 5.0)});
  BaseMotion base = test::site();
  base.earth_rate = 0.0;  // so Δθ sums are rotation vectors
  const RinsScenario sc(base, scheme);
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double T = sc.turntable().period();
  ASSERT_GT(T, 0.0);
  Mat3 C = sc.at(0.0).C_b_p;
  const int n = static_cast<int>(std::lround(3 * T / kDt));
  for (int k = 0; k < n; ++k) {
    const IntervalIntegrals r = integ.integrate(k * kDt, (k + 1) * kDt);
    C = C * rv2m(r.dtheta);  // exact: every interval rotates about one fixed axis
  }
  EXPECT_MAT_NEAR(C, sc.at(3 * T).C_b_p, 1e-12);
  EXPECT_NEAR(integ.inner(), 3 * 90 * deg, 1e-12);
  EXPECT_NEAR(integ.outer(), 0.0, 1e-12);
}

// Lever arms: the size effect against brute force, which takes α from RinsScenario::at().
TEST(Increments, LeverArmSizeEffectMatchesBruteForce) {
  Mat3 r;
  r << 0.03, -0.01, 0.02,  //
      0.01, 0.04, -0.02,   //
      -0.02, 0.01, 0.05;
  const RinsScenario sc(test::site(), io::load_scheme("fan48"));
  IncrementIntegrator integ(sc, r);
  for (double ta : {0.3, 1.0, 5.0, 9.5, 15.0, 200.995, 333.3}) {
    const IntervalIntegrals a = integ.integrate(ta, ta + kDt);
    const IntervalIntegrals c = test::brute_force(sc, ta, ta + kDt, r);
    // The size effect is ≤ w²·r·dt ≈ 2e-5 m/s: a few ulps of it, plus ω̇·δt of the ends.
    EXPECT_MAT_NEAR(a.dv_lever, c.dv_lever, 1e-19 + 0.2 * 0.05 * time_tol(ta)) << ta;
    EXPECT_MAT_NEAR(a.dv, c.dv, vel_tol(ta)) << ta;
    EXPECT_MAT_NEAR(a.f2, c.f2, f2_tol(ta)) << ta;
  }
  // Cruise at 10°/s about the inner axis x: the centripetal term −w²·(0, r_y, r_z) dominates.
  const IntervalIntegrals cruise = integ.integrate(5.0, 5.0 + kDt);
  const double w = 10 * deg;
  EXPECT_NEAR(cruise.dv_lever(1, 1), -w * w * r(1, 1) * kDt, 1e-9 * w * w * kDt);
}

// The size effect is the acceleration of a point fixed at r in p relative to the centre:
// C_p_i·d²(C_i_p·r)/dt², by central second differences of the truth attitude (step 1e-3 s:
// truncation ~ h²·ω⁴·r ≈ 1e-13, round-off ~ eps·r/h² ≈ 1e-11 m/s², against ~1.5e-3 m/s²).
TEST(Increments, SizeEffectIsTheRelativeAccelerationByFiniteDifferences) {
  BaseMotion base = test::site();
  base.sway_roll = {4 * deg, 9.0, 0.5};  // so the base's rates and accelerations count too
  const RinsScenario sc(base, io::load_scheme("fan48"));
  const Vec3 r(0.02, -0.05, 0.03);
  Mat3 lever = Mat3::Zero();
  lever.col(1) = r;
  IncrementIntegrator integ(sc, lever);
  const Mat3 C_e_n = earth::C_e_n(base.position.lat, base.position.lon);
  auto C_i_p = [&](double t) {
    return Mat3(rotation_matrix(Vec3::UnitZ(), base.earth_rate * t) * C_e_n * sc.at(t).C_n_p);
  };
  const double h = 1e-3, d = 1e-7;
  for (double t : {0.5, 4.0, 25.0, 66.6}) {
    const Vec3 fd = C_i_p(t).transpose() * (C_i_p(t + h) * r - 2 * C_i_p(t) * r + C_i_p(t - h) * r) / (h * h);
    const Vec3 integrand = integ.integrate(t - d, t + d).dv_lever.col(1) / (2 * d);
    EXPECT_MAT_NEAR(integrand, fd, 1e-8) << t;
  }
}

// A swaying base: reference quadrature against brute force through RinsScenario::at().
TEST(Increments, SwayingBaseMatchesBruteForce) {
  BaseMotion base = test::site();
  base.heading = 30 * deg;
  base.sway_pitch = {3 * deg, 7.0, 0.3};
  base.sway_roll = {5 * deg, 11.0, -1.0};
  base.sway_heading = {2 * deg, 13.0, 2.0};
  const RinsScenario sc(base, io::load_scheme("fan48"));
  IncrementIntegrator integ(sc, Mat3::Zero());
  for (double ta : {0.0, 0.995, 4.2, 10.0, 17.77, 500.0}) {
    const IntervalIntegrals a = integ.integrate(ta, ta + kDt);
    const IntervalIntegrals c = test::brute_force(sc, ta, ta + kDt);
    EXPECT_MAT_NEAR(a.dtheta, c.dtheta, angle_tol(ta)) << ta;
    EXPECT_MAT_NEAR(a.dv, c.dv, vel_tol(ta)) << ta;
  }
}

// A moving base: a vehicle accelerating, turning sharply in a moderate sea, under yuan16 with
// heading isolation and lever arms, against brute force on the truth (TruthState::at_moving).
TEST(Increments, MovingBaseWithIsolationAndLeverArmsMatchesBruteForce) {
  traj::TrajectorySpec t;
  t.start.position = {34 * deg, 108.9 * deg, 5.0};
  t.start.heading = 60 * deg;
  t.ramp = 2.0;
  traj::Segment a;
  a.kind = traj::SegmentKind::kAccelerate;
  a.speed = 8.0, a.duration = 30.0;
  traj::Segment turn;
  turn.kind = traj::SegmentKind::kTurn;
  turn.angle = 120 * deg, turn.rate = 15 * deg;
  traj::Segment c;
  c.kind = traj::SegmentKind::kCruise;
  c.duration = 1e3;
  t.segments = {a, turn, c};
  traj::named_sea_state("moderate", &t.sea);
  rotation::Scheme scheme = io::load_scheme("yuan16");
  scheme.turntable.heading_isolation = true;
  const RinsScenario sc(std::make_shared<const traj::Trajectory>(t), scheme);
  Mat3 r;
  r << 0.03, -0.01, 0.02,  //
      0.01, 0.04, -0.02,   //
      -0.02, 0.01, 0.05;
  IncrementIntegrator integ(sc, r);
  // 29.995 straddles the end of the acceleration, 31.995 the end of the turn's ramp (knots).
  for (double ta : {0.3, 5.0, 15.0, 29.995, 31.0, 31.995, 33.3, 200.995}) {
    const IntervalIntegrals x = integ.integrate(ta, ta + kDt);
    const IntervalIntegrals y = test::brute_force(sc, ta, ta + kDt, r, 16);
    // Brute force does not split at the trajectory's knots: across one, its 8-point panels of
    // 0.6 ms miss a jump of the jerk's rate (≤ 0.1 m/s⁴) by ~1e-13 m/s.
    const double knot = (ta == 29.995 || ta == 31.995) ? 1e-13 : 0.0;
    EXPECT_MAT_NEAR(x.dtheta, y.dtheta, angle_tol(ta) + knot) << ta;
    EXPECT_MAT_NEAR(x.dv, y.dv, vel_tol(ta) + knot) << ta;
    EXPECT_MAT_NEAR(x.dv_lever, y.dv_lever, 1e-18 + knot) << ta;
    EXPECT_MAT_NEAR(x.f2, y.f2, f2_tol(ta) + 10 * knot) << ta;
  }
  EXPECT_NEAR(integ.outer(), sc.at(200.995 + kDt).outer, 1e-12);  // the isolation is in the angle
}

TEST(Increments, NoRotationSchemeIsConstant) {
  const BaseMotion base = test::site(45.0);
  const RinsScenario sc(base, io::load_scheme("none"));
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double ta = 100.0, tb = 100.0 + kDt, L = tb - ta;  // L is dt to ulp(100 s)
  const IntervalIntegrals r = integ.integrate(ta, tb);
  EXPECT_MAT_NEAR(r.dtheta, earth::w_ie_n(base.position.lat) * L, 1e-22);
  EXPECT_MAT_NEAR(r.dv, Vec3(0, 0, earth::normal_gravity(base.position.lat, base.position.h) * L), 1e-17);
}

TEST(Increments, StartAfterRestsThenIntegratesTheSchemeShifted) {
  const BaseMotion base = test::site(34.0);
  rotation::Scheme s = io::load_scheme("fan48");
  const RinsScenario plain(base, s);
  const double S = 62.5;
  s.start_after = S;
  const RinsScenario late(base, s);
  IncrementIntegrator a(late, Mat3::Zero()), b(plain, Mat3::Zero());
  // At rest before S (also before 0): ω_ie and f of the start attitude, exactly linear in h.
  const IntervalIntegrals r0 = a.integrate(-0.01, 0.0), r1 = a.integrate(30.0, 30.01);
  const Mat3 C_p_n = s.turntable.C_b_p0.transpose();
  EXPECT_MAT_NEAR(r0.dtheta, (C_p_n * earth::w_ie_n(base.position.lat) * 0.01).eval(), 1e-20);
  EXPECT_MAT_NEAR(r1.dv, (C_p_n * late.f_n() * (30.01 - 30.0)).eval(), 1e-16);
  EXPECT_EQ(a.inner(), 0.0);
  // After S: the plain scheme's integrals at t − S (the interval ends differ by ulps of t).
  for (double t : {0.0, 0.37, 4.2, 9.995, 500.0}) {
    const IntervalIntegrals x = a.integrate(S + t, S + t + kDt), y = b.integrate(t, t + kDt);
    EXPECT_MAT_NEAR(x.dtheta, y.dtheta, angle_tol(S + t)) << t;
    EXPECT_MAT_NEAR(x.dv, y.dv, vel_tol(S + t)) << t;
    EXPECT_NEAR(a.inner(), b.inner(), 1e-12);
  }
  // An interval across S is the rest before it plus the scheme after it.
  const IntervalIntegrals x = a.integrate(S - 0.004, S + 0.006);
  const IntervalIntegrals rest = a.integrate(S - 0.004, S), run = b.integrate(0.0, 0.006);
  EXPECT_MAT_NEAR(x.dtheta, (rest.dtheta + run.dtheta).eval(), angle_tol(S));
  EXPECT_MAT_NEAR(x.dv, (rest.dv + run.dv).eval(), vel_tol(S));
}

TEST(Increments, BoundsOutsideTheTimeLineThrow) {
  // A NaN or infinite bound made the integrator loop over periods forever or convert NaN to an
  // integer (undefined behaviour). Negative times are allowed: the IMU rests before the scheme
  // starts (an accelerometer sampled later than the gyros reaches before t = 0).
  const RinsScenario sc(test::site(45.0), io::load_scheme("fan48"));
  IncrementIntegrator integ(sc, Mat3::Zero());
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : {std::pair{-1e20, 0.0}, std::pair{1.0, 0.5}, std::pair{nan, 1.0}, std::pair{0.0, nan},
                             std::pair{0.0, inf}, std::pair{-inf, 0.0}, std::pair{0.0, 1e20}})
    EXPECT_THROW(integ.integrate(a, b), std::invalid_argument) << a << " " << b;
  EXPECT_NO_THROW(integ.integrate(1.0, 1.0));  // an empty interval is fine
  EXPECT_NO_THROW(integ.integrate(1.0, 1.01));
  EXPECT_NO_THROW(integ.integrate(-1.0, 0.0));
}

}  // namespace
}  // namespace rinskit::imu
