// CLI tests of `rinskit inspect` (they run the built binary).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using rinskit::test::run_cli;
using rinskit::test::TempDir;
using ::testing::HasSubstr;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// 4 minutes of fan48 after a 30-s static start, perfect IMU with its noise off.
fs::path simulate(const TempDir& d) {
  const fs::path log = d / "fan48.csv";
  const auto r = run_cli(
      "simulate --scheme fan48 --errors perfect --noise off --duration 4min --start-after 30s --out " +
      q(log));
  EXPECT_EQ(r.code, 0) << r.err;
  return log;
}

TEST(InspectCli, ASimulatedRecordIsSoundAndRunsItsScheme) {
  const TempDir d("inspect_sim");
  const fs::path log = simulate(d);
  const auto r = run_cli("inspect " + q(log) + " --scheme fan48 --json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["schema"], "rinskit.inspection/1");
  EXPECT_EQ(j["sound"], true);
  EXPECT_EQ(j["format"], "csv");
  EXPECT_EQ(j["encoder_angles"], true);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 100.0, 1e-9);
  EXPECT_NEAR(j["duration_s"].get<double>(), 240.0, 1e-6);
  EXPECT_EQ(j["time"]["gaps"], 0);
  // fan48's moves are 90° in 10 s (10°/s, 10°/s²) with 10-s dwells: 10 moves from 30 s to 230 s,
  // the eleventh (230-240 s) still turning at the end (matched or wrong on its cut angle).
  ASSERT_GE(j["turns"].size(), 10u);
  EXPECT_NEAR(j["rests"][0]["end_s"].get<double>(), 30.0, 0.15);
  EXPECT_NEAR(j["turns"][0]["angle_deg"].get<double>(), 90.0, 0.1);
  EXPECT_GE(j["scheme"]["matched"].get<int>(), 10);
  EXPECT_EQ(j["scheme"]["missing"], 0);
}

TEST(InspectCli, FindsAGapInACsvAndExitsWith2) {
  const TempDir d("inspect_gap");
  const fs::path log = simulate(d);
  // Drop 10 records (0.1 s) at about t = 100 s from the CSV.
  std::ifstream in(log);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  size_t first_record = 0;
  while (first_record < lines.size() &&
         (lines[first_record].empty() || lines[first_record][0] == '#' || lines[first_record][0] == 't'))
    ++first_record;
  ASSERT_LT(first_record + 10010, lines.size());
  const fs::path cut = d / "cut.csv";
  std::ofstream out(cut);
  for (size_t i = 0; i < lines.size(); ++i)
    if (i < first_record + 10000 || i >= first_record + 10010) out << lines[i] << '\n';
  out.close();
  const auto r = run_cli("inspect " + q(cut));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 gaps"));
  EXPECT_THAT(r.out, HasSubstr("about 10 records missing"));
  EXPECT_THAT(r.out, HasSubstr("findings above (exit code 2)"));
  // Navigation refuses the same file: the inspector is the tool that reads it anyway.
  EXPECT_NE(run_cli("navigate " + q(cut) + " --init truth").code, 0);
}

TEST(InspectCli, ThePsinsFan48RecordRunsEveryMoveOfFan48) {
  // The record's README: 62 s static, then the 48 moves of `rinskit scheme show fan48`, each in 9 s
  // with 10 s at rest after each.
  const auto r =
      run_cli("inspect " + q(rinskit::test::recording("psins-fan48/imu.bin")) + " --scheme fan48 --json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 97400);
  EXPECT_EQ(j["time"]["stamps"], "explicit");
  EXPECT_EQ(j["time"]["gaps"], 0);
  EXPECT_EQ(j["turns"].size(), 48u);
  EXPECT_NEAR(j["rests"][0]["end_s"].get<double>(), 61.7, 0.3);
  EXPECT_EQ(j["scheme"]["matched"], 48);
  EXPECT_EQ(j["scheme"]["missing"], 0);
  EXPECT_EQ(j["scheme"]["wrong"], 0);
  for (const auto& m : j["scheme"]["moves"]) {
    EXPECT_LT(m["axis_error_deg"].get<double>(), 0.1);
    EXPECT_LT(std::abs(m["angle_error_deg"].get<double>()), 0.1);
  }
  // Told the wrong scheme, it says so.
  const auto wrong =
      run_cli("inspect " + q(rinskit::test::recording("psins-fan48/imu.bin")) + " --scheme cal18");
  EXPECT_EQ(wrong.code, 2) << wrong.out << wrong.err;
}

TEST(InspectCli, TheLaserGyroRecordShakesButRestsThroughout) {
  const auto r = run_cli("inspect " + q(rinskit::test::recording("lasergyro.imu")));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("implicit"));
  EXPECT_THAT(r.out, HasSubstr("1 rests, 0 turns"));
  EXPECT_THAT(r.out, HasSubstr("verdict     sound"));
  const auto j = nlohmann::json::parse(
      run_cli("inspect " + q(rinskit::test::recording("lasergyro.imu")) + " --json").out);
  EXPECT_EQ(j["turns"].size(), 0u);
  EXPECT_EQ(j["spike_count"], 0);
  EXPECT_EQ(j["saturation"].size(), 0u);
}

TEST(InspectCli, BadInputIsAnErrorWithExitCode1) {
  const auto none = run_cli("inspect /nonexistent/x.csv");
  EXPECT_EQ(none.code, 1);
  EXPECT_THAT(none.err, HasSubstr("no such file"));
  const auto scheme =
      run_cli("inspect " + q(rinskit::test::recording("lasergyro.imu")) + " --scheme no-such-scheme");
  EXPECT_EQ(scheme.code, 1);
  EXPECT_THAT(scheme.err, HasSubstr("no-such-scheme"));
}

}  // namespace
