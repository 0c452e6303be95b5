// `rinskit allan` as a user runs it: JSON, the files of --out, rest intervals and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "rinskit/io/error_model_file.hpp"
#include "support/cli.hpp"

namespace {
namespace fs = std::filesystem;
using rinskit::test::run_cli;
using rinskit::test::TempDir;
using ::testing::HasSubstr;

const std::string kLaser = std::string("'") + RINSKIT_SOURCE_DIR + "/data/recordings/lasergyro.imu'";

TEST(AllanCli, JsonOfTheLaserGyroRecording) {
  const auto r = run_cli("allan " + kLaser + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["schema"], "rinskit.allan/1");
  EXPECT_EQ(j["tau_s"].front().get<double>(), 0.01);
  EXPECT_LE(j["tau_s"].back().get<double>(), 0.1 * j["duration_s"].get<double>());
  EXPECT_EQ(j["gyro_z"]["unit"], "deg/h");
  EXPECT_EQ(j["gyro_z"]["adev"].size(), j["tau_s"].size());
  EXPECT_TRUE(j["gyro_z"]["fit"]["rrw"].is_null());
}

TEST(AllanCli, OutWritesCsvJsonAndAnErrorModelThatParses) {
  const TempDir dir("allan_out");
  const std::string out = dir / "res";
  const auto r = run_cli("allan " + kLaser + " --out '" + out + "' --no-plot --points-per-decade 5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("warning: the five terms do not explain this deviation"));
  for (const char* f : {"allan.csv", "allan.json", "noise.toml"}) EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  const auto m = rinskit::io::parse_error_model(rinskit::test::read_file(fs::path(out) / "noise.toml"), "noise.toml");
  EXPECT_GT(m.gyro.angle_random_walk.minCoeff(), 0.0);
  const auto j = nlohmann::json::parse(rinskit::test::read_file(fs::path(out) / "allan.json"));
  // m = round(10^(k/5)) up to a tenth of 184 718 samples: k = 0 ... 21 (10^4.2 = 15 849).
  EXPECT_EQ(j["tau_s"].size(), 22u);
}

TEST(AllanCli, TurningRecordIsRefusedAndItsRestIntervalAnalysed) {
  const TempDir dir("allan_turn");
  const std::string rec = dir / "fan48.bin";
  ASSERT_EQ(run_cli("simulate --scheme fan48 --start-after 5min --duration 10min --out '" + rec + "'").code, 0);
  const auto bad = run_cli("allan '" + rec + "' --json");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("fan48.bin: the record turns at t = 300.000 s (sample 30001)"));
  EXPECT_THAT(bad.err, HasSubstr("--start and --length"));
  EXPECT_TRUE(bad.out.empty());
  const auto ok = run_cli("allan '" + rec + "' --length 4min --json");
  ASSERT_EQ(ok.code, 0) << ok.err;
  EXPECT_NEAR(nlohmann::json::parse(ok.out)["duration_s"].get<double>(), 240.0, 1e-9);
  // --rest-only: the 5 min rest and every dwell of the scheme, pooled; Table 6's noise comes back.
  const auto pooled = run_cli("allan '" + rec + "' --rest-only --json");
  ASSERT_EQ(pooled.code, 0) << pooled.err;
  const auto j = nlohmann::json::parse(pooled.out);
  EXPECT_GT(j["rest_intervals"].size(), 10u);
  EXPECT_NEAR(j["rest_intervals"][0]["duration_s"].get<double>(), 299.0, 1e-9);
  EXPECT_NEAR(j["gyro_x"]["fit"]["arw"]["value"].get<double>(), 0.002, 0.0001);
  EXPECT_NEAR(j["accel_y"]["fit"]["vrw"]["value"].get<double>(), 5.0, 0.25);
}

TEST(AllanCli, BadInputNamesTheFieldAndLeavesNoFiles) {
  const TempDir dir("allan_bad");
  const std::string out = dir / "res";
  auto r = run_cli("allan " + kLaser + " --length 3 --out '" + out + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("field '--length': '3' has no unit"));
  r = run_cli("allan " + kLaser + " --length 0.2s --out '" + out + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("lasergyro.imu: the record is too short: 20 samples"));
  r = run_cli("allan " + kLaser + " --kind total");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("field '--kind'"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
