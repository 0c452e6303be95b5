// rinskit run: the streaming simulate-align-navigate pipeline, in shortened runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"

namespace {
using nlohmann::json;
using rinskit::test::run_cli;
using rinskit::test::TempDir;
using ::testing::HasSubstr;

json run_summary(const TempDir& d, const std::string& name, const std::string& args) {
  const std::string s = d / (name + ".json");
  const auto r = run_cli("run " + args + " --summary " + s);
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(rinskit::test::read_file(s));
}

TEST(RunCli, SummaryHoldsTheDocumentedKeys) {
  TempDir d("run_keys");
  const auto r = run_cli("run --scheme fan48 --errors perfect --duration 20min --init truth --out " + d / "out");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(rinskit::test::read_file(d / "out/summary.json"));
  for (const char* k : {"E", "N", "U"}) EXPECT_TRUE(j["max_abs_velocity_error_mps"].contains(k)) << k;
  for (const char* k : {"max_horizontal_position_error_m", "max_horizontal_position_error_nmi",
                        "final_horizontal_position_error_m", "max_attitude_error_arcsec", "duration_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 1200.0);
  EXPECT_TRUE(std::filesystem::exists(d / "out/nav.csv"));
}

TEST(RunCli, PerfectImuIsExactStaticAndRotating) {
  // Shortened version of the 3-day figures in docs/navigation.md (2 h instead of 3 d).
  TempDir d("run_perfect");
  const json st = run_summary(d, "static", "--scheme none --errors perfect --duration 2h --init truth");
  EXPECT_LT(st["max_horizontal_position_error_m"].get<double>(), 1e-3);
  EXPECT_LT(st["max_attitude_error_arcsec"].get<double>(), 1e-5);
  const json rot = run_summary(d, "fan48", "--scheme fan48 --errors perfect --duration 2h --init truth");
  EXPECT_LT(rot["max_horizontal_position_error_m"].get<double>(), 5e-3);
  EXPECT_LT(rot["max_attitude_error_arcsec"].get<double>(), 1e-4);
  const json sway = run_summary(d, "sway", "--scheme yuan16 --errors perfect --duration 30min --init truth "
                                           "--sway-pitch 2deg,9s --sway-roll 3deg,11s --sway-heading 1deg,15s");
  EXPECT_LT(sway["max_horizontal_position_error_m"].get<double>(), 5e-3);
}

TEST(RunCli, ModulationBeatsStrapdownAndFan48BeatsYuan16) {
  // Fig. 4 in 6 h: Table 6's errors without noise, from the true attitude.
  TempDir d("run_fig4");
  const std::string common = " --errors fan2021-table6 --noise off --duration 6h --latitude 34 --init truth";
  const double none = run_summary(d, "none", "--scheme none" + common)["max_horizontal_position_error_nmi"];
  const double y16 = run_summary(d, "y16", "--scheme yuan16" + common)["max_horizontal_position_error_nmi"];
  const double f48 = run_summary(d, "f48", "--scheme fan48" + common)["max_horizontal_position_error_nmi"];
  EXPECT_LT(f48, y16);
  EXPECT_LT(3 * y16, none);
  // yuan16's maximum position error is the paper's 0.69 nmi already within the first Schuler swings.
  EXPECT_NEAR(y16, 0.69, 0.03);
}

TEST(RunCli, SameSeedReproducesAndAlignmentReports) {
  TempDir d("run_seed");
  const std::string a = "--scheme fan48 --duration 20min --seed 7 --init align";
  const json j1 = run_summary(d, "a", a);
  const json j2 = run_summary(d, "b", a);
  EXPECT_EQ(j1["max_horizontal_position_error_m"].get<double>(), j2["max_horizontal_position_error_m"].get<double>());
  EXPECT_EQ(j1["alignment"]["heading_deg"].get<double>(), j2["alignment"]["heading_deg"].get<double>());
  const json j3 = run_summary(d, "c", "--scheme fan48 --duration 20min --seed 8 --init align");
  EXPECT_NE(j1["max_horizontal_position_error_m"].get<double>(), j3["max_horizontal_position_error_m"].get<double>());
  // A perfect IMU aligns to the truth within its 1σ.
  const json p = run_summary(d, "p", "--scheme none --errors perfect --duration 10min --init align --heading 30");
  const json& al = p["alignment"];
  EXPECT_NEAR(al["heading_deg"].get<double>(), 30.0, 3 * al["sigma_heading_deg"].get<double>());
  EXPECT_LT(std::abs(al["error_pitch_arcsec"].get<double>()), 3 * 3600 * al["sigma_pitch_deg"].get<double>());
}

// A new user's run aligns as it should: the turntable rests for the alignment by default; a
// turning alignment is chosen by hand and the command says what it costs.
TEST(RunCli, TheDefaultAlignmentParksTheTurntable) {
  TempDir d("run_park");
  const std::string common = "run --scheme fan48 --errors fan2021-table6 --duration 1h --json";
  const auto parked = run_cli(common);
  const auto turning = run_cli(common + " --start-after 0s");
  ASSERT_EQ(parked.code, 0) << parked.err;
  ASSERT_EQ(turning.code, 0) << turning.err;
  EXPECT_THAT(parked.err, HasSubstr("the turntable rests for the 300 s alignment"));
  EXPECT_THAT(turning.err, HasSubstr("warning: the turntable turns during the alignment"));
  const double e_parked = json::parse(parked.out)["max_attitude_error_arcsec"].get<double>();
  const double e_turning = json::parse(turning.out)["max_attitude_error_arcsec"].get<double>();
  EXPECT_LT(3.0 * e_parked, e_turning) << e_parked << " arcsec parked, " << e_turning << " arcsec turning";
}

// --monte-carlo N: the seeds side by side, each bit for bit its own run (the same numbers in the
// document as `run --seed K`), and the statistics over them.
TEST(RunCli, MonteCarloRunsAreTheSeedsRunsAndTheirStatistics) {
  TempDir d("run_mc");
  const std::string args = "--scheme yuan16 --duration 30min --init truth";
  const json mc = run_summary(d, "mc", args + " --monte-carlo 3 --seed 5");
  EXPECT_EQ(mc["schema"], "rinskit.run-monte-carlo/1");
  EXPECT_EQ(mc["seeds"], json({5, 6, 7}));
  ASSERT_EQ(mc["runs"].size(), 3u);
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const json one = run_summary(d, "one" + std::to_string(k), args + " --seed " + std::to_string(5 + k));
    const json& r = mc["runs"][k];
    EXPECT_EQ(r["seed"], 5 + k);
    for (const char* key : {"max_horizontal_position_error_m", "final_horizontal_position_error_m",
                            "max_attitude_error_arcsec", "max_abs_velocity_error_mps"})
      EXPECT_EQ(r[key], one[key]) << key << " seed " << 5 + k;
    sum += r["max_horizontal_position_error_nmi"].get<double>();
  }
  const json& p = mc["statistics"]["max_horizontal_position_error_nmi"];
  EXPECT_DOUBLE_EQ(p["mean"].get<double>(), sum / 3.0);
  EXPECT_GT(p["sd"].get<double>(), 0.0);
  EXPECT_LE(p["min"].get<double>(), p["mean"].get<double>());
  EXPECT_EQ(p["n"], 3);
  const auto line = run_cli("run " + args + " --monte-carlo 2");
  ASSERT_EQ(line.code, 0) << line.err;
  EXPECT_THAT(line.out, HasSubstr("2 seeds from 1: max position error"));
  const auto bad = run_cli("run " + args + " --monte-carlo 1");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("'--monte-carlo': expected 2 to 100000 seeds, got 1"));
}

TEST(RunCli, BadInputIsOneLine) {
  TempDir d("run_bad");
  for (const auto& [args, want] : std::vector<std::pair<std::string, std::string>>{
           {"--duration 1min --align-length 2min", "field '--align-length'"},
           {"--duration 1h --output-rate '3 Hz'", "field '--output-rate'"},
           {"--duration 1h --frame XYZ", "field '--frame'"},
           {"--duration 1h --scheme nonesuch", "nonesuch"},
           {"--duration 1", "field '--duration'"},
       }) {
    const auto r = run_cli("run " + args + " --out " + d / "o");
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_THAT(r.err, HasSubstr(want)) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d / "o/nav.csv")) << args;
  }
}

}  // namespace
