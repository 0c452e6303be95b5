// rinskit paper --quick: the main job (the built-in study), shortened, writes the whole report.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/sanitized.hpp"

namespace {
using ::testing::HasSubstr;

// Replace `from` (which must be there) by `to` everywhere in `text`.
void replace_all(std::string* text, const std::string& from, const std::string& to) {
  ASSERT_NE(text->find(from), std::string::npos) << from;
  for (std::size_t at = text->find(from); at != std::string::npos; at = text->find(from, at + to.size()))
    text->replace(at, from.size(), to);
}

// The study the test runs: the built-in one (`paper --quick`). The sanitized suite's shortened
// case (support/sanitized.hpp) runs the same study from a copy of data/studies/paper.toml with
// two Monte Carlo runs instead of four and two calibration Monte Carlo runs instead of six,
// the at-sea effect runs (16 of the jobs) over 1 h instead of the quick 2 h, and the shorter
// navigation and re-calibration runs below: every job, section and table is still there,
// checked below the same way.
std::string paper_study(const rinskit::test::TempDir& d) {
  if (!rinskit::test::sanitized_run()) return "paper --quick";
  const std::string data = std::string(RINSKIT_SOURCE_DIR) + "/data";
  std::string toml = rinskit::test::read_file(data + "/studies/paper.toml");
  replace_all(&toml, "\nquick_runs = 6\n", "\nquick_runs = 2\n");
  replace_all(&toml, "\neffect_duration = \"2 d\"\n", "\neffect_duration = \"1 h\"\n");
  // The navigation runs (navigation, dwell sweep, error terms, Monte Carlo, calibrate-then-
  // navigate) over 2 h instead of the quick 6 h, and the re-calibration over 4 h instead of 8 h
  // (its step at 2 h, the window 1 h later for 30 min): under the sanitizers these were over half
  // of the study's job time, and no assertion below reads their length.
  replace_all(&toml, "[quick]\nduration = \"6 h\"\nruns = 4\n", "[quick]\nduration = \"2 h\"\nruns = 2\n");
  replace_all(&toml, "\nquick_duration = \"8 h\"\n", "\nquick_duration = \"4 h\"\n");
  // The recordings, named relative to the data folder for the built-in study.
  replace_all(&toml, "\"recordings/", "\"" + data + "/recordings/");
  std::ofstream(d / "paper.toml") << toml;
  return "study '" + d / "paper.toml" + "' --quick";
}

TEST(PaperCli, QuickRunWritesEverySection) {
  rinskit::test::TempDir d("paper");
  const std::string study = paper_study(d);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const auto r = rinskit::test::run_cli(study + " --jobs 2 --out " + d / "out");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(rinskit::test::read_file(d / "out/results.json"));
  for (const char* t : {"table2", "eq9", "table3", "table4", "table5", "fig4", "table7", "table7_duration"})
    EXPECT_TRUE(j["tables"].contains(t)) << t;
  for (const char* s : {"dwell_sweep", "error_terms", "monte_carlo", "real_data", "noise", "calibration_monte_carlo",
                        "calibrate_navigate", "recalibration", "psins_record", "at_sea"})
    EXPECT_TRUE(j["sections"].contains(s)) << s;
  EXPECT_EQ(j["sections"]["at_sea"]["rows"].size(), 2u);  // yuan16 and fan48, three modes each
  // The summary carries the voyage's figures for the schemes that voyage, and nulls elsewhere.
  for (const auto& row : j["summary"]["rows"]) {
    const std::string n = row["scheme"].get<std::string>();
    const bool sails = n == "yuan16" || n == "fan48";
    for (const char* k : {"at_sea_inertial_nmi", "at_sea_damped_nmi", "at_sea_gnss_m", "at_sea_gnss_error_to_sigma"})
      EXPECT_EQ(row[k].is_number(), sails) << n << " " << k << " " << row[k].dump();
    if (sails) {
      EXPECT_GT(row["at_sea_inertial_nmi"].get<double>(), 0.0) << n;
      EXPECT_LT(row["at_sea_gnss_m"].get<double>(), 1852.0 * row["at_sea_inertial_nmi"].get<double>()) << n;
    }
  }
  // Calibration at sea: three schemes × the two quick durations, every parameter's error and 1σ
  // at sea and on the bench finite, and the re-calibration at sea's stepped states.
  {
    const auto& t = j["tables"]["calibration_at_sea"];
    ASSERT_EQ(t["rows"].size(), 6u) << t.dump().substr(0, 400);
    for (const auto& row : t["rows"]) {
      ASSERT_EQ(row["parameters"].size(), 21u) << row["sea_job"];
      for (const auto& p : row["parameters"])
        for (const char* side : {"sea", "bench"})
          for (const char* k : {"estimate", "error", "sigma"})
            EXPECT_TRUE(p[side][k].is_number() && std::isfinite(p[side][k].get<double>()))
                << row["sea_job"] << " " << p["name"] << " " << side << " " << k;
      EXPECT_GT(row["sigma_ratio_sea_to_bench"]["geometric_mean"].get<double>(), 0.0);
    }
    const auto& rc = t["recalibration"];
    ASSERT_EQ(rc["stepped"].size(), 4u) << rc.dump().substr(0, 400);
    for (const auto& x : rc["stepped"]) EXPECT_TRUE(std::isfinite(x["tracked_sigma"].get<double>())) << x["name"];
    EXPECT_TRUE(rc["tracks"]["lab"]["coast"]["max_horizontal_position_error_m"].is_number());
    for (const auto& row : j["summary"]["rows"]) {
      const bool calibrated = row["scheme"] != "none";
      EXPECT_EQ(row["calibration_at_sea_sigma_ratio"].is_number(), calibrated) << row["scheme"];
      EXPECT_EQ(row["calibration_at_sea_worst_z"].is_number(), calibrated) << row["scheme"];
    }
  }
  EXPECT_EQ(j["tables"]["table7"]["status"], "done");
  // Noise free, both schemes recover every injected parameter within 1% (fan48 0.5%).
  ASSERT_EQ(j["tables"]["table7_noise_free"]["rows"].size(), 2u);
  for (const auto& row : j["tables"]["table7_noise_free"]["rows"])
    EXPECT_TRUE(row["within_limit"].get<bool>()) << row.dump();
  EXPECT_EQ(j["sections"]["calibrate_navigate"]["rows"].size(), 3u);  // the paper's (a), (b), (c)
  EXPECT_TRUE(j["sections"]["psins_record"]["rows"][0]["closer_in_every_group"].get<bool>());
  for (const auto& job : j["jobs"]) EXPECT_NE(job["status"], "failed") << job["id"] << ": " << job.value("error", "");
  // The real recording is in the repository (data/recordings/), so that section is never skipped.
  EXPECT_EQ(j["sections"]["real_data"]["rows"].size(), 2u);
  EXPECT_EQ(j["sections"]["noise"]["rows"].size(), 6u);  // its six channels
  // Table 3's means and Table 4's columns as the paper prints them.
  EXPECT_TRUE(j["tables"]["table3"]["matches"].get<bool>());
  EXPECT_TRUE(j["tables"]["table4"]["matches"].get<bool>());
  // NOTES.md: Table 5 reproduced "to about 1.5%" (measured 1.53%, k = 30).
  EXPECT_LT(j["tables"]["table5"]["worst_fan48_percent"].get<double>(), 2.0);
  const std::string html = rinskit::test::read_file(d / "out/report.html");
  for (const char* section : {"id=\"summary\"", "Table 2", "Eq. (9)", "Table 3", "design principles", "Fig. 3",
                              "Table 4", "Table 5", "Fig. 4", "dwell sweep", "One error source", "Monte Carlo",
                              "Real data", "id=\"noise\"", "Noise of the real recording", "href=\"#noise\"",
                              "Table 7", "Fig. 8", "id=\"sigma-duration\"", "id=\"calibration-mc\"",
                              "id=\"calibration-nees\"", "id=\"calibrate-navigate\"", "Fig. 6-7", "id=\"recalibration\"",
                              "id=\"psins-record\"", "id=\"at-sea\"", "id=\"at-sea-modulation\"",
                              "id=\"calibration-at-sea\"", "id=\"sea-recalibration-states\"", "Calibration at a glance", "id=\"errata\"", "id=\"job-list\""})
    EXPECT_THAT(html, HasSubstr(section));
  EXPECT_THAT(r.out, HasSubstr("report: "));
}

}  // namespace
