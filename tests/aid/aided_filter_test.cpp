// The aided filter: its propagation against the exact exponential and Van Loan's integral of
// the shared model, its measurements against finite differences of the residuals the navigator
// forms, and a measurement update against the closed form of a scalar case.
#include "rinskit/aid/aided_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::aid {
namespace {
using units::deg;

// A ship at 12 m/s in a turn, the IMU turning on its turntable.
filter::LinearizationPoint moving_point() {
  filter::LinearizationPoint p;
  p.C_n_p = a2m(Vec3(2 * deg, -3 * deg, 40 * deg));
  p.lat = 35 * deg;
  p.h = 10.0;
  p.v_n = Vec3(7.0, 9.7, 0.2);
  p.w_ip_p = Vec3(0.001, -0.002, 0.105);  // 6 deg/s on the turntable
  p.f_ip_p = p.C_n_p.transpose() * Vec3(0.3, -0.2, 9.79);
  set_gravity_gradient(&p);
  return p;
}

TEST(AidedLayout, SizesAndNames) {
  EXPECT_EQ(AidedLayout().size(), 15);
  EXPECT_EQ(AidedLayout({true, false}).size(), 30);
  const AidedLayout all({true, true});
  EXPECT_EQ(all.size(), 34);
  EXPECT_EQ(all.index("dSgx"), 15);
  EXPECT_EQ(all.index("dvl_scale"), 30);
  EXPECT_EQ(all.velocity_log(), 30);
  EXPECT_EQ(all.index("dvl_mu_z"), 33);
  const AidedLayout dvl({false, true});
  EXPECT_EQ(dvl.size(), 19);
  EXPECT_EQ(dvl.index("eps_x"), 9);
  EXPECT_EQ(dvl.index("nonesuch"), -1);
}

TEST(AidedFilter, TransitionIsTheExponentialOfTheSharedModel) {
  const AidedLayout L({true, true});
  const int n = L.size();
  AidedFilter f(L, {}, LayoutMat::Identity(n, n));
  const filter::LinearizationPoint p = moving_point();
  LayoutMat A = LayoutMat::Zero(n, n);
  A.topLeftCorner(30, 30) = filter::system_matrix(p, L.base());
  for (double T : {0.1, 1.0, 2.0}) {
    f.predict(p, T);
    const LayoutMat exact = filter::transition_matrix(A, T);
    const double scale = exact.cwiseAbs().maxCoeff();
    EXPECT_LT((f.last_transition() - exact).cwiseAbs().maxCoeff(), 1e-12 * scale) << T;
    // And element by element, the small couplings too (a truncated series would lose the
    // elements whose leading term is of a high power first): relative to each element.
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        EXPECT_NEAR(f.last_transition()(r, c), exact(r, c), 1e-9 * std::abs(exact(r, c)) + 1e-300)
            << T << ": " << r << "," << c;
  }
}

TEST(AidedFilter, ProcessNoiseIsVanLoansIntegral) {
  const AidedLayout L({true, false});
  const int n = L.size();
  AidedNoise q;
  q.gyro_arw = 0.002 * deg / 60.0;        // 0.002 deg/√h
  q.accel_vrw = 5e-6 * 9.8 / 60.0 * 60.0; // 5 µg/√Hz-ish
  q.gyro_bias_rw = 1e-9;
  q.accel_bias_rw = 1e-7;
  q.gyro_matrix_rw = 3e-9;  // the re-calibration's random walks of E_g and K_a (about 10 ppm/√h)
  q.accel_matrix_rw = 5e-9;
  AidedFilter f(L, q, LayoutMat::Zero(n, n));
  const filter::LinearizationPoint p = moving_point();
  LayoutMat A = LayoutMat::Zero(n, n);
  A.topLeftCorner(30, 30) = filter::system_matrix(p, L.base());
  LayoutMat Qc = LayoutMat::Zero(n, n);
  for (int i = 0; i < 3; ++i) {
    Qc(i, i) = q.gyro_arw * q.gyro_arw;
    Qc(3 + i, 3 + i) = q.accel_vrw * q.accel_vrw;
    Qc(9 + i, 9 + i) = q.gyro_bias_rw * q.gyro_bias_rw;
    Qc(12 + i, 12 + i) = q.accel_bias_rw * q.accel_bias_rw;
  }
  for (int i = 15; i < 21; ++i) Qc(i, i) = q.gyro_matrix_rw * q.gyro_matrix_rw;   // E_g's 6
  for (int i = 21; i < 30; ++i) Qc(i, i) = q.accel_matrix_rw * q.accel_matrix_rw; // K_a's 9
  const double T = 1.0;
  f.predict(p, T);
  const LayoutMat exact = filter::discrete_process_noise(A, Qc, T);
  // Three Gauss–Legendre nodes are exact to s⁵; what remains is the s⁶ term, relative (‖A‖T)²
  // to the leading one of each element: compared on the diagonal scale of each pair of states.
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double s = std::sqrt(exact(r, r) * exact(c, c));
      EXPECT_NEAR(f.last_process_noise()(r, c), exact(r, c), 1e-9 * s + 1e-40) << r << "," << c;
    }
  // P = Q after one window from zero.
  EXPECT_LT((f.P() - exact).cwiseAbs().maxCoeff(), 1e-9 * exact.diagonal().maxCoeff());
}

// The residuals the navigator forms, evaluated at a truth perturbed by a known error, equal H·x
// to first order: finite differences of the true nonlinear residuals.
TEST(AidedMeasurements, GnssPositionAndVelocityMatchFiniteDifferences) {
  const AidedLayout L;
  const earth::Geodetic truth{35 * deg, 139 * deg, 20.0};
  const Mat3 C_n_b = a2m(Vec3(3 * deg, -2 * deg, 70 * deg));
  const Vec3 lever(0.5, 3.0, 15.0);
  const Vec3 w_nb_b(0.01, -0.02, 0.03);
  const double eps = 1e-6;
  LayoutVec x = LayoutVec::Zero(L.size());
  x.segment<3>(0) = Vec3(2e-4, -3e-4, 1e-3) * eps * 1e3;
  x.segment<3>(3) = Vec3(0.1, -0.2, 0.05) * eps * 1e3;
  x.segment<3>(6) = Vec3(2e-7, -1e-7, 3.0) * eps * 1e3;
  // The INS's state: truth plus the error (estimate − truth).
  const Mat3 C_ins = (Mat3::Identity() - skew(x.segment<3>(0))) * C_n_b;
  const earth::Geodetic ins{truth.lat + x(6), truth.lon + x(7), truth.h + x(8)};
  // Position: (p_ins ⊕ C_ins·l) − (p_true ⊕ C·l), in ENU metres.
  const Vec3 z = nav::position_error_enu(ins, truth) + C_ins * lever - C_n_b * lever;
  const AidedMeasurement m = gnss_position(L, truth.lat, truth.h, C_n_b * lever, Vec3::Zero(), 1.0);
  EXPECT_MAT_NEAR(Vec3(m.H * x), z, 1e-6 * z.norm());
  // Velocity: v + C·(ω×l), both with the INS's attitude and velocity error.
  const Vec3 v(3.0, 4.0, 0.1);
  const Vec3 zv = (v + x.segment<3>(3) + C_ins * w_nb_b.cross(lever)) - (v + C_n_b * w_nb_b.cross(lever));
  const AidedMeasurement mv = gnss_velocity(L, C_n_b * w_nb_b.cross(lever), Vec3::Zero(), 0.1);
  EXPECT_MAT_NEAR(Vec3(mv.H * x), zv, 1e-6 * zv.norm());
  EXPECT_DOUBLE_EQ(m.r(0), 1.0);
  EXPECT_DOUBLE_EQ(mv.r(2), 0.01);
  // The six-row fix is the two stacked, row for row.
  const Vec3 dp(0.3, -0.2, 0.1), dv(0.01, 0.02, -0.03);
  const AidedMeasurement p = gnss_position(L, truth.lat, truth.h, C_n_b * lever, dp, 1.0);
  const AidedMeasurement q = gnss_velocity(L, C_n_b * w_nb_b.cross(lever), dv, 0.1);
  const AidedMeasurement both =
      gnss_position_velocity(L, truth.lat, truth.h, C_n_b * lever, dp, 1.0, C_n_b * w_nb_b.cross(lever), dv, 0.1);
  ASSERT_EQ(both.rows, 6);
  ASSERT_EQ(both.H.cols(), L.size());
  EXPECT_TRUE(both.H.topRows(3) == p.H && both.H.bottomRows(3) == q.H);
  EXPECT_TRUE(both.z.head(3) == p.z && both.z.tail(3) == q.z);
  EXPECT_TRUE(both.r.head(3) == p.r && both.r.tail(3) == q.r);
}

TEST(AidedMeasurements, VelocityLogMatchesFiniteDifferences) {
  const AidedLayout L({false, true});
  const Mat3 C_n_b = a2m(Vec3(1 * deg, 4 * deg, -120 * deg));
  const Vec3 v_n(-6.0, 8.0, 0.3);
  const Vec3 v_b = C_n_b.transpose() * v_n;
  LayoutVec x = LayoutVec::Zero(L.size());
  const double s = 1e-3;
  x.segment<3>(0) = Vec3(2e-4, -3e-4, 1e-3) * s;
  x.segment<3>(3) = Vec3(0.1, -0.2, 0.05) * s;
  const int d = L.velocity_log();
  x(d) = 0.01 * s;
  x.segment<3>(d + 1) = Vec3(0.01, -0.02, 0.015) * s;
  // The log: ṽ_b = (1 + δk)(I − [δμ×])·v_b; the INS: C_b_n'·v'.
  const Mat3 C_ins = (Mat3::Identity() - skew(x.segment<3>(0))) * C_n_b;
  const Vec3 v_ins = v_n + x.segment<3>(3);
  const Vec3 log = (1.0 + x(d)) * (Mat3::Identity() - skew(x.segment<3>(d + 1))) * v_b;
  const Vec3 z = C_ins.transpose() * v_ins - log;
  const AidedMeasurement m = velocity_log(L, C_n_b, v_n, v_b, Vec3::Zero(), 0.05);
  EXPECT_MAT_NEAR(Vec3(m.H * x), z, 2e-3 * z.norm());
  // Without the log's states the same rows, minus their columns.
  const AidedMeasurement m0 = velocity_log(AidedLayout(), C_n_b, v_n, v_b, Vec3::Zero(), 0.05);
  EXPECT_EQ(m0.H.cols(), 15);
  EXPECT_MAT_NEAR(Mat3(m0.H.block<3, 3>(0, 3)), Mat3(C_n_b.transpose()), 0.0);
}

TEST(AidedFilter, ScalarUpdateIsTheClosedForm) {
  const AidedLayout L;
  const int n = L.size();
  LayoutMat P0 = LayoutMat::Identity(n, n);
  P0(3, 3) = 4.0;  // σ_vE = 2 m/s
  AidedFilter f(L, {}, P0);
  const AidedMeasurement m = zero_velocity(L, Vec3(1.0, 0.0, 0.0), 1.0);  // z = 1, R = 1
  const AidedUpdateStats st = f.update(m);
  EXPECT_NEAR(f.x()(3), 4.0 / 5.0, 1e-15);
  EXPECT_NEAR(f.P()(3, 3), 4.0 / 5.0, 1e-15);  // P·R/(P + R)
  EXPECT_NEAR(f.P()(4, 4), 0.5, 1e-15);
  EXPECT_NEAR(st.nis, 1.0 / 5.0, 1e-15);
  EXPECT_EQ(st.rows, 3);
  EXPECT_FALSE(st.rejected);
  // A gate rejects an outlier and leaves the filter as it was.
  const LayoutMat before = f.P();
  const AidedUpdateStats out = f.update(zero_velocity(L, Vec3(100.0, 0.0, 0.0), 1.0), 20.0);
  EXPECT_TRUE(out.rejected);
  EXPECT_GT(out.nis, 20.0);
  EXPECT_EQ(f.P(), before);
}

TEST(AidedFilter, BadInput) {
  const AidedLayout L;
  EXPECT_THROW(AidedFilter(L, {}, LayoutMat::Identity(3, 3)), std::invalid_argument);
  LayoutMat P = LayoutMat::Identity(15, 15);
  P(0, 1) = 0.5;
  EXPECT_THROW(AidedFilter(L, {}, P), std::invalid_argument);
  AidedNoise q;
  q.gyro_arw = -1.0;
  EXPECT_THROW(AidedFilter(L, q, LayoutMat::Identity(15, 15)), std::invalid_argument);
  AidedFilter f(L, {}, LayoutMat::Identity(15, 15));
  EXPECT_THROW(f.predict(moving_point(), 0.0), std::invalid_argument);
  AidedMeasurement m = zero_velocity(L, Vec3(NAN, 0.0, 0.0), 1.0);
  EXPECT_THROW(f.update(m), std::runtime_error);
}

}  // namespace
}  // namespace rinskit::aid
