// Continuous re-calibration at sea, shortened: 4 h of the ocean voyage on fan48 with Table 7's
// errors and noise, a step in four of the IMU's errors at 1 h (the x gyro's bias by 0.05 deg/h,
// about 2σ of what a voyage sees of it; the z gyro's and the x accelerometer's scale factors by
// 30 ppm; the y accelerometer's bias by 50 µg), GNSS fixes until 3 h, then an hour of coasting
// on the IMU alone.
#include "rinskit/pipeline/sea_recalibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

SeaRecalibrationSpec spec() {
  SeaRecalibrationSpec s;
  static const std::shared_ptr<const traj::Trajectory> voyage = io::load_trajectory("ocean-3d");
  s.trajectory = voyage;
  s.scheme = io::load_scheme("fan48");
  s.simulator.seed = 3;
  s.before = io::load_error_model("fan2021-table7");
  s.lab = s.before;  // the lab calibrated the IMU exactly (its deterministic errors)
  s.lab.mask &= ~imu::kRandomTerms;
  s.after = s.before;
  s.after.gyro.bias.x() += 0.05 * units::deg_per_h;
  s.after.gyro.E(2, 2) += 30.0 * units::ppm;
  s.after.accel.bias.y() += 50.0 * units::ug;
  s.after.accel.K(0, 0) += 30.0 * units::ppm;
  s.change_at = 3600.0;
  s.coast_at = 3.0 * 3600.0;
  s.duration = 4.0 * 3600.0;
  s.noise = calib::filter_noise_of(s.before);
  s.noise.gyro_bias_rw = 0.02 * units::deg_per_h / 60.0;  // 0.02 deg/h/√h
  s.noise.accel_bias_rw = 20.0 * units::ug / 60.0;       // 20 µg/√h
  s.noise.gyro_matrix_rw = s.noise.accel_matrix_rw = 20.0 * units::ppm / 60.0;  // 20 ppm/√h
  return s;
}

// The filter with random walks on its sensor states tracks the step (each stepped state within
// 3σ of its new value two hours after the step, every state within 4σ), the same filter with
// constant states does not (each stepped state more than 3σ off, and its navigation errors no
// longer within its 1σ: the random walks are what tracks),
// and the navigation of the tracking filter stays within its 1σ: the E and N errors over its
// 1σ have an RMS near 1 over the voyage (about 150 independent samples at a correlation time of
// a few minutes: 1 ± 0.06; 1.3 is 5 of those above) and never exceed 4.5 (for N(0, 1) over
// a few hundred independent samples, a chance of a few in a thousand).
TEST(SeaRecalibration, TracksAStepAndNavigatesWithinItsSigma) {
  const SeaRecalibrationSpec s = spec();
  const SeaRecalibrationResult r = sea_recalibration(s);
  const filter::StateLayout& L = r.layout;
  // The epoch at the coast's start (the last with fixes): the series runs every 60 s from 0.
  const std::size_t at = static_cast<std::size_t>(std::llround(s.coast_at / s.output_interval));
  ASSERT_GT(r.tracked.estimate.size(), at);
  ASSERT_NEAR(r.tracked.t[at], s.coast_at, 1.0);
  const filter::LayoutVec& x = r.tracked.estimate[at];
  const filter::LayoutVec& sg = r.tracked.sigma[at];
  const filter::LayoutVec& xc = r.constant.estimate[at];
  const filter::LayoutVec& sc = r.constant.sigma[at];
  const int stepped[] = {L.gyro_bias() + 0, L.gyro_matrix_index(2, 2), L.accel_bias() + 1, L.accel_matrix_index(0, 0)};
  for (int i : stepped) {
    ASSERT_GE(i, 0);
    EXPECT_LT(std::abs(x(i) - r.truth_after(i)), 3.0 * sg(i)) << L.name(i);
    EXPECT_GT(std::abs(xc(i) - r.truth_after(i)), 3.0 * sc(i)) << L.name(i) << ": the constant filter tracks it too";
    std::printf("%-8s step %.3g, tracked error %.2f sigma (sigma %.3g), constant error %.2f sigma (sigma %.3g)\n",
                L.name(i).c_str(), r.truth_after(i) - r.truth_before(i), (x(i) - r.truth_after(i)) / sg(i), sg(i),
                (xc(i) - r.truth_after(i)) / sc(i), sc(i));
  }
  for (int i = L.num_nav(); i < L.size(); ++i) EXPECT_LT(std::abs(x(i) - r.truth_after(i)), 4.0 * sg(i)) << L.name(i);
  EXPECT_LT(r.tracked.rms_error_to_sigma, 1.3);
  EXPECT_LT(r.tracked.max_error_to_sigma, 4.5);
  std::printf("navigation |error|/sigma: tracked rms %.2f max %.2f; constant rms %.2f max %.2f\n",
              r.tracked.rms_error_to_sigma, r.tracked.max_error_to_sigma, r.constant.rms_error_to_sigma,
              r.constant.max_error_to_sigma);
  std::printf("coast (1 h): max horizontal tracked %.1f m, constant %.1f m, lab %.1f m\n",
              r.tracked.coast.max_horizontal, r.constant.coast.max_horizontal, r.lab.coast.max_horizontal);
  // The constant filter, which cannot follow the step, is no longer consistent.
  EXPECT_GT(r.constant.rms_error_to_sigma, 1.3);
  // An hour on the IMU alone: the tracked values navigate better than the lab's, which miss the step.
  EXPECT_LT(r.tracked.coast.max_horizontal, r.lab.coast.max_horizontal);
  EXPECT_GT(r.lab.coast.compared, 3000);
  EXPECT_EQ(r.fixes, 3 * 3600);  // t = 0 s to 3 h - 1 s
}

// The document (sea_recalibration_json) on the same experiment at 20 Hz (the study's rate):
// every sensor state in its unit with the truth before and after the step, the tracked
// filter's final estimate within 4σ of truth_after for each of them, the constant filter's
// stepped states more than 3σ off at the coast's start, and series thinned to the points asked.
TEST(SeaRecalibration, JsonStatesInTheirUnitsTrackedWithinFourSigma) {
  SeaRecalibrationSpec s = spec();
  s.simulator.dt = 0.05;
  const SeaRecalibrationResult r = sea_recalibration(s);
  const Json j = sea_recalibration_json(s, r, s.before.name, true, 50);
  EXPECT_EQ(schema_of(j), "rinskit.sea-recalibration/1");
  EXPECT_EQ(j["scheme"], "fan48");
  EXPECT_EQ(j["errors"], "fan2021-table7");
  EXPECT_DOUBLE_EQ(j["rate_hz"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["coast_at_s"].get<double>(), s.coast_at);
  EXPECT_NEAR(j["random_walks"]["gyro_bias_deg_h_per_sqrt_h"].get<double>(), 0.02, 1e-12);
  ASSERT_EQ(j["states"].size(), 21u);
  const std::pair<const char*, const char*> units_of[] = {
      {"eps_x", "deg/h"}, {"nabla_y", "ug"}, {"dSgz", "ppm"}, {"dMgyx", "arcsec"}, {"dSax", "ppm"}, {"dMayx", "arcsec"}};
  for (const auto& [name, unit] : units_of) EXPECT_EQ(j["states"][name]["unit"], unit) << name;
  // The steps, in the states' units, and nothing else stepped.
  EXPECT_NEAR(j["states"]["eps_x"]["step"].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(j["states"]["nabla_y"]["step"].get<double>(), 50.0, 1e-6);
  EXPECT_NEAR(j["states"]["dSgz"]["step"].get<double>(), 30.0, 1e-6);
  EXPECT_NEAR(j["states"]["dSax"]["step"].get<double>(), 30.0, 1e-6);
  int stepped = 0;
  for (const auto& [name, st] : j["states"].items()) {
    const double step = st["step"].get<double>();
    if (step != 0.0) ++stepped;
    const double x = st["tracked_estimate"].get<double>(), e = st["tracked_error"].get<double>();
    const double sg = st["tracked_sigma"].get<double>();
    EXPECT_NEAR(e, x - st["truth_after"].get<double>(), 1e-9 * (1.0 + std::abs(x))) << name;
    EXPECT_GT(sg, 0.0) << name;
    EXPECT_LT(std::abs(e), 4.0 * sg) << name << ": the tracked final estimate is not within 4 sigma of the truth";
    EXPECT_NEAR(st["tracked_error_to_sigma"].get<double>(), e / sg, 1e-9 * (1.0 + std::abs(e / sg))) << name;
    ASSERT_TRUE(st.contains("constant_error") && st.contains("coast_start_tracked_sigma")) << name;
    if (step != 0.0) {
      EXPECT_GT(std::abs(st["coast_start_constant_error_to_sigma"].get<double>()), 3.0) << name;
    }
  }
  EXPECT_EQ(stepped, 4);
  // The tracks: the statistics of the result, in their places.
  EXPECT_DOUBLE_EQ(j["tracks"]["tracked"]["rms_error_to_sigma"].get<double>(), r.tracked.rms_error_to_sigma);
  EXPECT_DOUBLE_EQ(j["tracks"]["constant"]["max_error_to_sigma"].get<double>(), r.constant.max_error_to_sigma);
  EXPECT_FALSE(j["tracks"]["lab"].contains("rms_error_to_sigma"));  // a strapdown has no 1σ
  EXPECT_DOUBLE_EQ(j["tracks"]["lab"]["coast"]["max_horizontal_position_error_m"].get<double>(),
                   r.lab.coast.max_horizontal);
  EXPECT_EQ(j["fixes"].get<std::int64_t>(), r.fixes);
  // The series: at most 50 points, the voyage's end kept; the lab's from the coast on.
  const Json& tr = j["series"]["tracked"];
  ASSERT_LE(tr["t_s"].size(), 50u);
  ASSERT_GE(tr["t_s"].size(), 40u);
  EXPECT_NEAR(tr["t_s"].back().get<double>(), s.duration, 1.0);
  EXPECT_EQ(tr["estimate"]["eps_x"].size(), tr["t_s"].size());
  EXPECT_EQ(tr["sigma_horizontal_m"].size(), tr["t_s"].size());
  EXPECT_NEAR(tr["estimate"]["eps_x"].back().get<double>(), j["states"]["eps_x"]["tracked_estimate"].get<double>(), 1e-12);
  EXPECT_GE(j["series"]["lab"]["t_s"].front().get<double>(), s.coast_at - 1.0);
  EXPECT_EQ(j["series"]["units"]["dMgyx"], "arcsec");
  // Without series or the constant filter: neither is written.
  SeaRecalibrationSpec alone = s;
  alone.with_constant = false;
  const Json k = sea_recalibration_json(alone, r, s.before.name, false);
  EXPECT_FALSE(k.contains("series"));
  EXPECT_TRUE(k["tracks"]["constant"].is_null());
  EXPECT_FALSE(k["states"]["eps_x"].contains("constant_error"));
}

TEST(SeaRecalibration, RefusesInconsistentTimes) {
  SeaRecalibrationSpec s = spec();
  s.coast_at = 100.0;  // before the step
  EXPECT_THROW(sea_recalibration(s), std::invalid_argument);
  s = spec();
  s.duration = 4.0 * 86400.0;  // longer than the voyage
  EXPECT_THROW(sea_recalibration(s), std::invalid_argument);
  s = spec();
  s.trajectory.reset();
  EXPECT_THROW(sea_recalibration(s), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::pipeline
