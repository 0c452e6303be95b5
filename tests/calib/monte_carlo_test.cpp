#include "rinskit/calib/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "support/sanitized.hpp"

namespace rinskit::calib {
namespace {

SimulatedRecordSpec spec(double hours) {
  SimulatedRecordSpec s;
  s.scheme = io::load_scheme("fan48");
  s.scheme.start_after = 120.0;
  s.base.position = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
  s.errors = io::load_error_model("fan2021-table7");
  s.duration = hours * 3600.0;
  return s;
}

// The calibration of spec's site in at most `passes` passes.
CalibrationOptions options(int passes) {
  CalibrationOptions o;
  o.site = spec(0.3).base.position;
  o.max_passes = passes;
  return o;
}

// A Monte Carlo of `runs` seeds from 1 on one thread, in groups of `group` seeds.
MonteCarloOptions one_thread(int runs, int group) {
  MonteCarloOptions mc;
  mc.runs = runs;
  mc.threads = 1;
  mc.seeds_per_covariance = group;
  return mc;
}

TEST(MonteCarlo, SameResultOnAnyNumberOfThreadsAndSensibleStatistics) {
  const CalibrationOptions o = options(3);
  MonteCarloOptions mc = one_thread(4, 2);  // two groups: two threads run them side by side
  const MonteCarloResult one = calibration_monte_carlo(spec(0.3), o, mc);
  EXPECT_EQ(one.seeds_per_covariance, 2);
  mc.threads = 2;
  int calls = 0;
  mc.progress = [&](int done, int total) {
    EXPECT_EQ(total, 4);
    EXPECT_LE(done, 4);
    ++calls;
  };
  const MonteCarloResult two = calibration_monte_carlo(spec(0.3), o, mc);
  EXPECT_EQ(calls, 2);  // once per group
  ASSERT_EQ(one.states.size(), 21u);
  EXPECT_EQ(one.dof, 21);
  for (size_t i = 0; i < one.states.size(); ++i) {
    EXPECT_EQ(one.states[i].mean_error, two.states[i].mean_error) << one.states[i].name;
    EXPECT_EQ(one.states[i].mean_sigma, two.states[i].mean_sigma);
  }
  EXPECT_EQ(one.nees, two.nees);
  // The seeds differ: so do the estimates; the truth is the layout's form of the model.
  EXPECT_NE(one.estimates[0](15), one.estimates[1](15));
  EXPECT_EQ(one.states[0].name, "eps_x");
  EXPECT_NEAR(one.states[0].truth, 0.01 * units::deg_per_h, 1e-18);
  EXPECT_LT(one.nees_low, 21.0);
  EXPECT_GT(one.nees_high, 21.0);
  for (const StateStatistics& s : one.states) {
    EXPECT_GE(s.std_error, 0.0);
    EXPECT_LE(std::abs(s.mean_error), s.rms_error * (1 + 1e-12));
    EXPECT_GT(s.mean_sigma, 0.0);
  }
}

TEST(MonteCarlo, ChiSquaredQuantilesMatchTables) {
  // χ² quantiles (scipy.stats.chi2.ppf: k = 21: 10.2829, 35.4789; k = 210: 171.7592, 252.0268).
  EXPECT_NEAR(chi_squared_quantile(21, 0.025), 10.2829, 0.02);
  EXPECT_NEAR(chi_squared_quantile(21, 0.975), 35.4789, 0.05);
  EXPECT_NEAR(chi_squared_quantile(210, 0.025), 171.7592, 0.02);
  EXPECT_NEAR(chi_squared_quantile(210, 0.975), 252.0268, 0.02);
  // Few degrees of freedom (the spread of a handful of seeds), where Wilson–Hilferty fails:
  // k = 1 is a squared normal, so its quantile p is z²((1 + p)/2) (z(0.5125) = 0.03133798,
  // z(0.9875) = 2.2414027); k = 2 is exponential with mean 2, −2 ln(1 − p).
  EXPECT_NEAR(chi_squared_quantile(1, 0.025), 0.03133798 * 0.03133798, 1e-9);
  EXPECT_NEAR(chi_squared_quantile(1, 0.975), 2.2414027 * 2.2414027, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(2, 0.025), -2 * std::log(0.975), 1e-10);
  EXPECT_NEAR(chi_squared_quantile(2, 0.975), -2 * std::log(0.025), 1e-10);
  EXPECT_NEAR(chi_squared_quantile(5, 0.025), 0.8312116, 1e-6);  // scipy.stats.chi2.ppf
  EXPECT_NEAR(chi_squared_quantile(5, 0.975), 12.8325020, 1e-6);
}

TEST(MonteCarlo, AFailingRunNamesItsSeed) {
  CalibrationOptions o;  // no site
  MonteCarloOptions mc;
  mc.runs = 2;
  try {
    calibration_monte_carlo(spec(0.1), o, mc);
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("seed 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("site is missing"), std::string::npos) << e.what();
  }
}

// One covariance for many seeds (calibrate_batch): the first seed's calibration is bit for bit its
// own; every other seed's 1σ and estimate are compared with its own calibration run alone. The
// bounds: each seed takes the first's covariance when its own is within the share tolerance
// (1e-3) after the IMU has turned, so its 1σ at the end is within that; its estimate, by the
// test's measurement 0.004σ at most over these seeds, within 0.01σ.
TEST(MonteCarlo, SeedsOnOneCovarianceAgreeWithTheirOwnCalibrations) {
  const SimulatedRecordSpec sp = spec(0.5);
  CalibrationOptions o;
  o.site = sp.base.position;
  o.max_passes = 3;
  o.curve_interval = 0.0;
  // The sanitized suite's shortened case (support/sanitized.hpp): three of the seeds, the same bounds.
  const std::vector<std::uint64_t> seeds =
      test::whole_or_shortened<std::vector<std::uint64_t>>({11, 12, 13, 14, 15, 16}, {11, 12, 13});
  BatchSummary bs;
  const std::vector<CalibrationResult> batch = calibrate_batch(simulated_batch(sp, seeds), o, &bs);
  ASSERT_EQ(batch.size(), seeds.size());
  EXPECT_EQ(bs.rest_disagreements, 0);
  EXPECT_EQ(bs.own_to_end, 0);  // every seed shared, in every pass
  EXPECT_GT(bs.latest_share, 120.0);  // not before the static start's end (the first turn)
  EXPECT_LT(bs.latest_share, 900.0);
  const StateLayout& L = batch[0].layout;
  double worst_sigma = 0.0, worst_estimate = 0.0;
  for (std::size_t j = 0; j < seeds.size(); ++j) {
    SimulatedRecordSpec s = sp;
    s.simulator.seed = seeds[j];
    const CalibrationResult own = calibrate(simulated_record(s), simulated_record_info(s), o);
    EXPECT_EQ(batch[j].record.name, own.record.name);
    EXPECT_EQ(batch[j].passes.size(), own.passes.size());
    EXPECT_EQ(batch[j].static_end, own.static_end);
    if (j == 0) {
      EXPECT_EQ(batch[0].estimate, own.estimate);
      EXPECT_EQ(batch[0].covariance, own.covariance);
      EXPECT_EQ(batch[0].final_state.v_n, own.final_state.v_n);
      continue;
    }
    EXPECT_NE(batch[j].estimate, batch[0].estimate);
    for (int i = L.num_nav(); i < L.size(); ++i) {
      worst_sigma = std::max(worst_sigma, std::abs(batch[j].sigma(i) / own.sigma(i) - 1.0));
      worst_estimate = std::max(worst_estimate, std::abs(batch[j].estimate(i) - own.estimate(i)) / own.sigma(i));
    }
  }
  EXPECT_LT(worst_sigma, 1e-3);
  EXPECT_GT(worst_sigma, 0.0);  // a shared covariance, not each seed's own
  EXPECT_LT(worst_estimate, 0.01);
  // Sharing from the first measurement, before the IMU turns, is what the rule avoids: there the
  // covariance of what a static IMU cannot separate follows each seed's noise, and the estimates
  // move by a large part of their 1σ. A tolerance nothing meets keeps every seed on its own.
  const std::vector<CalibrationResult> alone =
      calibrate_batch(simulated_batch(sp, {12, 15}), o, &bs, 0.0);
  EXPECT_EQ(bs.own_to_end, 3);  // seed 15, in each of the 3 passes
  SimulatedRecordSpec s15 = sp;
  s15.simulator.seed = 15;
  EXPECT_EQ(alone[1].estimate, calibrate(simulated_record(s15), simulated_record_info(s15), o).estimate);
}

// Two records side by side, each from its own source (the test's batch of unlike records).
class PairBank final : public SampleBank {
 public:
  PairBank(std::unique_ptr<imu::SampleSource> a, std::unique_ptr<imu::SampleSource> b)
      : a_(std::move(a)), b_(std::move(b)) {}
  bool next(imu::ImuSample* out) override { return a_->next(out[0]) && b_->next(out[1]); }

 private:
  std::unique_ptr<imu::SampleSource> a_, b_;
};

TEST(MonteCarlo, ABatchNamesTheRecordThatFails) {
  // Record 1 is a scheme that turns from its first sample: it has no static start.
  const SimulatedRecordSpec sp = spec(0.2);
  SimulatedRecordSpec turning = sp;
  turning.scheme.start_after = 0.0;
  RecordBatch b = simulated_batch(sp, {1, 2});
  b.open_all = [one = simulated_record(sp), two = simulated_record(turning)] {
    return std::make_unique<PairBank>(one(), two());
  };
  CalibrationOptions o;
  o.site = sp.base.position;
  try {
    calibrate_batch(b, o);
    FAIL();
  } catch (const BatchRecordError& e) {
    EXPECT_EQ(e.record(), 1);
    EXPECT_NE(std::string(e.what()).find("static start"), std::string::npos) << e.what();
  }
  // An inconsistent batch.
  RecordBatch bad = simulated_batch(sp, {1, 2});
  bad.info[1].dt = 0.005;
  EXPECT_THROW(calibrate_batch(bad, o), std::invalid_argument);
  o.propagation = Propagation::kExact;
  EXPECT_THROW(calibrate_batch(simulated_batch(sp, {1, 2}), o), std::invalid_argument);
}

TEST(MonteCarlo, GroupsOfOneAreTheSeedsOwnCalibrations) {
  CalibrationOptions o = options(2);
  MonteCarloOptions mc = one_thread(3, 1);
  const MonteCarloResult r = calibration_monte_carlo(spec(0.3), o, mc);
  EXPECT_EQ(r.seeds_per_covariance, 1);
  o.curve_interval = 0.0;
  for (int i = 0; i < 3; ++i) {
    SimulatedRecordSpec s = spec(0.3);
    s.simulator.seed = 1 + static_cast<std::uint64_t>(i);
    const CalibrationResult own = calibrate(simulated_record(s), simulated_record_info(s), o);
    EXPECT_EQ(r.estimates[static_cast<size_t>(i)], own.estimate);
    EXPECT_EQ(r.sigmas[static_cast<size_t>(i)], own.sigma);
  }
  mc.seeds_per_covariance = 0;
  EXPECT_THROW(calibration_monte_carlo(spec(0.3), o, mc), CalibrationError);
}

}  // namespace
}  // namespace rinskit::calib
