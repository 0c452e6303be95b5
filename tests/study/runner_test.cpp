// study runner: each job saved as it finishes; a study stopped part-way and resumed gives the
// same results.json as one run straight through, on one thread or several.
#include "rinskit/study/runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "rinskit/io/errors.hpp"
#include "rinskit/study/results.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::study {
namespace {

const char* kStudy = R"(schemes = ["yuan16", "fan48"]
sections = ["modulation", "navigation", "monte_carlo", "calibrate_navigate"]
[navigation]
duration = "20 min"
series_interval = "60 s"
[monte_carlo]
runs = 3
)";

std::string results_text(const StudyConfig& s, const std::vector<Json>& specs, const JobStore& store) {
  return assemble_results(s, false, load_records(specs, store)).dump();
}

TEST(Runner, ResumedAfterAStopGivesTheSameResults) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(kStudy, d / "s.toml");
  const std::vector<Json> specs = plan_study(s, false);
  ASSERT_EQ(specs.size(), 2u + 2u + 6u + 3u);

  const JobStore straight(d / "straight");
  RunOptions o;
  o.jobs = 2;
  std::size_t reported = 0;
  o.progress = [&](const StudyProgress& p) { reported = p.done; };
  const std::vector<JobRecord> rec = run_jobs(specs, straight, o);
  EXPECT_EQ(reported, specs.size());
  EXPECT_EQ(pending_jobs(specs, straight).size(), 3u);  // calibrate-then-navigate is not available yet
  for (const auto& r : rec) {
    if (r.spec["type"] != "calibrate_navigate") continue;
    EXPECT_THAT(r.error, ::testing::HasSubstr("not available yet"));
  }
  const std::string a = results_text(s, specs, straight);

  // Stopped after four jobs, then resumed on one thread.
  const JobStore resumed(d / "resumed");
  std::atomic<int> finished{0};
  RunOptions stop;
  stop.jobs = 1;
  stop.progress = [&](const StudyProgress&) { ++finished; };
  stop.keep_going = [&] { return finished < 4; };
  EXPECT_THROW(run_jobs(specs, resumed, stop), pipeline::Cancelled);
  const std::size_t left = pending_jobs(specs, resumed).size();
  EXPECT_GE(left, specs.size() - 5);
  EXPECT_LT(left, specs.size());
  RunOptions again;
  again.jobs = 1;
  StudyProgress last;
  again.progress = [&](const StudyProgress& p) { last = p; };
  run_jobs(specs, resumed, again);
  EXPECT_EQ(last.resumed, specs.size() - left);
  EXPECT_EQ(results_text(s, specs, resumed), a);
}

TEST(Runner, AChangedSpecRunsAgainAndAnUnwritableFolderIsNamed) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(kStudy, d / "s.toml");
  std::vector<Json> specs = plan_study(s, false);
  specs.resize(1);  // modulation/yuan16
  const JobStore store(d / "out");
  run_jobs(specs, store, {});
  EXPECT_TRUE(store.find(specs[0]));
  EXPECT_TRUE(std::filesystem::exists(store.path_of("modulation/yuan16")));
  specs[0]["track_interval_s"] = 2.0;
  EXPECT_FALSE(store.find(specs[0]));
  // A corrupt record is run again rather than trusted.
  std::ofstream(store.path_of("modulation/yuan16")) << "{\"spec\":";
  EXPECT_FALSE(store.find(specs[0]));
  std::ofstream(d / "file") << "x";
  EXPECT_THAT([&] { JobStore bad(d / "file/out"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("cannot create the output folder")));
}

}  // namespace
}  // namespace rinskit::study
