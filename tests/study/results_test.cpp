// study results: the paper's tables beside rinskit's, the summary, the CSVs.
#include "rinskit/study/results.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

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
  EXPECT_EQ(r["schema_version"], pipeline::kSchemaVersion);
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

}  // namespace
}  // namespace rinskit::study
