#include "rinskit/synthesis/evaluator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::synthesis {
namespace {

DesignSpec paper_spec(const rotation::Scheme& on) {
  DesignSpec d;
  d.turntable = on.turntable;
  d.site.latitude = 34.0 * units::deg;
  d.errors = io::load_error_model("fan2021-table6");
  d.nav_duration = 6.0 * units::hour;
  d.calibration_sequences = 12;
  return d;
}

const rotation::Scheme& fan48() {
  static const rotation::Scheme s = io::load_scheme("fan48");
  return s;
}
const SchemeEvaluator& fan48_evaluator() {
  static const SchemeEvaluator ev(paper_spec(fan48()));
  return ev;
}

TEST(Moves, TextRoundTrip) {
  const std::vector<Move> m = parse_moves("I+90 O-90  O+180 I-180");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[2], (Move{1, 2}));
  std::string s;
  for (const Move& x : m) s += to_string(x) + " ";
  EXPECT_EQ(s, "I+90 O-90 O+180 I-180 ");
  EXPECT_THROW(parse_moves("I+45"), std::invalid_argument);
  EXPECT_THROW(parse_moves("X+90"), std::invalid_argument);
}

TEST(Evaluator, SchemeRoundTripAndAttitudesMatchTheKinematics) {
  const SchemeEvaluator& ev = fan48_evaluator();
  const std::vector<Move> moves = ev.moves_of(fan48());
  ASSERT_EQ(moves.size(), 48u);
  const rotation::Scheme s = ev.scheme(moves, "copy");
  EXPECT_EQ(ev.moves_of(s), moves);
  const rotation::TurntableMotion a(fan48()), b(s);
  const std::vector<int> att = ev.attitudes(moves);
  for (size_t k = 0; k < moves.size(); ++k) {
    EXPECT_TRUE(a.steps()[k].C_b_p_end.isApprox(b.steps()[k].C_b_p_end, 1e-12)) << k;
    EXPECT_EQ(att[k + 1], cube_index(a.steps()[k].C_b_p_end)) << k;
  }
  EXPECT_NEAR(a.period(), b.period(), 1e-9);
  // yuan16 runs on another turntable.
  EXPECT_THROW(ev.moves_of(io::load_scheme("yuan16")), std::invalid_argument);
}

// The objectives against the library's own analyses of the same scheme.
TEST(Evaluator, Fan48AgainstTheLibraryAnalyses) {
  const SchemeEvaluator& ev = fan48_evaluator();
  const Evaluation e = ev.evaluate(ev.moves_of(fan48()));
  ASSERT_TRUE(e.feasible);
  EXPECT_EQ(e.principles, (std::array<bool, 6>{true, true, true, true, true, true}));
  EXPECT_NEAR(e.period, 960.0, 1e-9);
  const Objectives& o = e.objectives;
  // Table 4: 12, 17, 23, 29, 30 (docs/observability.md).
  EXPECT_EQ(o.rank_by_position, (std::vector<int>{12, 17, 23, 29, 30}));
  EXPECT_EQ(o[Objective::kFullRankPosition], 4.0);
  // Table 3: the mean is −E31 (east); the worst |coefficient| is 1. The peak from the report.
  const analysis::ModulationReport rep = analysis::analyze_modulation(fan48());
  double peak = 0.0;
  for (size_t k = 0; k < rep.sawtooth_east.size(); ++k)
    peak = std::max({peak, rep.sawtooth_east[k].cwiseAbs().maxCoeff(), rep.sawtooth_north[k].cwiseAbs().maxCoeff()});
  EXPECT_NEAR(o[Objective::kSawtoothMean], 1.0, 1e-12);
  EXPECT_NEAR(o[Objective::kSawtoothPeak], peak, 1e-9);
  // Fig. 3 (5" misalignments, docs/modulation.md): max |φ_N| 12.07" over an hour at 10 Hz.
  analysis::MisalignmentOptions mo;
  const imu::ImuErrorModel err = io::load_error_model("fan2021-table6");
  mo.E = err.gyro.E;
  mo.duration = 960.0;
  mo.interval = 0.01;
  double pe = 0.0, pn = 0.0;
  for (const auto& x : analysis::misalignment_series(rotation::TurntableMotion(fan48()), mo)) {
    pe = std::max(pe, std::abs(x.phi_n.x()));
    pn = std::max(pn, std::abs(x.phi_n.y()));
  }
  EXPECT_NEAR(o.misalignment_peak_north, pn, 1e-3 * pn);
  EXPECT_NEAR(o.misalignment_peak_east, pe, 1e-3 * pe);
  EXPECT_NEAR(o.misalignment_peak_north / units::arcsec, 12.07, 0.01);
  // The navigation objective is the linear model's propagation of the same scheme.
  analysis::SiteOptions site;
  site.latitude = 34.0 * units::deg;
  const NavigationErrors nav = propagate_navigation(fan48(), site, ev.initial().x0, 6.0 * units::hour);
  EXPECT_NEAR(o[Objective::kNavPosition], nav.max_horizontal, 1e-9 * nav.max_horizontal);
  EXPECT_NEAR(o.nav_max_abs_dv.x(), nav.max_abs_dv.x(), 1e-9 * nav.max_abs_dv.x());
}

// The calibration objectives against analysis::analyze_covariance (its process noise, its
// 0.2 s sampling of the rotations) and analyze_som, over the first 12 sequences.
TEST(Evaluator, CalibrationAgainstTheCovarianceAnalysis) {
  const SchemeEvaluator& ev = fan48_evaluator();
  const Evaluation e = ev.evaluate(ev.moves_of(fan48()));
  const CalibrationCheck cc = check_calibration(fan48(), ev.spec());
  for (int i = 0; i < kNumSensorStates; ++i)
    EXPECT_NEAR(e.objectives.calibration_ratio(i), cc.sigma_ratio(i), 2e-3 * cc.sigma_ratio(i)) << i;
  EXPECT_NEAR(e.objectives[Objective::kCalibrationMean], cc.ratio_mean, 2e-3 * cc.ratio_mean);
  EXPECT_NEAR(e.objectives[Objective::kSomSigmaMin], cc.sigma_min, 1e-6 * cc.sigma_min);
  EXPECT_EQ(e.objectives[Objective::kFullRankPosition], cc.full_rank_position);
}

TEST(Evaluator, SchemeOnItsOwnTurntableAndItsFailures) {
  const rotation::Scheme y = io::load_scheme("yuan16");
  const SchemeEvaluator ev(paper_spec(y));
  const Evaluation e = ev.evaluate(ev.moves_of(y), true);
  EXPECT_FALSE(e.feasible);
  EXPECT_EQ(e.violations, (std::vector<std::string>{"2.2.5", "2.2.6"}));
  EXPECT_EQ(e.principles, (std::array<bool, 6>{true, true, true, true, false, false}));
  EXPECT_TRUE(e.objectives_computed);
  EXPECT_NEAR(e.objectives[Objective::kSawtoothMean], 2.5, 1e-12);  // 5/2·E13 + 3/2·E31
  EXPECT_EQ(e.objectives[Objective::kFullRankPosition], 1000.0);    // never (rank 21)
  // Without objectives the evaluation stops at the constraints.
  EXPECT_FALSE(ev.evaluate(ev.moves_of(y)).objectives_computed);
}

TEST(Evaluator, StructureConstraints) {
  DesignSpec d = paper_spec(fan48());
  d.constraints.max_period = 50.0;
  d.constraints.cable_wrap = 90.0 * units::deg;
  const SchemeEvaluator ev(d);
  const Evaluation e = ev.evaluate(parse_moves("I+90 I+90 I-90 I-90"));
  EXPECT_FALSE(e.feasible);
  EXPECT_EQ(e.violations, (std::vector<std::string>{"cable wrap", "period"}));
  EXPECT_NEAR(e.wrap_inner, 180.0 * units::deg, 1e-12);
  EXPECT_EQ(ev.evaluate(parse_moves("I+90")).violations.front(), "does not return to the start attitude");
  EXPECT_FALSE(ev.evaluate(parse_moves("I+90"), true).objectives_computed);  // its periods would differ
  EXPECT_FALSE(ev.evaluate({}).feasible);
}

TEST(Evaluator, BadSpecsAreRejected) {
  DesignSpec d = paper_spec(fan48());
  d.turntable.inner_axis_p = Vec3(1, 1, 0).normalized();
  EXPECT_THROW(SchemeEvaluator{d}, std::invalid_argument);
  d = paper_spec(fan48());
  d.dwell = 0.0;
  EXPECT_THROW(SchemeEvaluator{d}, std::invalid_argument);
  d = paper_spec(fan48());
  d.turntable.max_rate = 5.0 * units::deg;
  EXPECT_THROW(SchemeEvaluator{d}, rotation::SchemeError);
  d = paper_spec(fan48());
  d.calibration.noise.gyro_bias_rw = 1e-9;
  EXPECT_THROW(SchemeEvaluator{d}, std::invalid_argument);
}

// Why no scheme on this turntable beats fan48's mean sawtooth: E31 couples the inner gimbal's
// rate (about IMU x) into the z gyro, and the north misalignment it causes is
// E31·(cos θ_inner − 1), a function of the inner angle alone; averaged over the dwells of any
// scheme that meets 2.2.1 (whose positions balance cos θ_inner) it is −E31. Checked on the
// feasible periods of a small space and on fan48.
TEST(Evaluator, TheEastMeanOfE31IsMinusOneUnder2_2_1) {
  const SchemeEvaluator& ev = fan48_evaluator();
  auto e31_mean = [&](const std::vector<Move>& moves) {
    const analysis::ModulationReport r = analysis::analyze_modulation(ev.scheme(moves, "x"));
    return r.sawtooth_east_mean(analysis::e_index(2, 0));
  };
  EXPECT_NEAR(e31_mean(ev.moves_of(fan48())), -1.0, 1e-12);
  // An unbalanced period (fails 2.2.1) has another mean.
  EXPECT_GT(std::abs(e31_mean(parse_moves("I+90 O+90 O-90 I-90")) + 1.0), 0.1);
}

}  // namespace
}  // namespace rinskit::synthesis
