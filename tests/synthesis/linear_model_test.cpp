#include "rinskit/synthesis/linear_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::synthesis {
namespace {

using filter::kNumNavStates;
using filter::StateMat;
using filter::StateVec;

analysis::SiteOptions site34() {
  analysis::SiteOptions s;
  s.latitude = 34.0 * units::deg;
  return s;
}

filter::LinearizationPoint point(const Mat3& C, const Vec3& w_bp_p, const analysis::SiteOptions& site) {
  analysis::Segment seg;
  seg.C_n_p = C;
  seg.w_ip_p = w_bp_p + C.transpose() * earth::w_ie_n(site.latitude);
  return analysis::segment_point(seg, site);
}

// What the block form rests on: the sensor rows of A are zero and its navigation block does
// not change with the IMU's attitude or rate on a static base.
TEST(LinearModel, SensorStatesConstantAndNavigationBlockTheSameEverywhere) {
  const analysis::SiteOptions site = site34();
  const StateMat A1 = model_matrix(point(Mat3::Identity(), Vec3::Zero(), site), false);
  const StateMat A2 = model_matrix(point(rotation_matrix(Vec3(1, 2, 3).normalized(), 0.7), Vec3(0.1, -0.2, 0.05), site), false);
  EXPECT_TRUE(A1.bottomRows<kNumSensorStates>().isZero(0.0));
  EXPECT_TRUE(A2.bottomRows<kNumSensorStates>().isZero(0.0));
  EXPECT_TRUE(test::MatrixNear(A1.topLeftCorner<9, 9>(), A2.topLeftCorner<9, 9>(), 1e-14));
  EXPECT_FALSE(test::MatrixNear(A1.topRightCorner<9, 21>(), A2.topRightCorner<9, 21>(), 1e-3));
  // Held vertical channel: δv_U and δh have no dynamics.
  const StateMat H = model_matrix(point(Mat3::Identity(), Vec3::Zero(), site), true);
  EXPECT_TRUE(H.row(filter::kVel + 2).isZero(0.0));
  EXPECT_TRUE(H.row(filter::kHeight).isZero(0.0));
}

TEST(LinearModel, DwellIsTheExactExponential) {
  const analysis::SiteOptions site = site34();
  const Mat3 C = rotation_matrix(Vec3::UnitX(), 0.5 * units::pi);
  const BlockTransition t = dwell_transition(C, 37.0, site, false);
  const StateMat Phi = filter::transition_matrix(model_matrix(point(C, Vec3::Zero(), site), false), 37.0);
  EXPECT_TRUE(test::MatrixNear(t.full(), Phi, 1e-15 * Phi.cwiseAbs().maxCoeff()));
  // Two halves make the whole.
  const BlockTransition h = dwell_transition(C, 18.5, site, false);
  const StateMat both = h.then(h).full();
  EXPECT_TRUE(test::MatrixNear(both, Phi, 1e-12 * Phi.cwiseAbs().maxCoeff()));
}

// The rotation's transition against an independent product of exact exponentials over 2 ms
// steps with A at each step's middle (second order in the step), and its own convergence.
TEST(LinearModel, RotationAgreesWithAFineProductOfExponentials) {
  const analysis::SiteOptions site = site34();
  const Mat3 C0 = rotation_matrix(Vec3::UnitY(), 0.5 * units::pi);
  const Vec3 u = Vec3::UnitZ();
  const rotation::TrapezoidProfile p = rotation::make_profile(-0.5 * units::pi, 10 * units::deg, 10 * units::deg);
  const double T = p.duration();
  const std::vector<BlockTransition> tr = rotation_transitions(C0, u, p, {0.0, 3.0, T}, site, {});
  ASSERT_EQ(tr.size(), 3u);
  EXPECT_TRUE(test::MatrixNear(tr[0].full(), StateMat::Identity(), 0.0));
  StateMat Phi = StateMat::Identity();
  const int n = static_cast<int>(std::round(T / 0.002));
  const double h = T / n;
  for (int k = 0; k < n; ++k) {
    const rotation::ProfileSample s = rotation::sample(p, (k + 0.5) * h);
    const Mat3 C = C0 * rotation_matrix(u, s.angle);
    Phi = filter::transition_matrix(model_matrix(point(C, s.rate * u, site), false), h) * Phi;
  }
  const NavSensorMat G = Phi.topRightCorner<9, 21>();
  EXPECT_TRUE(test::MatrixNear(tr[2].gamma, G, 1e-6 * G.cwiseAbs().maxCoeff()));
  EXPECT_TRUE(test::MatrixNear(tr[2].nav, Phi.topLeftCorner<9, 9>(), 1e-12 * Phi.cwiseAbs().maxCoeff()));
  LinearModelOptions fine;
  fine.max_piece_angle = 0.05;
  fine.gauss_points = 8;
  const BlockTransition f = rotation_transitions(C0, u, p, {T}, site, fine).back();
  EXPECT_TRUE(test::MatrixNear(f.gamma, tr[2].gamma, 1e-12 * G.cwiseAbs().maxCoeff()));
  // The intermediate time is on the way: the rest of the rotation from 3 s gives the whole.
  EXPECT_GT((tr[1].gamma - tr[2].gamma).norm(), 1e-3 * G.norm());
}

// A full E_g (all six misalignments) in the 30-state model: its upper triangle moved into
// K_a and φ(0). Against the physical model, the lower-triangular A plus the forcing −C·U·ω of
// the upper part, integrated by RK4 over a rotation about x and a dwell.
TEST(LinearModel, UpperTriangleOfTheGyroMatrixMovedExactly) {
  const analysis::SiteOptions site = site34();
  imu::ImuErrorModel m = imu::perfect_imu();
  m.gyro.E << 1e-6, 3e-5, -2e-5, 1.5e-5, 2e-6, 4e-5, -1e-5, 2.5e-5, -3e-6;
  m.accel.K << 5e-6, 2e-5, 1e-5, -2e-5, 5e-6, 3e-5, 1e-5, -1e-5, 5e-6;
  m.gyro.bias = Vec3(1, -2, 3) * 1e-8;
  const Mat3 C0 = Mat3::Identity();
  const InitialErrors ie = initial_errors(m, C0);
  EXPECT_EQ(ie.not_modelled, 0u);
  const Mat3 Eg = filter::gyro_error_matrix(ie.x0);
  EXPECT_TRUE(Eg.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));

  const Vec3 u = Vec3::UnitX();
  const rotation::TrapezoidProfile p = rotation::make_profile(0.5 * units::pi, 10 * units::deg, 10 * units::deg);
  const double T = p.duration(), D = 10.0;
  // Model: the transitions of the split state.
  const BlockTransition rot = rotation_transitions(C0, u, p, {T}, site, {}).back();
  const Mat3 C1 = C0 * rotation_matrix(u, 0.5 * units::pi);
  const BlockTransition all = rot.then(dwell_transition(C1, D, site, false));
  const NavVec model = all.nav * ie.x0.head<9>() + all.gamma * ie.x0.tail<21>();

  // Physical: lower part of E in the state, the upper part as an explicit forcing.
  StateVec x = StateVec::Zero();
  Mat3 L = m.gyro.E.triangularView<Eigen::Lower>();
  filter::set_sensor_matrices(L, m.accel.K, &x);
  x.segment<3>(filter::kGyroBias) = m.gyro.bias;
  const Mat3 U = m.gyro.E.triangularView<Eigen::StrictlyUpper>();
  auto rate = [&](double t, const StateVec& s) {
    Mat3 C = C1;
    Vec3 w = Vec3::Zero();
    if (t < T) {
      const rotation::ProfileSample ps = rotation::sample(p, t);
      C = C0 * rotation_matrix(u, ps.angle);
      w = ps.rate * u;
    }
    const filter::LinearizationPoint lp = point(C, w, site);
    StateVec d = model_matrix(lp, false) * s;
    d.segment<3>(filter::kAtt) -= C * (U * lp.w_ip_p);
    return d;
  };
  const double h = 0.005;
  const int n = static_cast<int>(std::round((T + D) / h));
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const StateVec k1 = rate(t, x), k2 = rate(t + h / 2, x + h / 2 * k1), k3 = rate(t + h / 2, x + h / 2 * k2),
                   k4 = rate(t + h, x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  // δv and δp agree (φ differs by the change of variable C·σ).
  const Vec3 dv = x.segment<3>(filter::kVel), dv_model = model.segment<3>(filter::kVel);
  ASSERT_GT(dv.norm(), 1e-5);
  EXPECT_TRUE(test::MatrixNear(dv_model, dv, 1e-6 * dv.norm()));
}

TEST(LinearModel, InitialErrorsNameWhatTheModelLeavesOut) {
  const imu::ImuErrorModel m = io::load_error_model("fan2021-table6");
  const InitialErrors ie = initial_errors(m, Mat3::Identity());
  EXPECT_TRUE(ie.not_modelled & imu::kAccelNonlinearity);
  EXPECT_TRUE(ie.not_modelled & imu::kGyroAngleRandomWalk);
  EXPECT_FALSE(ie.not_modelled & imu::kGyroMisalignment);
  EXPECT_TRUE(ie.modelled & imu::kGyroMisalignment);
  // 5" on all six off-diagonal terms is the lower-triangular matrix with 10" below the diagonal
  // and a rotation σ = (−5", 5", −5") of the gyro triad: φ'(0) = −σ (C_n_p0 = I).
  const Mat3 Eg = filter::gyro_error_matrix(ie.x0);
  EXPECT_NEAR(Eg(1, 0), 10.0 * units::arcsec, 1e-18);
  EXPECT_NEAR(Eg(2, 1), 10.0 * units::arcsec, 1e-18);
  EXPECT_NEAR(Eg(0, 0), 1.0 * units::ppm, 1e-18);
  EXPECT_TRUE(test::MatrixNear(ie.x0.head<3>(), Vec3(5.0, -5.0, 5.0) * units::arcsec, 1e-18));
  const Mat3 Ka = filter::accel_error_matrix(ie.x0);
  EXPECT_NEAR(Ka(1, 0), 10.0 * units::arcsec, 1e-18);  // K_a − S: 5" − (−5")
  EXPECT_NEAR(Ka(0, 1), 0.0, 1e-18);                   // 5" − 5"
}

// Shortened case of `rinskit run --init truth --noise off` (the library's pipeline::run_simulation,
// which the command runs) against the fast model, over 6 h, at the paper's timing and at 90 s
// dwells (near the Schuler resonance of fan48, where the errors are large).
struct RunCase {
  const char* scheme;
  double dwell;
};
class AgainstRun : public ::testing::TestWithParam<RunCase> {};

TEST_P(AgainstRun, MaximaWithinAFewPercent) {
  const RunCase rc = GetParam();
  io::RunConfig cfg;
  cfg.scheme = rc.scheme;
  cfg.errors = "fan2021-table6";
  cfg.noise = false;
  cfg.init = "truth";
  cfg.duration = 6.0 * units::hour;
  cfg.timing.dwell = rc.dwell;
  const io::ResolvedRun run = io::resolve_run(cfg);
  const pipeline::ErrorStatistics full = pipeline::run_simulation(run, {}).stats;
  analysis::SiteOptions site;
  site.latitude = cfg.base.position.lat;
  const Mat3 C_n_p0 = run.scheme.turntable.C_b_p0;  // level, heading North: n = b
  const NavigationErrors fast =
      propagate_navigation(run.scheme, site, initial_errors(run.errors, C_n_p0).x0, cfg.duration);
  EXPECT_NEAR(fast.max_abs_dv.x(), full.max_abs_dv.x(), 0.03 * full.max_abs_dv.x());
  EXPECT_NEAR(fast.max_abs_dv.y(), full.max_abs_dv.y(), 0.03 * full.max_abs_dv.y());
  EXPECT_NEAR(fast.max_horizontal, full.max_horizontal, 0.03 * full.max_horizontal);
  EXPECT_GT(full.max_horizontal, 50.0);  // well above what the model leaves out
}

INSTANTIATE_TEST_SUITE_P(Schemes, AgainstRun,
                         ::testing::Values(RunCase{"fan48", 10.0}, RunCase{"fan48", 90.0}, RunCase{"yuan16", 10.0}),
                         [](const ::testing::TestParamInfo<RunCase>& i) {
                           return std::string(i.param.scheme) + "_dwell" + std::to_string(static_cast<int>(i.param.dwell)) + "s";
                         });

TEST(LinearModel, PropagationRejectsSchemesThatDoNotClose) {
  rotation::Scheme s = io::load_scheme("fan48");
  s.steps.resize(3);
  EXPECT_THROW(propagate_navigation(s, site34(), StateVec::Zero(), 3600.0), std::invalid_argument);
  EXPECT_THROW(propagate_navigation(io::load_scheme("fan48"), site34(), StateVec::Zero(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::synthesis
