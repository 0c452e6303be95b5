// The calibration experiments, shortened: calibrate then navigate, and re-calibration on a
// running scheme after the IMU's errors step.
#include "rinskit/pipeline/calibration_experiments.hpp"

#include <gtest/gtest.h>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

const earth::Geodetic kSite{34.0 * units::deg, 108.9 * units::deg, 380.0};

TEST(CalibrationExperiments, CalibratedNavigationBeatsTheUncalibrated) {
  calib::SimulatedRecordSpec rec;
  rec.scheme = io::load_scheme("cal18");
  rec.scheme.start_after = 120.0;
  rec.base.position = kSite;
  rec.errors = io::load_error_model("fan2021-table7");
  rec.duration = 1800.0;
  calib::CalibrationOptions co;
  co.site = kSite;
  co.max_passes = 3;
  io::RunConfig nav;
  nav.scheme = "fan48";
  nav.errors = "fan2021-table7";
  nav.duration = 4 * 3600.0;
  nav.init = "truth";
  nav.noise = false;  // over hours the angle random walk, not the systematic errors, would decide
  nav.base.position = kSite;
  SimulatedRunOptions so;
  so.output_interval = 60.0;
  const CalibrateNavigateResult r = calibrate_then_navigate(rec, co, io::resolve_run(nav), so);
  EXPECT_TRUE(r.calibration.converged);
  ASSERT_EQ(r.calibrated_series.t.size(), r.uncalibrated_series.t.size());
  EXPECT_EQ(r.calibrated_series.t.size(), 241u);
  // Table 7's 50 µg and 30 ppm errors, modulated by fan48, still cost far more than what the
  // calibration (of a record with noise) leaves.
  EXPECT_LT(r.calibrated.stats.max_horizontal, 0.1 * r.uncalibrated.stats.max_horizontal)
      << r.calibrated.stats.max_horizontal << " m against " << r.uncalibrated.stats.max_horizontal << " m";
}

TEST(CalibrationExperiments, RecalibrationOnTheRunningSchemeRecoversAfterAStep) {
  RecalibrationSpec s;
  s.scheme = io::load_scheme("fan48");
  s.base.position = kSite;
  s.simulator.noise = false;
  s.before = io::load_error_model("fan2021-table7");
  s.after = s.before;
  s.after.gyro.bias += Vec3(0.02, -0.01, 0.015) * units::deg_per_h;  // a temperature change
  s.after.gyro.E.diagonal() += Vec3(20, 10, -15) * units::ppm;
  s.after.accel.bias += Vec3(30, -20, 10) * units::ug;
  s.initial_calibration = s.before;  // the system knew the IMU before the change
  s.change_at = 1800.0;
  s.recalibrate_at = 2400.0;
  s.window = 1800.0;
  s.duration = 4 * 3600.0;
  s.calibration.site = kSite;
  s.calibration.max_passes = 3;
  const RecalibrationResult r = recalibration(s);
  // The re-calibration found the new errors on the running scheme, with no static start.
  const calib::GroupErrors g = calib::group_errors(r.recalibration.calibration, s.after, s.calibration.states);
  EXPECT_LT(g.gyro_bias, 0.001 * units::deg_per_h);
  EXPECT_LT(g.gyro_scale_factor, 1.0 * units::ppm);
  EXPECT_LT(g.accel_bias, 1.0 * units::ug);
  ASSERT_EQ(r.a.t.size(), r.b.t.size());
  // B (new values) ends far closer than A (old values, never reset) and C (reset, old values).
  EXPECT_LT(r.b_after.max_horizontal, 0.2 * r.a_after.max_horizontal);
  EXPECT_LT(r.b_after.max_horizontal, 0.2 * r.c_after.max_horizontal);
  EXPECT_GT(r.b_after.compared, 0);
}

TEST(CalibrationExperiments, InconsistentTimesAreRejected) {
  RecalibrationSpec s;
  s.scheme = io::load_scheme("fan48");
  s.base.position = kSite;
  s.change_at = 100.0;
  s.recalibrate_at = 50.0;
  EXPECT_THROW(recalibration(s), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::pipeline
