#include "rinskit/filter/error_dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::filter {
namespace {

// ---- The nonlinear navigation equations, true and computed, and their exact error rate. ----

struct Nav {
  Mat3 C_n_p;
  Vec3 v_n;
  double lat, lon, h;
};

// Navigation state derivative in ENU for gyro/accel readings w_ip_p, f_ip_p. The radii of
// curvature are held at rm, rn of the true latitude (the model neglects ∂R/∂L), plus the
// state's own height; gravity is WGS-84 normal gravity.
struct NavRate {
  Mat3 dC;
  Vec3 dv;
  Vec3 dpos;  // (L̇, λ̇, ḣ)
};
NavRate nav_rate(const Nav& s, const Vec3& w_ip_p, const Vec3& f_ip_p, double rm, double rn) {
  const double rm_h = rm + s.h, rn_h = rn + s.h;
  const Vec3 w_ie = earth::kOmegaIe * Vec3(0.0, std::cos(s.lat), std::sin(s.lat));
  const Vec3 w_en(-s.v_n.y() / rm_h, s.v_n.x() / rn_h, s.v_n.x() * std::tan(s.lat) / rn_h);
  const Vec3 g_n(0.0, 0.0, -earth::normal_gravity(s.lat, s.h));
  NavRate r;
  r.dC = s.C_n_p * skew(w_ip_p) - skew(w_ie + w_en) * s.C_n_p;
  r.dv = s.C_n_p * f_ip_p - (2.0 * w_ie + w_en).cross(s.v_n) + g_n;
  r.dpos = Vec3(s.v_n.y() / rm_h, s.v_n.x() / (rn_h * std::cos(s.lat)), s.v_n.z());
  return r;
}

// Right Jacobian of SO(3): exp(θ + δ) ≈ exp(θ)·exp(Jr(θ)·δ).
Mat3 right_jacobian(const Vec3& th) {
  const double a = th.norm();
  if (a < 1e-12) return Mat3::Identity();
  const Mat3 K = skew(th);
  return Mat3::Identity() - (1.0 - std::cos(a)) / (a * a) * K + (a - std::sin(a)) / (a * a * a) * K * K;
}

// Exact time derivative of the 30-state error x at a true state and true sensor inputs. The
// computed state is the truth perturbed by x (C_n'_p = exp(−[φ×])·C_n_p), the sensors read the
// truth plus the errors of eq. (2) in x, and the sensor parameters are constant.
StateVec error_rate(const Nav& truth, const Vec3& w_ip_p, const Vec3& f_ip_p, const StateVec& x) {
  const double rm = earth::meridian_radius(truth.lat);
  const double rn = earth::prime_vertical_radius(truth.lat);
  const Vec3 phi = x.segment<3>(kAtt);
  Nav comp = truth;
  comp.C_n_p = rv2m(-phi) * truth.C_n_p;
  comp.v_n = truth.v_n + x.segment<3>(kVel);
  comp.lat += x(kLat);
  comp.lon += x(kLon);
  comp.h += x(kHeight);
  const Vec3 w_meas = w_ip_p + gyro_error_matrix(x) * w_ip_p + x.segment<3>(kGyroBias);
  const Vec3 f_meas = f_ip_p + accel_error_matrix(x) * f_ip_p + x.segment<3>(kAccelBias);
  const NavRate rt = nav_rate(truth, w_ip_p, f_ip_p, rm, rn);
  const NavRate rc = nav_rate(comp, w_meas, f_meas, rm, rn);
  // R = C_n'_n = exp([θ×]) with θ = −φ; Rᵀ·Ṙ = [(Jr(θ)·θ̇)×].
  const Mat3 R = comp.C_n_p * truth.C_n_p.transpose();
  const Mat3 dR = rc.dC * truth.C_n_p.transpose() + comp.C_n_p * rt.dC.transpose();
  const Mat3 S = R.transpose() * dR;
  const Vec3 omega(S(2, 1), S(0, 2), S(1, 0));
  const Vec3 dtheta = right_jacobian(-phi).inverse() * omega;
  StateVec dx = StateVec::Zero();
  dx.segment<3>(kAtt) = -dtheta;
  dx.segment<3>(kVel) = rc.dv - rt.dv;
  dx.segment<3>(kPos) = rc.dpos - rt.dpos;
  return dx;
}

// Central-difference step per state, about 1e-4 of each state's natural scale, so that the
// truncation error (step²) and round-off (1e-16·value/step) are both far below the tolerance.
StateVec fd_steps() {
  StateVec d;
  d.segment<3>(kAtt).setConstant(1e-5);          // rad
  d.segment<3>(kVel).setConstant(1e-3);          // m/s
  d(kLat) = d(kLon) = 1e-6;                      // rad (6 m)
  d(kHeight) = 1.0;                              // m
  d.segment<3>(kGyroBias).setConstant(1e-6);     // rad/s
  d.segment<3>(kAccelBias).setConstant(1e-3);    // m/s²
  d.tail<15>().setConstant(1e-4);                // ratios
  return d;
}

StateMat numeric_jacobian(const Nav& truth, const Vec3& w, const Vec3& f) {
  const StateVec d = fd_steps();
  StateMat J;
  for (int j = 0; j < kNumStates; ++j) {
    StateVec xp = StateVec::Zero(), xm = StateVec::Zero();
    xp(j) = d(j);
    xm(j) = -d(j);
    J.col(j) = (error_rate(truth, w, f, xp) - error_rate(truth, w, f, xm)) / (2.0 * d(j));
  }
  return J;
}

// Compare column by column, each against a tolerance relative to the larger of the column's
// and the row's scales, so that 1/R-sized entries are checked as strictly as g-sized ones.
// 1e-6 relative: the FD truncation error is O(step²·curvature), about 1e-8 relative here.
constexpr double kRelTol = 1e-6;
void expect_matches(const StateMat& A, const StateMat& J) {
  for (int i = 0; i < kNumStates; ++i)
    for (int j = 0; j < kNumStates; ++j) {
      const double scale = std::max({A.row(i).cwiseAbs().maxCoeff() * 1e-3, A.col(j).cwiseAbs().maxCoeff() * 1e-3,
                                     std::abs(A(i, j)), 1e-300});
      EXPECT_NEAR(A(i, j), J(i, j), kRelTol * scale) << "row " << kStateNames[i] << " col " << kStateNames[j];
    }
}

TEST(ErrorDynamics, StaticBaseMatchesFiniteDifferences) {
  const double lat = 28.2 * units::deg, h = 50.0;
  Nav truth{rotation_matrix(Vec3(1, 2, 3).normalized(), 0.7), Vec3::Zero(), lat, 1.9, h};
  const LinearizationPoint p = static_point(truth.C_n_p, lat, h, earth::normal_gravity(lat, h));
  const StateMat A = system_matrix(p);
  expect_matches(A, numeric_jacobian(truth, p.w_ip_p, p.f_ip_p));
}

TEST(ErrorDynamics, MovingRotatingBaseMatchesFiniteDifferences) {
  // All the terms of eq. (1): velocity, transport rate, and arbitrary sensor inputs.
  const double lat = -41.0 * units::deg, h = 1200.0;
  Nav truth{rotation_matrix(Vec3(-2, 1, 0.5).normalized(), 2.1), Vec3(150.0, -80.0, 3.0), lat, 0.3, h};
  LinearizationPoint p;
  p.C_n_p = truth.C_n_p;
  p.w_ip_p = Vec3(0.1, -0.2, 0.05);
  p.f_ip_p = Vec3(1.5, -0.7, 9.6);
  p.lat = lat;
  p.h = h;
  p.v_n = truth.v_n;
  const GravityGradient gg = normal_gravity_gradient(lat, h);
  p.dgU_dlat = -gg.d_lat;
  p.dgU_dh = -gg.d_h;
  const StateMat A = system_matrix(p);
  expect_matches(A, numeric_jacobian(truth, p.w_ip_p, p.f_ip_p));
}

TEST(ErrorDynamics, GravityGradientMatchesFiniteDifferences) {
  const double lat = 0.6, h = 300.0;
  const GravityGradient gg = normal_gravity_gradient(lat, h);
  const double dl = 1e-5, dh = 1.0;
  EXPECT_NEAR(gg.d_lat, (earth::normal_gravity(lat + dl, h) - earth::normal_gravity(lat - dl, h)) / (2 * dl), 1e-8);
  EXPECT_NEAR(gg.d_h, (earth::normal_gravity(lat, h + dh) - earth::normal_gravity(lat, h - dh)) / (2 * dh), 1e-12);
  // The free-air gradient is about −2γ/a, to the relative order f + m ≈ 0.007 of TR8350.2 eq. 4-3.
  constexpr double kFreeAirRelTol = 0.01;
  const double free_air = -2.0 * earth::normal_gravity(lat, h) / earth::kA;
  EXPECT_NEAR(gg.d_h, free_air, kFreeAirRelTol * std::abs(free_air));
}

TEST(ErrorDynamics, KnownEntriesOnLevelStaticBase) {
  // IMU frame coincident with ENU: δv̇_E = −g·φ_N, δv̇_N = +g·φ_E, φ̇ = −ε, δv̇ = ∇.
  const double lat = 30.0 * units::deg, g = 9.79;
  const StateMat A = system_matrix(static_point(Mat3::Identity(), lat, 0.0, g));
  EXPECT_DOUBLE_EQ(A(kVel + 0, kAtt + 1), -g);
  EXPECT_DOUBLE_EQ(A(kVel + 1, kAtt + 0), g);
  const Mat3 A_att_eps = A.block<3, 3>(kAtt, kGyroBias);
  const Mat3 A_vel_nabla = A.block<3, 3>(kVel, kAccelBias);
  EXPECT_MAT_NEAR(A_att_eps, (-Mat3::Identity()).eval(), 0.0);
  EXPECT_MAT_NEAR(A_vel_nabla, Mat3::Identity(), 0.0);
  // Scale factor dSaz sees the full specific force on z; dSax sees none.
  EXPECT_DOUBLE_EQ(A(kVel + 2, state_index("dSaz")), g);
  EXPECT_DOUBLE_EQ(A(kVel + 2, state_index("dSax")), 0.0);
  EXPECT_DOUBLE_EQ(A(kVel + 1, state_index("dMayz")), g);
  // Gyro states see Earth rate: dSgy ← Ω cos L on y.
  EXPECT_DOUBLE_EQ(A(kAtt + 1, state_index("dSgy")), -earth::kOmegaIe * std::cos(lat));
  EXPECT_DOUBLE_EQ(A(kHeight, kVel + 2), 1.0);
  // Sensor states are constant.
  EXPECT_EQ(A.bottomRows(21).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ErrorDynamics, MeasurementMatrices) {
  const MeasurementMat Hv = measurement_matrix(Measurement::kVelocity);
  const MeasurementMat Hp = measurement_matrix(Measurement::kPosition);
  const MeasurementMat Hb = measurement_matrix(Measurement::kBoth);
  ASSERT_EQ(Hv.rows(), 3);
  ASSERT_EQ(Hb.rows(), 6);
  StateVec x = StateVec::LinSpaced(1.0, 30.0);
  EXPECT_MAT_NEAR((Hv * x), Vec3(4, 5, 6), 0.0);
  EXPECT_MAT_NEAR((Hp * x), Vec3(7, 8, 9), 0.0);
  EXPECT_MAT_NEAR((Hb * x), (Vec6() << 4, 5, 6, 7, 8, 9).finished(), 0.0);
}

TEST(ErrorDynamics, TransitionMatchesSeriesAndComposes) {
  const StateMat A = system_matrix(static_point(rotation_matrix(Vec3::UnitX(), 0.4), 0.5, 0.0, 9.8));
  // exp(A·(t1 + t2)) = exp(A·t1)·exp(A·t2), and Φ(0) = I.
  const StateMat P1 = transition_matrix(A, 30.0), P2 = transition_matrix(A, 70.0);
  const StateMat P = transition_matrix(A, 100.0);
  EXPECT_MAT_NEAR(P, (P1 * P2).eval(), 1e-9 * P.cwiseAbs().maxCoeff());
  EXPECT_MAT_NEAR(transition_matrix(A, 0.0), StateMat::Identity(), 0.0);
  // Short step: I + A·dt + (A·dt)²/2 to third order.
  const double dt = 1e-3;
  const StateMat S = StateMat::Identity() + A * dt + 0.5 * A * A * dt * dt;
  EXPECT_MAT_NEAR(transition_matrix(A, dt), S, 1e-8);
  // A bias ε_x on a level IMU tilts φ_E by −ε·t over a short time.
  EXPECT_NEAR(transition_matrix(A, 1.0)(kAtt, kGyroBias), -1.0, 1e-3);
}

TEST(ErrorDynamics, DiscreteNoiseMatchesQuadrature) {
  const Mat3 C = rotation_matrix(Vec3(0, 1, 1).normalized(), 1.0);
  const StateMat A = system_matrix(static_point(C, 0.5, 0.0, 9.8));
  ProcessNoise q;
  q.gyro_arw = 0.002 * units::deg_per_sqrt_h;
  q.accel_vrw = 10.0 * units::ug_per_sqrt_hz;
  q.gyro_bias_rw = 1e-9;
  const StateMat Qc = process_noise_density(C, q);
  const double dt = 20.0;
  const StateMat Qd = discrete_process_noise(A, Qc, dt);
  // Simpson's rule on ∫ Φ(s) Qc Φ(s)ᵀ ds with 200 intervals.
  const int n = 200;
  StateMat sum = StateMat::Zero();
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const StateMat P = transition_matrix(A, dt * k / n);
    sum += w * P * Qc * P.transpose();
  }
  sum *= dt / (3.0 * n);
  EXPECT_MAT_NEAR(Qd, sum, 1e-6 * Qd.cwiseAbs().maxCoeff());
  EXPECT_NEAR(Qd(kAtt, kAtt), q.gyro_arw * q.gyro_arw * dt, 1e-3 * q.gyro_arw * q.gyro_arw * dt);
}

// ---- Layouts and option columns -----------------------------------------------------------

TEST(ErrorDynamics, LayoutMatrixRestrictsThePaperMatrix) {
  LinearizationPoint p = static_point(rotation_matrix(Vec3(1, -1, 2).normalized(), 0.9), 0.4, 10.0, 9.79);
  p.w_ip_p += Vec3(0.1, 0.0, -0.05);
  const StateMat A = system_matrix(p);
  const LayoutMat B = system_matrix(p, StateLayout::paper());
  EXPECT_MAT_NEAR(B, A, 0.0);
  // The accelerometer-referenced layout holds the same columns for the elements it keeps.
  LayoutOptions o;
  o.reference = ReferenceTriad::kAccel;
  const StateLayout La(o);
  const LayoutMat Aa = system_matrix(p, La);
  // E_g full: the model's column for E_g(0, 1) is −C.col(0)·ω_y.
  const Vec3 expected = -p.C_n_p.col(0) * p.w_ip_p(1);
  EXPECT_MAT_NEAR(Vec3(Aa.block<3, 1>(kAtt, La.index("dMgxy"))), expected, 0.0);
  EXPECT_MAT_NEAR(Vec3(Aa.block<3, 1>(kVel, La.index("dMazy"))), Vec3(A.block<3, 1>(kVel, state_index("dMazy"))), 0.0);
  // The alignment layout is the top-left navigation block with the bias columns.
  const StateLayout Lal = StateLayout::alignment();
  const LayoutMat F = system_matrix(p, Lal);
  EXPECT_MAT_NEAR(Mat3(F.block<3, 3>(0, 0)), Mat3(A.block<3, 3>(kAtt, kAtt)), 0.0);
  EXPECT_MAT_NEAR(Mat3(F.block<3, 3>(3, 0)), Mat3(A.block<3, 3>(kVel, kAtt)), 0.0);
  EXPECT_MAT_NEAR(Mat3(F.block<3, 3>(0, 6)), Mat3(A.block<3, 3>(kAtt, kGyroBias)), 0.0);
  EXPECT_MAT_NEAR(Mat3(F.block<3, 3>(3, 9)), Mat3(A.block<3, 3>(kVel, kAccelBias)), 0.0);
}

// The option columns against independent answers: the error model's own nonlinearity, the
// second derivative of a body-fixed point's inertial position from the turntable kinematics
// (size effect), and the derivative of the specific force in p along the true motion (time
// offset), all by central differences at an instant when the turntable accelerates.
TEST(ErrorDynamics, OptionColumnsMatchFiniteDifferencesOfThePhysics) {
  rotation::Scheme sch;
  sch.name = "test";
  sch.turntable.inner_axis_p = Vec3(0, 0, 1);
  sch.turntable.outer_axis_b = Vec3(1, 0, 0);
  sch.turntable.C_b_p0 = rotation_matrix(Vec3(1, 2, 3).normalized(), 0.3);
  rotation::Step st;
  st.axis = {rotation::AxisKind::kOuter, 0, +1};
  st.angle = 1.5;
  st.rate = 0.3;
  st.acceleration = 0.2;
  st.dwell = 1.0;
  rotation::Step st2 = st;
  st2.axis = {rotation::AxisKind::kInner, 0, -1};
  sch.steps = {st, st2};
  imu::BaseMotion base;
  base.position = {0.5, 1.0, 100.0};
  base.earth_rate = 0.0;  // n is inertial: the size effect is the second derivative in n
  const imu::RinsScenario sc(base, sch);
  const double t = 0.7;  // in the first ramp: ω and α both non-zero, about an axis oblique in p
  const imu::TruthState tr = sc.at(t);
  ASSERT_GT(tr.dw_ip_p.norm(), 0.1);
  LinearizationPoint p = static_point(tr.C_n_p, base.position.lat, base.position.h, sc.f_n().z());
  p.w_ip_p = tr.w_ip_p;
  p.f_ip_p = tr.f_ip_p;
  p.dw_ip_p = tr.dw_ip_p;
  LayoutOptions o;
  o.nonlinearity = o.lever_arms = o.time_offset = true;
  o.lever_reference = 1;
  const StateLayout L(o);
  const LayoutMat A = system_matrix(p, L);

  // Nonlinearity: δf = imu::accel_error(model with K2), by central differences in K2_k.
  for (int k = 0; k < 3; ++k) {
    imu::ImuErrorModel mp = imu::perfect_imu(), mm = imu::perfect_imu();
    const double d = 1e-6;
    mp.accel.nonlinearity(k) = d;
    mm.accel.nonlinearity(k) = -d;
    const Vec3 col = tr.C_n_p * (imu::accel_error(mp, tr.f_ip_p) - imu::accel_error(mm, tr.f_ip_p)) / (2 * d);
    EXPECT_MAT_NEAR(Vec3(A.block<3, 1>(L.vel(), L.nonlinearity() + k)), col, 1e-9 * col.norm() + 1e-15);
  }
  // Size effect: accelerometer k at r senses e_k·C_p_i·d²/dt²(C_i_p·r) more (Earth rate off:
  // i = n, the base's origin is inertially fixed up to gravity).
  const double h = 1e-3;
  auto C_n_p = [&](double tt) { return sc.at(tt).C_n_p; };
  const Mat3 D2 = tr.C_n_p.transpose() * (C_n_p(t + h) - 2.0 * C_n_p(t) + C_n_p(t - h)) / (h * h);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j) {
      const int i = L.lever_index(k, j);
      if (k == o.lever_reference) {
        EXPECT_EQ(i, -1);
        continue;
      }
      const Vec3 col = tr.C_n_p.col(k) * D2(k, j);
      EXPECT_MAT_NEAR(Vec3(A.block<3, 1>(L.vel(), i)), col, 1e-5 * std::max(col.norm(), 1e-3)) << L.name(i);
    }
  // Time offset: f̃(t) = f^p(t − τ), so ∂δf/∂τ = −ḟ^p; on the rotating Earth this time.
  imu::BaseMotion earth_base = base;
  earth_base.earth_rate = earth::kOmegaIe;
  const imu::RinsScenario sce(earth_base, sch);
  const imu::TruthState te = sce.at(t);
  LinearizationPoint pe = static_point(te.C_n_p, base.position.lat, base.position.h, sce.f_n().z());
  pe.w_ip_p = te.w_ip_p;
  pe.f_ip_p = te.f_ip_p;
  const Vec3 fdot = (sce.at(t + h).f_ip_p - sce.at(t - h).f_ip_p) / (2 * h);
  const Vec3 col = -te.C_n_p * fdot;
  const LayoutMat Ae = system_matrix(pe, L);
  EXPECT_MAT_NEAR(Vec3(Ae.block<3, 1>(L.vel(), L.time_offset())), col, 1e-6 * col.norm());
  // Every option column is zero outside the δv rows.
  for (int c = 30; c < L.size(); ++c) {
    EXPECT_EQ(A.col(c).head(3).cwiseAbs().maxCoeff(), 0.0) << L.name(c);
    EXPECT_EQ(A.col(c).tail(L.size() - 6).cwiseAbs().maxCoeff(), 0.0) << L.name(c);
  }
}

TEST(ErrorDynamics, TimeOffsetColumnTurnsWithTheIMURelativeToN) {
  // On the rotating Earth f^n is constant in n, so ḟ^p = −ω_np^p × f^p with ω_np = ω_ip − C_p_n·ω_ie.
  const Mat3 C = rotation_matrix(Vec3(1, 1, 0).normalized(), 0.8);
  LinearizationPoint p = static_point(C, 0.6, 0.0, 9.8);
  p.w_ip_p += Vec3(0.0, 0.17, 0.0);  // turning at 10°/s about y
  LayoutOptions o;
  o.time_offset = true;
  const StateLayout L(o);
  const LayoutMat A = system_matrix(p, L);
  const Vec3 w_np = p.w_ip_p - C.transpose() * earth::w_ie_n(0.6);
  const Vec3 exact = C * w_np.cross(p.f_ip_p);
  const Vec3 model = A.block<3, 1>(L.vel(), L.time_offset());
  EXPECT_MAT_NEAR(model, exact, 1e-15);
  // At rest f^p does not turn: no effect.
  const LinearizationPoint rest = static_point(C, 0.6, 0.0, 9.8);
  EXPECT_LT(Vec3(system_matrix(rest, L).block<3, 1>(L.vel(), L.time_offset())).norm(), 1e-18);
}

TEST(ErrorDynamics, NonFiniteMatricesThrow) {
  // A NaN or infinite entry converted an infinite log2 to an integer squaring count (undefined).
  StateMat A = StateMat::Zero();
  A(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(transition_matrix(A, 1.0), std::invalid_argument);
  EXPECT_THROW(transition_matrix(StateMat(StateMat::Identity()), std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(discrete_process_noise(A, StateMat(StateMat::Identity()), 1.0), std::invalid_argument);
  EXPECT_THROW(transition_matrix(LayoutMat(A), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::filter

// ---- The moving-base model against injected errors on a trajectory -----------------------
// Two strapdown navigators on the exact increments of a land vehicle (acceleration, a 90° turn
// on a 40 m radius at 50 km/h: 4.8 m/s² of centripetal force) with the turntable running fan48:
// the reference starts from the truth, the other with injected navigation errors and sees the
// increments corrupted by injected sensor errors. Their difference after the manoeuvres is the
// error the model's Φ, chained over 0.1 s windows at the reference's mean motion, predicts; a
// model with the static-base shortcut (f = gravity, v = 0) misses it by far.

namespace rinskit::filter {
namespace {

TEST(ErrorDynamics, MovingBaseModelPredictsInjectedErrorsOnATrajectory) {
  const StateLayout L(LayoutOptions{});  // the 30 states
  const imu::RinsScenario sc(io::load_trajectory("land"), io::load_scheme("fan48"));
  imu::SimulatorOptions so;
  so.noise = false;
  imu::ImuSimulator sim(sc, io::load_error_model("perfect"), so);
  const imu::TruthState t0 = sc.at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n;
  s0.pos = t0.position;
  // Injected errors (estimate − truth; sensors measured − true).
  StateVec x0 = StateVec::Zero();
  x0.segment<3>(kAtt) = Vec3(4e-5, -3e-5, 1e-4);
  x0.segment<3>(kVel) = Vec3(0.01, -0.02, 0.005);
  x0.segment<3>(kPos) = Vec3(2e-7, -1.5e-7, 0.5);
  x0.segment<3>(kGyroBias) = Vec3(0.02, -0.03, 0.05) * units::deg / 3600.0;
  x0.segment<3>(kAccelBias) = Vec3(5e-4, -3e-4, 2e-4);
  Mat3 E = Mat3::Zero(), K = Mat3::Zero();
  E << 20e-6, 0, 0, 15e-6, -10e-6, 0, -8e-6, 12e-6, 30e-6;
  K << 40e-6, 10e-6, -20e-6, -15e-6, -25e-6, 8e-6, 12e-6, -9e-6, 35e-6;
  set_sensor_matrices(E, K, &x0);
  nav::NavState s1 = s0;
  s1.q_n_p = m2q(Mat3((Mat3::Identity() - skew(x0.segment<3>(kAtt))) * t0.C_n_p));
  s1.v_n += x0.segment<3>(kVel);
  s1.pos.lat += x0(kLat);
  s1.pos.lon += x0(kLon);
  s1.pos.h += x0(kHeight);
  nav::StrapdownOptions opt;
  opt.vertical = nav::VerticalChannel::kFree;
  opt.earth_refresh_angle = 0.0;
  opt.earth_refresh_height = 0.0;
  nav::Strapdown ref(s0, so.dt, opt), err(s1, so.dt, opt);
  const Vec3 eps = x0.segment<3>(kGyroBias), nabla = x0.segment<3>(kAccelBias);

  constexpr int kWindow = 10;  // samples: 0.1 s
  StateMat Phi = StateMat::Identity(), Phi_static = StateMat::Identity();
  Vec3 sum_th = Vec3::Zero(), sum_dv_n = Vec3::Zero(), sum_v = Vec3::Zero();
  Eigen::Vector4d sum_q = Eigen::Vector4d::Zero();
  int updates = 0;
  imu::ImuSample s;
  const long n = 48000;  // 480 s: the rest, then the acceleration, the cruise and the turn
  for (long k = 1; k <= n; ++k) {
    sim.next(&s);
    const Mat3 C_before = ref.state().q_n_p.toRotationMatrix();
    ref.push(s.dtheta, s.dv);
    err.push(Vec3(s.dtheta + E * s.dtheta + eps * so.dt), Vec3(s.dv + K * s.dv + nabla * so.dt));
    sum_th += s.dtheta;
    sum_dv_n += C_before * s.dv;
    if (k % 2 == 0) {
      Quat q = ref.state().q_n_p;
      if (q.coeffs().dot(sum_q) < 0.0) q.coeffs() = -q.coeffs();
      sum_q += q.coeffs();
      sum_v += ref.state().v_n;
      ++updates;
    }
    if (k % kWindow != 0) continue;
    const double T = kWindow * so.dt;
    LinearizationPoint p;
    p.C_n_p = Quat(sum_q).normalized().toRotationMatrix();
    p.w_ip_p = sum_th / T;
    p.f_ip_p = p.C_n_p.transpose() * (sum_dv_n / T);
    p.v_n = sum_v / updates;
    p.lat = ref.state().pos.lat;
    p.h = ref.state().pos.h;
    const GravityGradient gg = normal_gravity_gradient(p.lat, p.h);
    p.dgU_dlat = -gg.d_lat;
    p.dgU_dh = -gg.d_h;
    Phi = transition_matrix(system_matrix(p), T) * Phi;
    LinearizationPoint ps = static_point(p.C_n_p, p.lat, p.h, earth::normal_gravity(p.lat, p.h));
    ps.w_ip_p = p.w_ip_p;  // the static shortcut keeps the turntable's rate, drops f and v
    ps.dgU_dlat = p.dgU_dlat;
    ps.dgU_dh = p.dgU_dh;
    Phi_static = transition_matrix(system_matrix(ps), T) * Phi_static;
    sum_th.setZero();
    sum_dv_n.setZero();
    sum_v.setZero();
    sum_q.setZero();
    updates = 0;
  }
  // The actual error, in the model's terms.
  Vec<9> actual;
  actual.segment<3>(kAtt) = nav::misalignment(err.state().q_n_p.toRotationMatrix(), ref.state().q_n_p.toRotationMatrix());
  actual.segment<3>(kVel) = err.state().v_n - ref.state().v_n;
  actual(kLat) = err.state().pos.lat - ref.state().pos.lat;
  actual(kLon) = err.state().pos.lon - ref.state().pos.lon;
  actual(kHeight) = err.state().pos.h - ref.state().pos.h;
  const Vec<9> model = (Phi * x0).head<9>(), shortcut = (Phi_static * x0).head<9>();
  // Compare per block, relative to each block's size (second-order terms: |φ|·|φ| ≈ 1e-8 of 1e-4).
  auto rel = [&](const Vec<9>& m, int off) {
    return (m.segment<3>(off) - actual.segment<3>(off)).norm() / actual.segment<3>(off).norm();
  };
  std::printf("attitude %.2e (static shortcut %.2e), velocity %.2e (%.2e), position %.2e (%.2e)\n", rel(model, kAtt),
              rel(shortcut, kAtt), rel(model, kVel), rel(shortcut, kVel), rel(model, kPos), rel(shortcut, kPos));
  // Measured: 8e-5, 4e-4, 7e-4 (the position's is the neglected ∂R/∂L, of relative order e²).
  EXPECT_LT(rel(model, kAtt), 1e-3);
  EXPECT_LT(rel(model, kVel), 2e-3);
  EXPECT_LT(rel(model, kPos), 3e-3);
  EXPECT_GT(rel(shortcut, kVel), 10.0 * rel(model, kVel));
}

}  // namespace
}  // namespace rinskit::filter
