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
  // Many precise updates keep P symmetric and positive semi-definite to rounding: the six
  // measured states fall to 1e-19 of the rest, and no eigenvalue goes below −ε·‖P‖.
  for (int k = 0; k < 2000; ++k) kf.update(z * 0.0, idx, 6, Vec<6>::Constant(1e-16));
  EXPECT_EQ((kf.P() - kf.P().transpose()).cwiseAbs().maxCoeff(), 0.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(kf.P());
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-15 * es.eigenvalues().maxCoeff());
  EXPECT_GT(kf.P().diagonal().minCoeff(), 0.0);
}

// Another state's propagation on this filter (calibrate_batch's seeds): its own samples' terms
// contracted with its sensor part, the moments, give the same Φ·x as the filter's own time update
// of that state from the same samples, for every layout (the 40-state one's lever arms with an
// angular acceleration, nonlinearity and time offset included), to rounding.
TEST(CalibrationFilter, AnotherStatesMomentsGiveTheFiltersOwnPropagation) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z;
  for (const bool all : {false, true}) {
    LayoutOptions lo;
    lo.nonlinearity = lo.lever_arms = lo.time_offset = all;
    const StateLayout L(lo);
    const FilterSite site{0.6, 380.0, 9.795};
    const FilterNoise noise{5.8e-7, 4.9e-5};
    CalibrationFilter own(L, site, noise, 0.2), shared(L, site, noise, 0.2);
    LayoutVec x0(L.size());
    for (int i = 0; i < L.size(); ++i) x0(i) = 1e-4 * z(rng);
    const LayoutMat P0 = LayoutMat::Identity(L.size(), L.size()) * 1e-6;
    own.reset(x0, P0);
    shared.reset(LayoutVec::Zero(L.size()), P0);
    LayoutVec x = x0;
    CalibrationFilter::StateMoments m;
    for (int window = 0; window < 3; ++window) {
      for (int k = 1; k <= 20; ++k) {  // a turning IMU: 20 samples of 10 ms
        const Mat3 C = a2m(Vec3(0.1 * z(rng), 0.1 * z(rng), 3 * z(rng)));
        const Vec3 dth = 0.01 * Vec3(0.3 * z(rng), 0.2 * z(rng), 0.5 * z(rng));
        const Vec3 dv = 0.01 * Vec3(z(rng), z(rng), 9.8 + z(rng));
        const Vec3 alpha(z(rng), z(rng), z(rng));
        const double tau = (20 - k + 0.5) * 0.01;
        own.add_sample(C, dth, dv, alpha, 0.01, tau);
        shared.add_sample(C, dth, dv, alpha, 0.01, tau);  // the filter the state shares (any samples)
        shared.add_sample_of(C, dth, dv, alpha, 0.01, tau, x, &m);
      }
      own.predict();
      shared.predict();
      shared.propagate(&x, &m);
      const double scale = own.x().head(L.num_nav()).cwiseAbs().maxCoeff();
      for (int i = 0; i < L.size(); ++i)
        EXPECT_NEAR(x(i), own.x()(i), 1e-12 * scale) << L.name(i) << ", window " << window;
      EXPECT_EQ(m.s0, Vec<6>::Zero());  // cleared for the next window
    }
  }
  // The exact propagation keeps no window transition to share.
  const StateLayout L{LayoutOptions{}};
  CalibrationFilter exact(L, FilterSite{0.6, 380.0, 9.795}, FilterNoise{5.8e-7, 4.9e-5}, 0.2, Propagation::kExact);
  LayoutVec x = LayoutVec::Zero(L.size());
  CalibrationFilter::StateMoments m;
  EXPECT_THROW(exact.propagate(&x, &m), std::logic_error);
  EXPECT_THROW(exact.update_other(Vec<6>::Zero(), &x), std::logic_error);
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
// built from filter::system_matrix) predicts, term by term. The error is the difference from
// a twin navigation of the perfect IMU's record, which takes the strapdown's own (tiny)
// errors out; the free vertical channel grows as e^(t/570 s) and amplifies second-order
// effects, so the terms are small enough for them to stay below the tolerance (the time
// offset's column, taken at the measured f, is second-order wrong in τ·ω: 1 µs keeps that
// below 1e-3 of its vertical effect over the hour).
struct Term {
  const char* state;
  double value;
};

TEST(CalibrationFilter, ModelPropagationPredictsEachInjectedErrorOverAnHour) {
  LayoutOptions lo;
  lo.nonlinearity = lo.lever_arms = lo.time_offset = true;
  const filter::StateLayout L(lo);
  const Term terms[] = {
      {"eps_x", 0.001 * units::deg_per_h}, {"eps_z", 0.001 * units::deg_per_h}, {"nabla_y", 1.0 * units::ug},
      {"dSgx", 1 * units::ppm},            {"dMgzy", 0.1 * units::arcsec},     {"dSay", 1 * units::ppm},
      {"dMaxz", 0.1 * units::arcsec},      {"dMazy", 0.1 * units::arcsec},     {"Ka2_z", 1 * units::ug_per_g2},
      {"rx_y", 0.001},                     {"ry_z", 0.001},                    {"tGA", 1e-6},
  };
  const double hours = 1.0;
  for (const Term& term : terms) {
    SCOPED_TRACE(term.state);
    LayoutVec x = LayoutVec::Zero(L.size());
    const int si = L.index(term.state);
    ASSERT_GE(si, 0);
    x(si) = term.value;
    imu::ImuErrorModel err = imu::perfect_imu();
    apply_correction(L, x, &err);  // from zero, the correction is the error itself
    // A static start: α is taken from the rates of the samples before (none before t = 0).
    const test::SimRecord rec("fan48", err, hours, false, 1, 20.0);
    imu::ImuSimulator sim(rec.scenario, err, rec.sim), perfect(rec.scenario, imu::perfect_imu(), rec.sim);
    nav::NavState init;
    init.q_n_p = m2q(rec.scenario.at(0.0).C_n_p);
    init.pos = rec.base.position;
    nav::StrapdownOptions so;
    so.vertical = nav::VerticalChannel::kFree;
    so.earth_refresh_angle = so.earth_refresh_height = 0.0;  // gravity at the computed height, always
    nav::Strapdown sd(init, rec.sim.dt, so), twin(init, rec.sim.dt, so);
    const double g = earth::normal_gravity(init.pos.lat, init.pos.h);
    CalibrationFilter kf(L, FilterSite{init.pos.lat, init.pos.h, g}, FilterNoise{}, 1.0);
    kf.reset(x, LayoutMat::Zero(L.size(), L.size()));
    imu::Compensator rates(imu::perfect_imu(), rec.sim.dt);  // ω and α of the raw record
    Vec3 pending = Vec3::Zero();
    Vec3 worst_v = Vec3::Zero(), max_v = Vec3::Zero();
    double worst_phi = 0.0, max_phi = 0.0;
    const int window = 100;
    for (std::int64_t k = 1; k <= rec.samples; ++k) {
      imu::ImuSample s, s0;
      sim.next(&s);
      perfect.next(&s0);
      twin.push(s0);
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
      const Vec3 dv_sim = sd.state().v_n - twin.state().v_n;
      const Vec3 phi_sim = nav::misalignment(q2m(sd.state().q_n_p), q2m(twin.state().q_n_p));
      const Vec3 dv_model = kf.x().segment<3>(L.vel()), phi_model = kf.x().segment<3>(L.att());
      worst_v = worst_v.cwiseMax((dv_sim - dv_model).cwiseAbs());
      max_v = max_v.cwiseMax(dv_sim.cwiseAbs());
      worst_phi = std::max(worst_phi, (phi_sim - phi_model).norm());
      max_phi = std::max(max_phi, phi_sim.norm());
    }
    const double max_h = max_v.head<2>().maxCoeff();
    EXPECT_GT(max_h, 1e-6);  // the term made an error worth predicting [m/s]
    EXPECT_LE(worst_v.head<2>().maxCoeff(), 1e-3 * max_h) << "horizontal velocity, max " << max_h << " m/s";
    EXPECT_LE(worst_v(2), 1e-2 * max_v(2) + 1e-3 * max_h) << "vertical velocity, max " << max_v(2) << " m/s";
    EXPECT_LE(worst_phi, 1e-3 * max_phi) << "attitude, max " << max_phi << " rad";
  }
}

}  // namespace
}  // namespace rinskit::calib
