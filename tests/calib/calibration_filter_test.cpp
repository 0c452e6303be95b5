#include "rinskit/calib/calibration_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "calib/calib_test_support.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::calib {
namespace {
using filter::LayoutOptions;

TEST(CalibrationFilter, FastPropagationGivesTheExactEstimates) {
  // One pass over a short fan48 record (5 steps) with the fast moments and with exp(A·h) and
  // Van Loan at every sample: the same estimates and 1σ to 1e-6 of the 1σ.
  imu::ImuErrorModel err = io::load_error_model("fan2021-table7");
  err.accel.nonlinearity = Vec3(10, 20, 30) * units::ug_per_g2;
  err.accel.time_offset = 0.002;
  const test::SimRecord rec("fan48", err, (20.0 + 5 * 19.0) / 3600.0, true, 3, 20.0, 0.05);
  CalibrationOptions o = rec.options();
  o.states.nonlinearity = o.states.time_offset = true;
  o.max_passes = 1;
  o.min_static = 15.0;
  o.coarse_time = 10.0;
  o.measurement_interval = 1.0;
  const CalibrationResult fast = calibrate(rec.opener(), rec.info(), o);
  o.propagation = Propagation::kExact;
  const CalibrationResult exact = calibrate(rec.opener(), rec.info(), o);
  ASSERT_EQ(fast.layout.size(), exact.layout.size());
  for (int i = 0; i < fast.layout.size(); ++i) {
    EXPECT_NEAR(fast.sigma(i), exact.sigma(i), 1e-6 * exact.sigma(i)) << fast.layout.name(i);
    EXPECT_NEAR(fast.estimate(i), exact.estimate(i), 1e-6 * exact.sigma(i)) << fast.layout.name(i);
  }
}

TEST(CalibrationFilter, JosephUpdateEqualsTheOptimalFormAndStaysPositive) {
  const filter::StateLayout L = filter::StateLayout::paper();
  CalibrationFilter kf(L, FilterSite{0.6, 0.0, 9.8}, FilterNoise{1e-6, 1e-5}, 1.0);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd;
  LayoutMat M(L.size(), L.size());
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j) M(i, j) = nd(rng);
  const LayoutMat P0 = M * M.transpose() + LayoutMat::Identity(L.size(), L.size());
  kf.reset(LayoutVec::Zero(L.size()), P0);
  Vec<6> z = Vec<6>::Zero(), r = Vec<6>::Constant(0.01);
  z.head<3>() << 0.1, -0.2, 0.3;
  const std::array<int, 6> idx{3, 4, 5, 6, 7, 8};
  const UpdateStats st = kf.update(z, idx, 3, r);
  // P − K·S·Kᵀ with K = P·Hᵀ·S⁻¹.
  Eigen::MatrixXd PHt = P0.middleCols(3, 3);
  Eigen::MatrixXd S = P0.block(3, 3, 3, 3) + 0.01 * Eigen::MatrixXd::Identity(3, 3);
  Eigen::MatrixXd K = PHt * S.inverse();
  Eigen::MatrixXd P1 = P0 - K * S * K.transpose();
  EXPECT_LT((kf.P() - P1).cwiseAbs().maxCoeff(), 1e-10 * P0.cwiseAbs().maxCoeff());
  EXPECT_LT((kf.x() - K * z.head<3>()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(st.nis, z.head<3>().dot(S.inverse() * z.head<3>()), 1e-12);
  // Many precise updates keep P symmetric and positive definite.
  for (int k = 0; k < 2000; ++k) kf.update(z * 0.0, idx, 6, Vec<6>::Constant(1e-16));
  EXPECT_EQ((kf.P() - kf.P().transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(kf.P());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(CalibrationFilter, RejectsBadInput) {
  const filter::StateLayout L = filter::StateLayout::paper();
  EXPECT_THROW(CalibrationFilter(L, FilterSite{0.6, 0.0, 9.8}, FilterNoise{}, 0.0), std::invalid_argument);
  EXPECT_THROW(CalibrationFilter(L, FilterSite{0.6, 0.0, -1.0}, FilterNoise{}, 1.0), std::invalid_argument);
  EXPECT_THROW(CalibrationFilter(filter::StateLayout::alignment(), FilterSite{1.58, 0.0, 9.8}, FilterNoise{}, 1.0),
               std::invalid_argument);
  CalibrationFilter kf(L, FilterSite{0.6, 0.0, 9.8}, FilterNoise{}, 1.0);
  EXPECT_THROW(kf.reset(LayoutVec::Zero(12), LayoutMat::Identity(12, 12)), std::invalid_argument);
  LayoutMat bad = LayoutMat::Identity(30, 30);
  bad(0, 0) = std::nan("");
  EXPECT_THROW(kf.reset(LayoutVec::Zero(30), bad), std::invalid_argument);
  kf.reset(LayoutVec::Zero(30), LayoutMat::Identity(30, 30));
  Vec<6> z = Vec<6>::Zero();
  z(0) = std::nan("");
  EXPECT_THROW(kf.update(z, {3, 4, 5, 0, 0, 0}, 3, Vec<6>::Constant(1e-4)), FilterError);
}

// The ground under the filter: each error term alone, injected into the simulator, makes a
// navigation error over an hour that the error model's own propagation (the filter's Φ,
// built from filter::system_matrix) predicts, term by term.
struct Term {
  const char* state;
  double value;
};

TEST(CalibrationFilter, ModelPropagationPredictsEachInjectedErrorOverAnHour) {
  LayoutOptions lo;
  lo.nonlinearity = lo.lever_arms = lo.time_offset = true;
  const filter::StateLayout L(lo);
  const Term terms[] = {
      {"eps_x", 0.01 * units::deg_per_h}, {"eps_z", 0.01 * units::deg_per_h}, {"nabla_y", 1.0 * units::ug},
      {"dSgx", 10 * units::ppm},          {"dMgzy", 10 * units::arcsec},      {"dSay", 1 * units::ppm},
      {"dMaxz", 1 * units::arcsec},       {"Ka2_z", 10 * units::ug_per_g2},   {"rx_y", 0.01},
      {"tGA", 0.001},
  };
  const double hours = 1.0;
  for (const Term& term : terms) {
    SCOPED_TRACE(term.state);
    // The sensor's error: the one term.
    LayoutVec x = LayoutVec::Zero(L.size());
    const int si = L.index(term.state);
    ASSERT_GE(si, 0);
    x(si) = term.value;
    imu::ImuErrorModel err = imu::perfect_imu();
    apply_correction(L, x, &err);  // from zero, the correction is the error itself
    const test::SimRecord rec("fan48", err, hours, false, 1, 0.0);
    imu::ImuSimulator sim(rec.scenario, err, rec.sim);
    const imu::TruthState t0 = rec.scenario.at(0.0);
    nav::NavState init;
    init.q_n_p = m2q(t0.C_n_p);
    init.pos = rec.base.position;
    nav::StrapdownOptions so;
    so.vertical = nav::VerticalChannel::kFree;
    nav::Strapdown sd(init, rec.sim.dt, so);
    const double g = earth::normal_gravity(init.pos.lat, init.pos.h);
    CalibrationFilter kf(L, FilterSite{init.pos.lat, init.pos.h, g}, FilterNoise{}, 1.0);
    kf.reset(x, LayoutMat::Zero(L.size(), L.size()));
    imu::Compensator rates(imu::perfect_imu(), rec.sim.dt);  // ω and α of the raw record
    Vec3 pending = Vec3::Zero();
    double worst_v = 0.0, max_v = 0.0, worst_phi = 0.0, max_phi = 0.0;
    const int window = 100;
    for (std::int64_t k = 1; k <= rec.samples; ++k) {
      imu::ImuSample s;
      sim.next(&s);
      Vec3 th = s.dtheta, dv = s.dv;
      rates.apply(&th, &dv);
      const Mat3 C = q2m(sd.state().q_n_p) * (Mat3::Identity() + skew(pending + 0.5 * s.dtheta));
      const int j = static_cast<int>((k - 1) % window) + 1;
      kf.add_sample(C, s.dtheta, s.dv, rates.angular_acceleration(), rec.sim.dt, (window - j + 0.5) * rec.sim.dt);
      pending += s.dtheta;
      if (sd.push(s)) pending.setZero();
      if (j < window) continue;
      kf.predict();
      if (k % 6000 != 0) continue;  // compare every minute
      const imu::TruthState tr = sim.truth();
      const Vec3 dv_sim = sd.state().v_n - tr.v_n;
      const Vec3 phi_sim = nav::misalignment(q2m(sd.state().q_n_p), tr.C_n_p);
      const Vec3 dv_model = kf.x().segment<3>(L.vel()), phi_model = kf.x().segment<3>(L.att());
      worst_v = std::max(worst_v, (dv_sim - dv_model).head<2>().norm());
      max_v = std::max(max_v, dv_sim.head<2>().norm());
      worst_phi = std::max(worst_phi, (phi_sim - phi_model).norm());
      max_phi = std::max(max_phi, phi_sim.norm());
    }
    EXPECT_GT(max_v, 1e-6);  // the term made an error worth predicting
    EXPECT_LE(worst_v, 2e-3 * max_v + 1e-7) << "horizontal velocity, max " << max_v << " m/s";
    EXPECT_LE(worst_phi, 2e-3 * max_phi + 1e-9) << "attitude, max " << max_phi << " rad";
  }
}

}  // namespace
}  // namespace rinskit::calib
