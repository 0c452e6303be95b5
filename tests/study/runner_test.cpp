// study runner: each job saved as it finishes; a study stopped part-way and resumed gives the
// same results.json as one run straight through, on one thread or several.
#include "rinskit/study/runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>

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
[calibration]
static_start = "2 min"
duration = "10 min"
[calibrate_navigate]
pairs = [["fan48", "fan48"]]
)";

std::string results_text(const StudyConfig& s, const std::vector<Json>& specs, const JobStore& store) {
  return assemble_results(s, false, load_records(specs, store)).dump();
}

TEST(Runner, ResumedAfterAStopGivesTheSameResults) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(kStudy, d / "s.toml");
  const std::vector<Json> specs = plan_study(s, false);
  ASSERT_EQ(specs.size(), 2u + 2u + 2u + 1u);  // the 3 Monte Carlo seeds of a scheme in one job

  const JobStore straight(d / "straight");
  RunOptions o;
  o.jobs = 2;
  std::size_t reported = 0;
  o.progress = [&](const StudyProgress& p) { reported = p.done; };
  const std::vector<JobRecord> rec = run_jobs(specs, straight, o);
  EXPECT_EQ(reported, specs.size());
  EXPECT_EQ(pending_jobs(specs, straight).size(), 0u);
  for (const auto& r : rec) EXPECT_TRUE(r.result.has_value()) << r.spec["id"] << ": " << r.error;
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

// A job saved by another rinskit (another version, or the old record schema without one) is
// not reused: the store says it is stale, the run computes it again and says so.
TEST(Runner, AJobOfAnotherVersionIsRecomputed) {
  test::TempDir d("study");
  const StudyConfig s = parse_study(kStudy, d / "s.toml");
  std::vector<Json> specs = plan_study(s, false);
  specs.resize(1);  // modulation/yuan16
  const JobStore store(d / "out");
  run_jobs(specs, store, {});
  ASSERT_TRUE(store.find(specs[0]));
  EXPECT_FALSE(store.stale(specs[0]));
  auto rewrite = [&](const std::function<void(Json&)>& change) {
    std::ifstream in(store.path_of("modulation/yuan16"));
    Json j = Json::parse(in);
    in.close();
    change(j);
    std::ofstream(store.path_of("modulation/yuan16")) << j.dump();
  };
  EXPECT_EQ(Json::parse(std::ifstream(store.path_of("modulation/yuan16")))["schema"], "rinskit.job/2");
  rewrite([](Json& j) { j["rinskit_version"] = "0.0.1"; });
  EXPECT_FALSE(store.find(specs[0]));
  ASSERT_TRUE(store.stale(specs[0]));
  EXPECT_EQ(*store.stale(specs[0]), "rinskit 0.0.1");
  StudyProgress first;
  bool seen = false;
  RunOptions o;
  o.progress = [&](const StudyProgress& p) {
    if (!seen) first = p;
    seen = true;
  };
  const std::vector<JobRecord> r = run_jobs(specs, store, o);
  EXPECT_EQ(first.stale, 1u);
  EXPECT_EQ(first.stale_from, "rinskit 0.0.1");
  EXPECT_EQ(first.resumed, 0u);
  ASSERT_TRUE(r[0].result);
  EXPECT_TRUE(store.find(specs[0]));  // saved again by this version
  EXPECT_FALSE(store.stale(specs[0]));
  // rinskit 0.1.0's records had "schema_version": 1 and no version.
  rewrite([](Json& j) {
    j.erase("schema");
    j.erase("rinskit_version");
    j["schema_version"] = 1;
  });
  EXPECT_FALSE(store.find(specs[0]));
  EXPECT_TRUE(store.stale(specs[0]));
}

// A job's status comes from the type of what it threw, not from its message.
TEST(Runner, StatusFromTheExceptionType) {
  const JobRecord bad = run_and_record(Json{{"id", "x"}, {"type", "no-such-type"}});
  EXPECT_EQ(bad.status, JobStatus::kFailed);
  EXPECT_FALSE(bad.result);
  EXPECT_FALSE(bad.error.empty());
  EXPECT_STREQ(to_string(JobStatus::kUnavailable), "unavailable");
}

}  // namespace
}  // namespace rinskit::study
