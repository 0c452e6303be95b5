// The re-calibration request (pipeline/recalibration_request.hpp): its JSON form round trip,
// every bad field rejected with its name, the step applied to the errors, and one experiment
// the same through the command line, the study's job and the library.
#include "rinskit/pipeline/recalibration_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/study/job.hpp"
#include "support/cli.hpp"

namespace rinskit::pipeline {
namespace {

using ::testing::HasSubstr;

const char* const kWhere = "test request";

const Json kStep = {{"gyro_bias_deg_h", {0.02, -0.01, 0.015}},
                    {"gyro_scale_factor_ppm", {20, 10, -15}},
                    {"accel_bias_ug", {30, -20, 10}}};

// A short experiment: 1 h at 50 Hz, the step at 10 min, re-calibrated on [15 min, 35 min].
Json short_request() {
  return {{"scheme", "fan48"},   {"errors", "fan2021-table7"}, {"site", {{"latitude_deg", 34.0}}},
          {"rate_hz", 50.0},     {"noise", false},             {"step", kStep},
          {"change_at_s", 600.0}, {"recalibrate_at_s", 900.0}, {"window_s", 1200.0},
          {"duration_s", 3600.0}, {"output_interval_s", 60.0}};
}

TEST(RecalibrationRequest, JsonRoundTrip) {
  Json full = short_request();
  full.update(Json{{"timing", {{"dwell_s", 20.0}, {"start_after_s", 60.0}}},
                   {"attitude", {{"pitch_deg", 1.0}, {"roll_deg", -2.0}, {"heading_deg", 30.0}}},
                   {"seed", 7},
                   {"calibration_before", "fan2021-table6"},
                   {"with", "nonlinearity"},
                   {"reference", "accel"},
                   {"max_passes", 4},
                   {"min_passes", 2},
                   {"tolerance", 0.02},
                   {"curve_interval_s", 10.0},
                   {"gravity_m_s2", 9.79},
                   {"align_start_s", 5.0},
                   {"align_length_s", 200.0},
                   {"rest_threshold_deg_h", 30.0},
                   {"measure_rate_hz", 2.0},
                   {"measure_position", true},
                   {"measure_while_turning", true},
                   {"velocity_noise_mps", 2e-4},
                   {"position_noise_m", 0.2},
                   {"noise_model", "fan2021-table6"},
                   {"propagation", "exact"},
                   {"samples_per_update", 1},
                   {"series", false}});
  Json after = short_request();
  after.erase("step");
  after["errors_after"] = "fan2021-table6";
  for (const Json& j : {Json{{"step", kStep}}, short_request(), full, after}) {
    const Json once = recalibration_request_json(recalibration_request(j, kWhere));
    const Json twice = recalibration_request_json(recalibration_request(once, kWhere));
    EXPECT_EQ(once.dump(), twice.dump()) << j.dump();
  }
  // The defaults: the command's run (fan48 for 3 d at 100 Hz, fan2021-table7), the study job's
  // passes, output interval and series.
  const RecalibrationRequest d = recalibration_request({{"step", kStep}}, kWhere);
  EXPECT_EQ(d.spec.scheme.name, "fan48");
  EXPECT_EQ(d.spec.before.name, "fan2021-table7");
  EXPECT_EQ(d.spec.duration, 3 * 86400.0);
  EXPECT_EQ(d.spec.simulator.dt, 0.01);
  EXPECT_EQ(d.spec.change_at, 86400.0);
  EXPECT_EQ(d.spec.recalibrate_at, 86400.0 + 3600.0);
  EXPECT_EQ(d.spec.window, 7200.0);
  EXPECT_EQ(d.spec.output_interval, 100.0);
  EXPECT_EQ(d.spec.calibration.max_passes, 3);
  EXPECT_EQ(d.spec.base.position.lat, 34.0 * units::deg);
  EXPECT_TRUE(d.series);
  const Json dj = recalibration_request_json(d);
  EXPECT_EQ(dj["max_passes"], 3);
  EXPECT_EQ(dj["step"], kStep);
  // A study job's id and type are allowed.
  Json job = short_request();
  job["id"] = "recalibration/fan48";
  job["type"] = "recalibration";
  EXPECT_NO_THROW(recalibration_request(job, kWhere));
}

TEST(RecalibrationRequest, TheStepIsAddedToTheErrors) {
  const RecalibrationRequest q = recalibration_request(short_request(), kWhere);
  const imu::ImuErrorModel before = io::load_error_model("fan2021-table7");
  EXPECT_EQ(q.spec.after.name, "fan2021-table7 after the step");
  EXPECT_DOUBLE_EQ(q.spec.after.gyro.bias.x(), before.gyro.bias.x() + 0.02 * units::deg_per_h);
  EXPECT_DOUBLE_EQ(q.spec.after.gyro.E(2, 2), before.gyro.E(2, 2) - 15 * units::ppm);
  EXPECT_DOUBLE_EQ(q.spec.after.accel.bias.y(), before.accel.bias.y() - 20 * units::ug);
  EXPECT_EQ(q.spec.after.accel.K, before.accel.K);  // no accel_scale_factor_ppm step
  EXPECT_EQ(q.spec.initial_calibration.name, "fan2021-table7");
  EXPECT_EQ(after_the_step(Json::object(), before, kWhere).gyro.bias, before.gyro.bias);
}

TEST(RecalibrationRequest, EveryBadFieldIsRejectedWithItsName) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    Json patch;         // its keys replace those of short_request()
    std::string field;  // the field the message must name
  };
  const Case cases[] = {
      {{{"colour", "red"}}, "colour"},
      {{{"max_passes", 0}}, "max_passes"},
      {{{"max_passes", 21}}, "max_passes"},
      {{{"max_passes", 2.5}}, "max_passes"},
      {{{"min_passes", 4}}, "min_passes"},
      {{{"change_at_s", -1.0}}, "change_at_s"},
      {{{"change_at_s", nan}}, "change_at_s"},
      {{{"recalibrate_at_s", 500.0}}, "recalibrate_at_s"},   // before the change
      {{{"window_s", 3000.0}}, "recalibrate_at_s"},          // past the end of the run
      {{{"window_s", 0.0}}, "window_s"},
      {{{"duration_s", 1800.0}}, "recalibrate_at_s"},
      {{{"duration_s", nan}}, "duration_s"},
      {{{"output_interval_s", 0.01}}, "output_interval_s"},  // under one sample at 50 Hz
      {{{"rate_hz", -50.0}}, "rate_hz"},
      {{{"seed", -1}}, "seed"},
      {{{"noise", "off"}}, "noise"},
      {{{"site", {{"latitude_deg", 95.0}}}}, "latitude_deg"},
      {{{"site", {{"latitude_deg", nan}}}}, "latitude_deg"},
      {{{"site", {{"lat", 34.0}}}}, "site"},
      {{{"attitude", {{"pitch_deg", 90.0}}}}, "pitch_deg"},
      {{{"timing", {{"dwell", 10.0}}}}, "timing"},
      {{{"velocity_noise_mps", -1e-4}}, "velocity_noise_mps"},
      {{{"position_noise_m", 0.0}}, "position_noise_m"},
      {{{"tolerance", 0.0}}, "tolerance"},
      {{{"rest_threshold_deg_h", -20.0}}, "rest_threshold_deg_h"},
      {{{"measure_rate_hz", 0.0}}, "measure_rate_hz"},
      {{{"align_start_s", -1.0}}, "align_start_s"},
      {{{"align_length_s", 0.0}}, "align_length_s"},
      {{{"curve_interval_s", -1.0}}, "curve_interval_s"},
      {{{"gravity_m_s2", -9.8}}, "gravity_m_s2"},
      {{{"samples_per_update", 5}}, "samples_per_update"},
      {{{"propagation", "slow"}}, "propagation"},
      {{{"reference", "magnetometer"}}, "reference"},
      {{{"with", "everything"}}, "with"},
      {{{"series", "yes"}}, "series"},
      {{{"errors_after", "fan2021-table6"}}, "errors_after"},  // and a step: one of them
      {{{"step", {{"gyro_drift", {1.0, 0.0, 0.0}}}}}, "gyro_drift"},
      {{{"step", {{"accel_bias_ug", {1.0, 2.0}}}}}, "accel_bias_ug"},
      {{{"step", {{"accel_bias_ug", {1.0, 2.0, nan}}}}}, "accel_bias_ug"},
      {{{"step", 1.0}}, "step"},
      {{{"errors", "no_such_model"}}, "no_such_model"},
  };
  for (const Case& c : cases) {
    Json j = short_request();
    j.update(c.patch);
    EXPECT_THAT([&] { recalibration_request(j, kWhere); }, ::testing::ThrowsMessage<io::InputError>(HasSubstr(c.field)))
        << c.patch.dump();
  }
  Json none = short_request();
  none.erase("step");
  EXPECT_THAT([&] { recalibration_request(none, kWhere); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("test request: field 'errors_after'")));
  // Through the command line's names.
  const FieldName flags = [](const std::string& k) {
    return k == "max_passes" ? std::string("--passes")
           : k == "recalibrate_at_s" ? std::string("--recalibrate-at")
           : k == "window_s" ? std::string("--window")
           : k == "duration_s" ? std::string("--duration")
                               : k;
  };
  Json j = short_request();
  j["max_passes"] = 21;
  EXPECT_THAT([&] { recalibration_request(j, "command line", flags); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("command line: field '--passes'")));
  j = short_request();
  j["window_s"] = 3000.0;
  EXPECT_THAT([&] { recalibration_request(j, "command line", flags); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("--recalibrate-at + --window < --duration")));
}

// One experiment three ways: `rinskit recalibrate --json`, the study's job and the library's
// request give the same numbers, to the last bit (the job's document drops the wall times).
TEST(RecalibrationRequest, CommandJobAndLibraryGiveTheSameNumbers) {
  Json request = short_request();
  request.erase("step");
  request["errors_after"] = "fan2021-table6";
  request["series"] = false;
  const test::CliResult cli = test::run_cli(
      "recalibrate --errors-after fan2021-table6 --latitude 34 --rate 50 --noise off --change-at 10min "
      "--recalibrate-at 15min --window 20min --duration 1h --output-rate '1 Hz' --json");
  request["output_interval_s"] = 1.0;
  ASSERT_EQ(cli.code, 0) << cli.err;
  const RecalibrationRequest q = recalibration_request(request, kWhere);
  const RecalibrationResult r = run_recalibration(q);
  Json from_library = recalibration_document(q, r);
  Json spec = request;
  spec["id"] = "rc";
  spec["type"] = "recalibration";
  const Json from_job = study::run_job(spec);
  // Wall times differ from run to run: every other number the same.
  const auto without_times = [](Json j) {
    j["recalibration"].erase("wall_time_s");
    for (Json& p : j["recalibration"]["passes"]) p.erase("seconds");
    return j;
  };
  from_library = without_times(from_library);
  EXPECT_EQ(without_times(Json::parse(cli.out)).dump(), from_library.dump());
  for (const char* k : {"after_window", "change_at_s", "recalibrate_at_s", "window_s", "duration_s"})
    EXPECT_EQ(from_job[k].dump(), from_library[k].dump()) << k;
  EXPECT_EQ(from_job["recalibration"]["estimates"].dump(), from_library["recalibration"]["estimates"].dump());
  EXPECT_EQ(from_job["errors_after"], "fan2021-table6");
}

}  // namespace
}  // namespace rinskit::pipeline
