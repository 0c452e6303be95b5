// study results: the paper's tables beside rinskit's, the summary, the CSVs.
#include "rinskit/study/results.hpp"
#include "rinskit/version.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "rinskit/io/errors.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::study {
namespace {

TEST(Results, PaperValuesCarryTheTablesAndErrata) {
  const Json p = paper_values();
  EXPECT_EQ(p["table4"]["fan48"], Json::parse("[12, 17, 23, 29, 30, 30, 30]"));
  EXPECT_EQ(p["table7"]["parameters"].size(), 21u);
  EXPECT_EQ(p["table7"]["actual"].size(), 21u);
  bool row10 = false;
  for (const auto& e : p["errata"]) row10 = row10 || e["id"] == "table2-row10";
  EXPECT_TRUE(row10);
}

TEST(Results, Table4And3MatchThePaperAndTheSummaryHasEveryScheme) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(R"(schemes = ["yuan16", "fan48", "cal18"]
sections = ["modulation", "observability", "misalignment", "paper"]
[observability]
sequences = 18
[misalignment]
duration = "10 min"
)", d / "s.toml");
  const std::vector<Json> specs = plan_study(s, true);
  const JobStore store(d / "out");
  const Json r = write_results(s, true, run_jobs(specs, store, {}), store);
  EXPECT_EQ(r["schema"], "rinskit.study-results/2");
  EXPECT_EQ(r["rinskit_version"], kVersion);
  EXPECT_TRUE(r["tables"]["table4"]["matches"].get<bool>());
  EXPECT_TRUE(r["tables"]["table3"]["matches"].get<bool>());
  EXPECT_EQ(r["tables"]["table2"]["rows"].size(), 48u);
  ASSERT_EQ(r["summary"]["rows"].size(), 3u);
  EXPECT_EQ(r["summary"]["rows"][1]["principles_held"], 6);
  EXPECT_EQ(r["summary"]["rows"][1]["final_rank"], 30);
  EXPECT_LT(r["summary"]["rows"][1]["max_abs_phi_N_arcsec"].get<double>(),
            r["summary"]["rows"][0]["max_abs_phi_N_arcsec"].get<double>());  // Fig. 3's claim
  EXPECT_TRUE(std::filesystem::exists(d / "out/csv/misalignment_fan48.csv"));
  EXPECT_TRUE(std::filesystem::exists(d / "out/csv/modulation_fan48-drift-track.csv"));
  EXPECT_TRUE(std::filesystem::exists(d / "out/results.json"));
  EXPECT_TRUE(std::filesystem::exists(d / "out/timings.json"));
}

// The navigation Monte Carlo's section reads every seed of its jobs (several seeds a job), and a
// job that failed counts each of its seeds as failed.
TEST(Results, MonteCarloRowsHaveEverySeedOfTheirJobs) {
  StudyConfig s;
  s.sections = {"monte_carlo"};
  auto run = [](double dv_e, double metres) {
    return Json{{"max_abs_velocity_error_mps", {{"E", dv_e}, {"N", 0.5 * dv_e}, {"U", 0.0}}},
                {"max_horizontal_position_error_nmi", metres / 1852.0},
                {"max_horizontal_position_error_m", metres}};
  };
  std::vector<JobRecord> records(3);
  records[0].spec = {{"id", "monte_carlo/fan48/seeds-1-2"}, {"type", "navigation_monte_carlo"}, {"seeds", {1, 2}}};
  records[0].result = Json{{"seeds", {1, 2}}, {"runs", {run(1.0, 1852.0), run(3.0, 3 * 1852.0)}}};
  records[1].spec = {{"id", "monte_carlo/yuan16/seeds-1-3"}, {"type", "navigation_monte_carlo"}, {"seeds", {1, 2, 3}}};
  records[1].error = "cancelled";
  records[2].spec = {{"id", "monte_carlo/fan48/seeds-3-3"}, {"type", "navigation_monte_carlo"}, {"seeds", {3}}};
  records[2].result = Json{{"seeds", {3}}, {"runs", {run(2.0, 2 * 1852.0)}}};
  const Json r = assemble_results(s, false, records);
  const Json& rows = r["sections"]["monte_carlo"]["rows"];
  ASSERT_EQ(rows.size(), 2u) << rows.dump();
  EXPECT_EQ(rows[0]["scheme"], "fan48");
  EXPECT_EQ(rows[0]["runs"], 3);
  EXPECT_EQ(rows[0]["failed"], 0);
  EXPECT_DOUBLE_EQ(rows[0]["max_position_nmi"]["mean"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(rows[0]["max_abs_dv_e_mps"]["mean"].get<double>(), 2.0);
  EXPECT_EQ(rows[1]["scheme"], "yuan16");
  EXPECT_EQ(rows[1]["runs"], 0);
  EXPECT_EQ(rows[1]["failed"], 3);
}

// Every calibration section, shortened: Table 7 beside the paper's columns, the 1σ against the
// duration, the Monte Carlo with its NEES bounds, the experiments (a)-(c), the re-calibration and
// the PSINS record.
TEST(Results, TheCalibrationSectionsCarryTheirTables) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(R"(schemes = ["fan48", "cal18"]
sections = ["calibration", "calibration_monte_carlo", "calibrate_navigate", "recalibration", "psins_record"]
[site]
latitude = "34 deg"
[navigation]
duration = "30 min"
[calibration]
static_start = "2 min"
duration = "10 min"
durations = ["5 min", "10 min"]
[calibration_monte_carlo]
schemes = ["fan48"]
runs = 2
[calibrate_navigate]
pairs = [["cal18", "fan48"]]
[recalibration]
duration = "1 h"
change_at = "10 min"
delay = "5 min"
window = "20 min"
[psins_record]
record = ")" + std::string(RINSKIT_SOURCE_DIR) + R"(/data/recordings/psins-fan48"
latitude = "34 deg"
longitude = "108.9 deg"
height = "380 m"
)", d / "s.toml");
  const std::vector<Json> specs = plan_study(s, false);
  const JobStore store(d / "out");
  const Json r = write_results(s, false, run_jobs(specs, store, {}), store);
  for (const auto& j : r["jobs"]) EXPECT_EQ(j["status"], "done") << j["id"] << ": " << j.value("error", "");

  const Json& t7 = r["tables"]["table7"];
  EXPECT_EQ(t7["status"], "done");
  ASSERT_EQ(t7["rows"].size(), 21u);
  EXPECT_EQ(t7["columns"].size(), t7["rows"][0].size());
  EXPECT_EQ(t7["rows"][0][0], "eps_x");
  EXPECT_DOUBLE_EQ(t7["rows"][0][4].get<double>(), 0.0086);  // the paper's 18-sequence column
  EXPECT_EQ(t7["sigma_ratio_fan48_to_cal18"]["parameters"], 21);
  EXPECT_TRUE(t7["worst_error_over_sigma"].contains("fan48"));
  EXPECT_DOUBLE_EQ(t7["duration_s"].get<double>(), 600.0);

  // Noise free, one row per scheme with its worst relative error (the limit is checked on the
  // built-in study's 1-h records, PaperCli).
  const Json& nf = r["tables"]["table7_noise_free"]["rows"];
  ASSERT_EQ(nf.size(), 2u);
  EXPECT_EQ(nf[0]["scheme"], "fan48");
  EXPECT_DOUBLE_EQ(nf[0]["limit_percent"].get<double>(), 0.5);
  EXPECT_GT(nf[1]["worst_relative_error_percent"].get<double>(), 0.0);

  const Json& td = r["tables"]["table7_duration"];
  EXPECT_EQ(td["durations_s"], Json::parse("[300.0, 600.0]"));
  EXPECT_EQ(td["rows"].size(), 21u);
  EXPECT_EQ(td["columns"].size(), td["rows"][0].size());
  for (const char* sch : {"fan48", "cal18"}) {
    // 1σ falls with the duration, about as 1/√T, and the paper's accuracy needs longer.
    EXPECT_GT(td["hours_needed"][sch]["median_h"].get<double>(), 600.0 / 3600.0) << sch;
  }
  EXPECT_TRUE(td["sigma_ratio_fan48_to_cal18"].contains("10 min"));

  const Json& mc = r["sections"]["calibration_monte_carlo"]["rows"][0];
  EXPECT_EQ(mc["scheme"], "fan48");
  EXPECT_EQ(mc["runs"], 2);
  EXPECT_LT(mc["nees_low_95"].get<double>(), mc["nees_high_95"].get<double>());
  EXPECT_EQ(mc["states"].size(), 21u);
  EXPECT_THAT(mc["summary"].get<std::string>(), ::testing::HasSubstr("mean NEES of the 21 sensor states"));

  const Json& cn = r["sections"]["calibrate_navigate"]["rows"][0];
  EXPECT_EQ(cn["experiment"], "b");
  EXPECT_LT(cn["position_ratio"].get<double>(), 1.0);  // calibrated beats uncalibrated

  const Json& rc = r["sections"]["recalibration"]["rows"][0];
  for (const char* k : {"A", "B", "C"}) EXPECT_TRUE(rc[k].contains("max_position_nmi")) << k;

  const Json& ps = r["sections"]["psins_record"]["rows"][0];
  EXPECT_EQ(ps["groups"].size(), 9u);
  EXPECT_TRUE(ps["closer_in_every_group"].get<bool>());
  EXPECT_DOUBLE_EQ(ps["psins_seconds"].get<double>(), 264.0);

  bool ratio = false;
  for (const auto& row : r["summary"]["rows"]) ratio = ratio || row["calibration_sigma_ratio"].is_number();
  EXPECT_TRUE(ratio);
  EXPECT_TRUE(std::filesystem::exists(d / "out/csv/recalibration_fan48.csv"));
  EXPECT_TRUE(std::filesystem::exists(d / "out/csv/calibration_fan48.csv"));
}

// The noise section: one allan job per real record, a row per channel beside Table 6.
TEST(Results, TheNoiseSectionComparesTheRecordWithTable6) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(R"(schemes = ["fan48"]
sections = ["noise"]
[real_data]
records = [")" + std::string(RINSKIT_SOURCE_DIR) + R"(/data/recordings/lasergyro.imu"]
[noise]
points_per_decade = 10
)", d / "s.toml");
  const std::vector<Json> specs = plan_study(s, true);
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_EQ(specs[0]["id"], "allan/lasergyro");
  EXPECT_EQ(specs[0]["type"], "allan");
  EXPECT_EQ(specs[0]["points_per_decade"], 10);
  const JobStore store(d / "out");
  const Json r = write_results(s, true, run_jobs(specs, store, {}), store);
  EXPECT_EQ(r["study"]["noise"]["points_per_decade"], 10);
  const Json& rows = r["sections"]["noise"]["rows"];
  ASSERT_EQ(rows.size(), 6u);
  const char* channels[] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  for (int k = 0; k < 6; ++k) {
    const Json& row = rows[static_cast<size_t>(k)];
    EXPECT_EQ(row["record"], "lasergyro.imu");
    EXPECT_EQ(row["channel"], channels[k]);
    EXPECT_NEAR(row["reference"].get<double>(), k < 3 ? 0.002 : 5.0, 1e-12);
    EXPECT_EQ(row["reference_errors"], "fan2021-table6");
    EXPECT_EQ(row["terms"].size(), 5u);  // every term, null where not identifiable
    EXPECT_GT(row["tau_max_s"].get<double>(), 150.0);
    if (row["fitted"].is_null())
      EXPECT_THAT(row["finding"].get<std::string>(), ::testing::HasSubstr("no vrw from this record (not identifiable"));
    else
      EXPECT_THAT(row["finding"].get<std::string>(), ::testing::HasSubstr("is an upper bound"));
  }
  EXPECT_EQ(rows[0]["unit"], "deg/sqrt(h)");
  EXPECT_EQ(rows[3]["unit"], "ug/sqrt(Hz)");
  EXPECT_TRUE(rows[0]["terms"]["rrw"].is_null());
  EXPECT_EQ(rows[0]["terms"]["arw"], rows[0]["fitted"]);
  EXPECT_NEAR(rows[0]["ratio"].get<double>(), 0.0753 / 0.002, 0.05);

  // Without records the section plans nothing (as real_data); a missing record fails before any job.
  EXPECT_TRUE(plan_study(parse_study("schemes = [\"fan48\"]\nsections = [\"noise\"]\n", d / "t.toml"), true).empty());
  EXPECT_THAT([&] {
    plan_study(parse_study("schemes = [\"fan48\"]\nsections = [\"noise\"]\n[real_data]\nrecords = [\"gone.imu\"]\n",
                           d / "v.toml"),
               true);
  }, ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("gone.imu: no such file")));
  EXPECT_THROW(parse_study("schemes = [\"fan48\"]\n[noise]\npoints = 3\n", d / "u.toml"), io::InputError);
}

}  // namespace
}  // namespace rinskit::study
