// study files: the built-in study, the plan, and bad input caught before any job runs.
#include "rinskit/study/study.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "rinskit/io/errors.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::study {
namespace {
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Study, TheBuiltInStudyIsThePapersEvaluation) {
  const StudyConfig s = load_study("paper");
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.schemes, (std::vector<std::string>{"none", "yuan16", "fan48", "cal18"}));
  EXPECT_DOUBLE_EQ(s.duration, 3 * 86400.0);
  EXPECT_EQ(s.runs, 20);
  const std::vector<Json> full = plan_study(s, false);
  const std::vector<Json> quick = plan_study(s, true);
  EXPECT_EQ(full.size(), quick.size() + 2 * (20 - 4));  // fewer Monte Carlo seeds
  std::set<std::string> ids;
  for (const Json& j : full) EXPECT_TRUE(ids.insert(j["id"].get<std::string>()).second) << j["id"];
  for (const char* id : {"modulation/fan48-table3", "paper/table5-fan48", "navigation/yuan16", "dwell/fan48/300s",
                         "terms/none/accel.bias", "monte_carlo/fan48/seed-20", "misalignment/yuan16",
                         "observability/cal18", "calibration/fan48", "calibrate_navigate/cal18-fan48"})
    EXPECT_TRUE(ids.count(id)) << id;
  for (const Json& j : quick) {
    if (j["type"] != "navigation") continue;
    EXPECT_DOUBLE_EQ(j["run"]["duration_s"].get<double>(), 6 * 3600.0) << j["id"];
  }
}

TEST(Study, BadFieldsNameFileLineAndField) {
  struct Case {
    const char* text;
    const char* want;
  };
  for (const Case& c : {
           Case{"schemes = [\"fan48\"]\nsections = [\"navigaton\"]\n", "study.toml:2: field 'sections[0]': unknown section 'navigaton'"},
           Case{"schemes = [\"fan48\"]\n[navigation]\nduration = 3\n", "study.toml:3: field 'navigation.duration'"},
           Case{"schemes = [\"fan48\"]\ncolour = 1\n", "field 'colour': unknown key"},
           Case{"schemes = []\n", "field 'schemes': name at least one candidate scheme"},
           Case{"schemes = [\"fan48\"]\n[monte_carlo]\nruns = 0\n", "field 'monte_carlo.runs': expected a whole number >= 1"},
           // The plan held a job per run: 2e9 runs took all memory (fuzz/regressions/study/).
           Case{"schemes = [\"fan48\"]\n[monte_carlo]\nruns = 2000000000\n",
                "study.toml:3: field 'monte_carlo.runs': expected a whole number <= 100000"},
           Case{"schemes = [\"fan48\"]\n[error_terms]\nterms = [\"gyro.bais\"]\n", "field 'error_terms.terms[0]'"},
           Case{"schemes = [\"fan48\"]\n[navigation]\nseries_interval = \"0.001 s\"\nrate = \"100 Hz\"\n",
                "field 'navigation.series_interval'"},
       })
    EXPECT_THAT([&] { parse_study(c.text, "study.toml"); }, ThrowsMessage<io::InputError>(HasSubstr(c.want))) << c.text;
}

TEST(Study, UnknownSchemesAndMissingRecordsFailBeforeAnyJob) {
  test::TempDir d("study");
  std::ofstream(d / "s.toml") << "schemes = [\"nonesuch\"]\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "s.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("nonesuch")));
  std::ofstream(d / "r.toml") << "schemes = [\"fan48\"]\n[real_data]\nrecords = [\"missing.imu\"]\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "r.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("missing.imu: no such file")));
  // A timing the scheme cannot run names the override.
  std::ofstream(d / "t.toml") << "schemes = [\"fan48\"]\n[timing]\ndwell = \"-5 s\"\n";
  EXPECT_THAT([&] { plan_study(load_study(d / "t.toml"), true); },
              ThrowsMessage<io::InputError>(HasSubstr("dwell")));
  EXPECT_THAT([] { load_study("no-such-study"); }, ThrowsMessage<io::InputError>(HasSubstr("no-such-study")));
}

TEST(Study, FilesResolveRelativePathsAndDefaultSections) {
  test::TempDir d("study");
  std::ofstream(d / "s.toml") << "schemes = [\"fan48\", \"my.toml\"]\n";
  const StudyConfig s = parse_study("schemes = [\"fan48\", \"my.toml\"]\n", d / "s.toml");
  EXPECT_EQ(s.schemes[1], d / "my.toml");
  EXPECT_EQ(s.name, "s");
  // Without "sections" every section runs but the paper's own comparisons.
  EXPECT_EQ(std::count(s.sections.begin(), s.sections.end(), "paper"), 0);
  EXPECT_EQ(s.sections.size(), std::size(kSections) - 1);
}

}  // namespace
}  // namespace rinskit::study
