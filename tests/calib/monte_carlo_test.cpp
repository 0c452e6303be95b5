#include "rinskit/calib/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"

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

TEST(MonteCarlo, SameResultOnAnyNumberOfThreadsAndSensibleStatistics) {
  CalibrationOptions o;
  o.site = spec(0.3).base.position;
  o.max_passes = 3;
  MonteCarloOptions mc;
  mc.runs = 4;
  mc.threads = 1;
  const MonteCarloResult one = calibration_monte_carlo(spec(0.3), o, mc);
  mc.threads = 2;
  int calls = 0;
  mc.progress = [&](int done, int total) {
    EXPECT_EQ(total, 4);
    EXPECT_LE(done, 4);
    ++calls;
  };
  const MonteCarloResult two = calibration_monte_carlo(spec(0.3), o, mc);
  EXPECT_EQ(calls, 4);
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

}  // namespace
}  // namespace rinskit::calib
