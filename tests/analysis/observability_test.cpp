#include "rinskit/analysis/observability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::analysis {
namespace {

using filter::kNumStates;
using filter::state_index;
using filter::StateVec;

const std::string kZOnly = std::string(RINSKIT_SOURCE_DIR) + "/tests/data/observability/z_only.toml";

Mat3 attitude(const std::string& axes) {
  Mat3 C;
  EXPECT_TRUE(rotation::attitude_from_axes(axes, &C)) << axes;
  return C;
}

SomResult som(const std::string& scheme, const SiteOptions& site, const SomOptions& opt = {}) {
  return analyze_som(scheme_segments(io::load_scheme(scheme), site, opt.rotation_step), site, opt);
}

// NOTES.md: the conditions that reproduce Table 5 (Changsha, g ≈ 9.79, IMU x North, 49 dwells).
SiteOptions table5_site() {
  SiteOptions site;
  site.latitude = 28.2 * units::deg;
  site.gravity = 9.79;
  site.C_n_p0 = attitude("N,E,D");
  site.sequences = 48;
  return site;
}

TEST(SchemeSegments, OnePositionPerDwellPlusTheStart) {
  SiteOptions site;
  const std::vector<Segment> segs = scheme_segments(io::load_scheme("fan48"), site);
  ASSERT_EQ(segs.size(), 49u);
  EXPECT_EQ(segs.front().sequence, 0);
  EXPECT_EQ(segs.back().sequence, 48);
  // fan48 closes on itself: the last position is the start attitude again.
  EXPECT_MAT_NEAR(segs.back().C_n_p, segs.front().C_n_p, 1e-12);
  // At rest the gyros see Earth rate only.
  EXPECT_MAT_NEAR(segs[5].C_n_p * segs[5].w_ip_p, earth::w_ie_n(site.latitude), 1e-18);
}

TEST(SchemeSegments, StartAttitudeRebasesTheImuFrameMotion) {
  SiteOptions site;
  const rotation::Scheme s = io::load_scheme("cal18");
  const std::vector<Segment> own = scheme_segments(s, site);
  site.C_n_p0 = attitude("N,E,D");
  const std::vector<Segment> ned = scheme_segments(s, site);
  ASSERT_EQ(own.size(), ned.size());
  EXPECT_MAT_NEAR(ned.front().C_n_p, attitude("N,E,D"), 0.0);
  // The same IMU-frame motion: C_p0_p(k) is identical from either start.
  for (size_t k = 0; k < own.size(); ++k)
    EXPECT_MAT_NEAR((own.front().C_n_p.transpose() * own[k].C_n_p).eval(),
                    (ned.front().C_n_p.transpose() * ned[k].C_n_p).eval(), 1e-12);
}

TEST(SchemeSegments, RunsOnToMoreSequencesAndSamplesRotations) {
  SiteOptions site;
  site.sequences = 48;
  const rotation::Scheme s = io::load_scheme("cal18");
  EXPECT_EQ(scheme_segments(s, site).size(), 49u);
  site.sequences = 0;
  const std::vector<Segment> segs = scheme_segments(s, site, 0.5);
  // Each 90° rotation at 10°/s with 10°/s² ramps lasts 10 s: 20 samples of 0.5 s.
  int rotating = 0;
  for (const Segment& g : segs) rotating += g.rotating;
  EXPECT_EQ(rotating, 18 * 20);
  EXPECT_GT(segs[1].w_ip_p.norm(), 1e-3);  // turntable rate, far above Earth rate
}

TEST(SchemeSegments, RejectsBadInput) {
  SiteOptions site;
  EXPECT_THROW(scheme_segments(io::load_scheme("none"), site), std::invalid_argument);
  site.latitude = 91.0 * units::deg;
  EXPECT_THROW(scheme_segments(io::load_scheme("fan48"), site), std::invalid_argument);
}

TEST(Som, SingleStaticPosition) {
  // One position: both measurements give 12 (Table 4, position 0), velocity alone 9.
  SiteOptions site;
  site.sequences = 0;
  std::vector<Segment> one = scheme_segments(io::load_scheme("fan48"), site);
  one.resize(1);
  SomOptions opt;
  EXPECT_EQ(analyze_som(one, site, opt).rank, std::vector<int>{12});
  opt.measure = filter::Measurement::kVelocity;
  EXPECT_EQ(analyze_som(one, site, opt).rank, std::vector<int>{9});
  const SomResult r = analyze_som(one, site, SomOptions{});
  EXPECT_EQ(r.unobservable.size(), 18u);
  EXPECT_EQ(r.rows, 6 * kNumStates);
}

TEST(Som, Table4Fan48ColumnExactly) {
  const SomResult r = som("fan48", SiteOptions{});
  ASSERT_EQ(r.rank.size(), 49u);
  const std::vector<int> head(r.rank.begin(), r.rank.begin() + 6);
  EXPECT_EQ(head, (std::vector<int>{12, 17, 23, 29, 30, 30}));
  for (size_t k = 4; k < r.rank.size(); ++k) EXPECT_EQ(r.rank[k], 30) << "position " << k;
  EXPECT_TRUE(r.unobservable.empty());
}

TEST(Som, Table4Cal18ColumnUnderTheNewAttitudeRule) {
  const SomResult r = som("cal18", SiteOptions{});
  ASSERT_EQ(r.rank.size(), 19u);
  const std::vector<int> per_sequence(r.rank.begin(), r.rank.begin() + 10);
  EXPECT_EQ(per_sequence, (std::vector<int>{12, 18, 23, 23, 23, 23, 23, 29, 30, 30}));
  // Sequences 4-6 return to attitudes already visited.
  EXPECT_FALSE(r.new_attitude[4]);
  EXPECT_FALSE(r.new_attitude[6]);
  EXPECT_TRUE(r.new_attitude[7]);
  const std::vector<int> paper(r.rank_new_attitudes.begin(), r.rank_new_attitudes.begin() + 7);
  EXPECT_EQ(paper, (std::vector<int>{12, 18, 23, 23, 29, 30, 30}));
}

TEST(Som, VelocityAloneNeverReachesFullRank) {
  SomOptions opt;
  opt.measure = filter::Measurement::kVelocity;
  const SomResult r = som("fan48", SiteOptions{}, opt);
  EXPECT_EQ(r.rank.front(), 9);
  EXPECT_LT(r.rank.back(), kNumStates);
}

TEST(Som, RanksDoNotDependOnEnuVersusNedLatitudeOrGravity) {
  // The paper's start (n, b, p coincident) read in ENU is E,N,U; read in NED it is N,E,D.
  // (yuan16 is not invariant: see HeadingMattersForYuan16.)
  for (const char* scheme : {"fan48", "cal18"}) {
    SiteOptions enu;
    enu.C_n_p0 = attitude("E,N,U");
    const std::vector<int> ref = som(scheme, enu).rank;
    SiteOptions ned;
    ned.C_n_p0 = attitude("N,E,D");
    EXPECT_EQ(som(scheme, ned).rank, ref) << scheme;
    ned.latitude = -60.0 * units::deg;
    ned.gravity = 9.81;
    EXPECT_EQ(som(scheme, ned).rank, ref) << scheme;
  }
}

TEST(Som, HeadingMattersForYuan16) {
  // yuan16 turns about IMU x and z only; with x East (E,N,U) x never sees Earth rate while
  // horizontal, with x North (N,E,D) it does, and one more direction becomes observable.
  SiteOptions enu, ned;
  ned.C_n_p0 = attitude("N,E,D");
  EXPECT_EQ(som("yuan16", enu).rank.back(), 21);
  EXPECT_EQ(som("yuan16", ned).rank.back(), 22);
}

TEST(Som, RankWindowIsWide) {
  // The counted singular values stay above 2.7e-10·σ_1 and the others are round-off (below
  // 1e-15·σ_1), so any relative tolerance in 1e-14..1e-10 gives the same ranks.
  const SomResult r = som("cal18", SiteOptions{});
  EXPECT_GT(r.window_low, 2e-10);
  EXPECT_LT(r.window_high, 1e-15);
  ASSERT_GE(r.spectrum.size(), 4u);
  const StateVec& sv = r.spectrum[3];  // rank 23
  EXPECT_GT(sv(22) / sv(23), 1e6);
  for (double tol : {1e-14, 1e-10}) {
    SomOptions opt;
    opt.rank_rel_tol = tol;
    EXPECT_EQ(som("cal18", SiteOptions{}, opt).rank, r.rank) << tol;
    EXPECT_EQ(som("fan48", SiteOptions{}, opt).rank, som("fan48", SiteOptions{}).rank) << tol;
  }
}

// Table 5, 48-sequence column: the 10th to 30th singular values, in eq. (13) order as printed.
constexpr double kTable5Fan48[21] = {40.33, 39.16, 39.16, 39.16, 39.16, 9.89,   8.11,   8.05,   8.05,  7.00, 7.00,
                                     7.00,  7.00,  7.00,  0.0044, 0.0036, 0.0029, 0.0029, 0.0022, 0.0018, 0.0018};
// The acceptance bound: 2%. The printed values have two or three significant figures.
constexpr double kTable5RelTol = 0.02;

TEST(Som, Table5Fan48ColumnWithinTwoPercent) {
  const SomResult r = som("fan48", table5_site());
  ASSERT_EQ(r.rank.size(), 49u);
  for (int k = 0; k < 21; ++k)
    EXPECT_NEAR(r.singular_values(9 + k), kTable5Fan48[k], kTable5RelTol * kTable5Fan48[k]) << "k = " << 10 + k;
  // Largest first.
  for (int k = 1; k < kNumStates; ++k) EXPECT_GE(r.singular_values(k - 1), r.singular_values(k));
  // √98 and √49: the unit columns of δv_U (measured directly and through δḣ) and of δv_E, δv_N,
  // δL, δλ, δh, one per dwell.
  EXPECT_NEAR(r.singular_values(14), std::sqrt(98.0), 1e-3);
  for (int k = 18; k < 23; ++k) EXPECT_NEAR(r.singular_values(k), 7.0, 1e-3);
}

TEST(Som, Table5Cal18ColumnAsCloseAsTheScheme) {
  // cal18 run on to 48 sequences (49 dwells). docs/observability.md lists the differences:
  // the ends of the spectrum and the √98/√49 structure agree, the middle does not quite.
  // cal18 starts from its own attitude (x Up, y East, z North), which fits best of all 24.
  SiteOptions site = table5_site();
  site.C_n_p0.reset();
  const SomResult r = som("cal18", site);
  EXPECT_NEAR(r.singular_values(9), 40.37, kTable5RelTol * 40.37);
  EXPECT_NEAR(r.singular_values(13), 27.60, kTable5RelTol * 27.60);
  EXPECT_NEAR(r.singular_values(14), std::sqrt(98.0), 1e-3);
  EXPECT_NEAR(r.singular_values(23), 0.0035, kTable5RelTol * 0.0035);
  EXPECT_NEAR(r.singular_values(29), 0.0009, 0.05 * 0.0009);  // printed to one figure
  EXPECT_EQ(r.rank.back(), kNumStates);
}

TEST(Som, NeverRotatingAboutXOrYLosesExactlyTheExpectedDirections) {
  SiteOptions site;
  const SomResult r = som(kZOnly, site);
  ASSERT_EQ(r.rank.back(), 20);
  ASSERT_EQ(r.unobservable.size(), 10u);
  const double g = site_gravity(site);
  const double w_up = earth::kOmegaIe * std::sin(site.latitude);
  // Expected: K_a's x and y columns (never any specific force), ∇_r + g·K_a(r, z) (always
  // together), and ε_z + Ω·sinL·dSgz (z always sees the same Earth rate).
  std::vector<StateVec> expected;
  for (const char* name : {"dSax", "dMayx", "dMazx", "dMaxy", "dSay", "dMazy"}) {
    StateVec v = StateVec::Zero();
    v(state_index(name)) = 1.0;
    expected.push_back(v);
  }
  for (int r_axis = 0; r_axis < 3; ++r_axis) {
    StateVec v = StateVec::Zero();
    v(filter::kAccelBias + r_axis) = -g;
    v(filter::accel_matrix_index(r_axis, 2)) = 1.0;
    expected.push_back(v.normalized());
  }
  StateVec v = StateVec::Zero();
  v(state_index("eps_z")) = -w_up;
  v(state_index("dSgz")) = 1.0;
  expected.push_back(v.normalized());
  // Each lies in the nullspace: ‖SOM·v‖ is below the rank threshold.
  for (const StateVec& e : expected) EXPECT_LT((r.r_factor * e).norm(), r.tolerance);
  // And they span it: projecting the reported basis onto them leaves nothing.
  Eigen::Matrix<double, kNumStates, 10> E;
  for (int i = 0; i < 10; ++i) E.col(i) = expected[static_cast<size_t>(i)];
  const Eigen::Matrix<double, kNumStates, 10> Q = E.householderQr().householderQ() * Eigen::Matrix<double, kNumStates, 10>::Identity();
  for (const UnobservableDirection& d : r.unobservable) EXPECT_LT((d.vector - Q * (Q.transpose() * d.vector)).norm(), 1e-6);
  // The rotations themselves make dSgz observable (the turntable rate is about z).
  SomOptions opt;
  opt.rotation_step = 0.5;
  EXPECT_EQ(som(kZOnly, site, opt).rank.back(), 21);
}

TEST(Som, RotationSegmentsNeverLowerTheRank) {
  SomOptions opt;
  opt.rotation_step = 1.0;
  const SomResult with = som("cal18", SiteOptions{}, opt);
  const SomResult without = som("cal18", SiteOptions{});
  ASSERT_EQ(with.rank.size(), without.rank.size());
  for (size_t k = 0; k < with.rank.size(); ++k) EXPECT_GE(with.rank[k], without.rank[k]);
}

TEST(Covariance, ObservableStatesShrinkUnobservableOnesDoNot) {
  SiteOptions site;
  CovarianceOptions opt;
  opt.rotation_step = 0.5;
  const CovarianceResult r = analyze_covariance(scheme_segments(io::load_scheme(kZOnly), site, 0.5), site, opt);
  // 4 dwells of 10 s after a 10 s start, 4 rotations of 10 s.
  EXPECT_NEAR(r.duration, 90.0, 1e-9);
  EXPECT_EQ(r.times.size(), 91u);
  // K_a's x and y columns are never excited: their σ cannot change (process noise is zero there).
  for (const char* name : {"dSax", "dMayx", "dMazx", "dMaxy", "dSay", "dMazy"})
    EXPECT_NEAR(r.sigma_ratio(state_index(name)), 1.0, 1e-9) << name;
  // Velocity and attitude (levels) are pinned by the measurements.
  EXPECT_LT(r.sigma_ratio(state_index("dv_E")), 0.2);
  EXPECT_LT(r.sigma_ratio(state_index("phi_E")), 0.5);
  for (int i = 0; i < kNumStates; ++i) {
    EXPECT_LE(r.sigma_ratio(i), 1.0 + 1e-9) << filter::kStateNames[i];
    EXPECT_GE(r.settle_time(i), 0.0);
    EXPECT_LE(r.settle_time(i), r.duration);
  }
}

TEST(Covariance, Fan48BeatsCal18OverTheSameSequences) {
  // The designer's comparison: both schemes run to 48 sequences with the same dwell.
  SiteOptions site;
  site.sequences = 48;
  CovarianceOptions opt;
  opt.rotation_step = 1.0;  // coarse but fast; the comparison does not depend on it
  const CovarianceResult f = analyze_covariance(scheme_segments(io::load_scheme("fan48"), site, 1.0), site, opt);
  const CovarianceResult c = analyze_covariance(scheme_segments(io::load_scheme("cal18"), site, 1.0), site, opt);
  EXPECT_NEAR(f.duration, c.duration, 1e-6);
  // Every sensor parameter ends at or below 30% of its initial σ with either scheme...
  for (int i = filter::kGyroBias; i < kNumStates; ++i) {
    EXPECT_LT(f.sigma_ratio(i), 0.3) << filter::kStateNames[i];
    EXPECT_LT(c.sigma_ratio(i), 0.3) << filter::kStateNames[i];
  }
  // ...and fan48's geometric mean reduction over the 21 sensor parameters is larger.
  double lf = 0.0, lc = 0.0;
  for (int i = filter::kGyroBias; i < kNumStates; ++i) {
    lf += std::log(f.sigma_ratio(i));
    lc += std::log(c.sigma_ratio(i));
  }
  EXPECT_LT(lf, lc);
}

TEST(Covariance, SettleTimeFollowsItsDefinition) {
  SiteOptions site;
  CovarianceOptions opt;
  opt.rotation_step = 0.0;
  const CovarianceResult r = analyze_covariance(scheme_segments(io::load_scheme("cal18"), site), site, opt);
  for (int i = 0; i < kNumStates; ++i) {
    const double limit = (1.0 + opt.settle_band) * r.sigma_final(i);
    for (size_t k = 0; k < r.times.size(); ++k)
      if (r.times[k] >= r.settle_time(i)) {
        EXPECT_LE(r.sigma[k](i), limit) << filter::kStateNames[i];
      }
  }
}

TEST(Covariance, FirstUpdateMatchesTheInformationForm) {
  // One dwell of one update interval: P⁻ = Φ·P0·Φᵀ + Q_d, then P⁺ = (P⁻⁻¹ + Hᵀ·R⁻¹·H)⁻¹.
  SiteOptions site;
  std::vector<Segment> segs = scheme_segments(io::load_scheme("cal18"), site);
  segs.resize(1);
  segs[0].dt = 1.0;
  CovarianceOptions opt;
  opt.rotation_step = 0.0;
  const CovarianceResult r = analyze_covariance(segs, site, opt);
  ASSERT_EQ(r.times.size(), 2u);
  const StateVec s0 = default_initial_sigma(site.latitude);
  const filter::StateMat A = filter::system_matrix(segment_point(segs[0], site));
  const filter::StateMat Phi = filter::transition_matrix(A, 1.0);
  const filter::StateMat Qd =
      filter::discrete_process_noise(A, filter::process_noise_density(segs[0].C_n_p, opt.noise), 1.0);
  const filter::StateMat Pm = Phi * filter::StateMat(s0.array().square().matrix().asDiagonal()) * Phi.transpose() + Qd;
  const filter::MeasurementMat H = filter::measurement_matrix(filter::Measurement::kBoth);
  Vec6 rinv;
  const double rm = earth::meridian_radius(site.latitude), rn = earth::prime_vertical_radius(site.latitude);
  rinv << 1e4, 1e4, 1e4, std::pow(rm / 0.1, 2), std::pow(rn * std::cos(site.latitude) / 0.1, 2), 100.0;
  const filter::StateMat info = Pm.inverse() + H.transpose() * rinv.asDiagonal() * H;
  const StateVec expected = info.inverse().diagonal().cwiseSqrt();
  for (int i = 0; i < kNumStates; ++i)
    EXPECT_NEAR(r.sigma_final(i), expected(i), 1e-6 * expected(i)) << filter::kStateNames[i];
}

TEST(Covariance, RejectsBadOptions) {
  SiteOptions site;
  CovarianceOptions opt;
  opt.update_interval = 0.0;
  EXPECT_THROW(analyze_covariance(scheme_segments(io::load_scheme("cal18"), site), site, opt), std::invalid_argument);
  opt = CovarianceOptions{};
  StateVec s = default_initial_sigma(site.latitude);
  s(3) = 0.0;
  opt.sigma0 = s;
  EXPECT_THROW(analyze_covariance(scheme_segments(io::load_scheme("cal18"), site), site, opt), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::analysis
