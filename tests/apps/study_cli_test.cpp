// rinskit study FILE: the run, its outputs, a kill and a resume, a job run as a child, and bad
// input caught before any job runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/cli.hpp"

extern char** environ;

namespace {
namespace fs = std::filesystem;
using rinskit::test::read_file;
using rinskit::test::run_cli;
using ::testing::HasSubstr;

std::string small() { return std::string(RINSKIT_SOURCE_DIR) + "/tests/data/studies/small.toml"; }
// Fifteen short jobs: the kill comes part-way in every build type.
std::string resume() { return std::string(RINSKIT_SOURCE_DIR) + "/tests/data/studies/resume.toml"; }

long files_in(const fs::path& d) {
  long n = 0;
  if (fs::exists(d))
    for (const auto& e : fs::directory_iterator(d)) n += e.path().extension() == ".json";
  return n;
}

TEST(StudyCli, KilledAndResumedGivesTheSameResults) {
  rinskit::test::TempDir d("study_resume");
  const auto straight = run_cli("study " + resume() + " --no-report --jobs 2 --out " + d / "a");
  ASSERT_EQ(straight.code, 0) << straight.err;
  EXPECT_THAT(straight.out, HasSubstr("design principles held"));
  // Started, killed with SIGKILL once a few jobs are saved, started again. The wait ends when the
  // jobs are saved or the run has ended by itself (then the kill came too late, which fails
  // below), not after a fixed time: a sanitizer build on a loaded machine is many times slower.
  const std::string out_b = d / "b";
  std::vector<std::string> args = {RINSKIT_CLI, "study", resume(), "--no-report", "--jobs", "1", "--out", out_b};
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  ASSERT_EQ(posix_spawn(&pid, RINSKIT_CLI, &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  bool ended = false;
  while (files_in(fs::path(out_b) / "jobs") < 3) {
    ended = waitpid(pid, &status, WNOHANG) == pid;
    if (ended) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!ended) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const long saved = files_in(fs::path(out_b) / "jobs");
  EXPECT_GE(saved, 3);
  EXPECT_FALSE(fs::exists(fs::path(out_b) / "results.json")) << "the kill came too late to test a resume";
  const auto resumed = run_cli("study " + resume() + " --no-report --jobs 2 --out " + out_b);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_THAT(resumed.err, HasSubstr("saved from an earlier run"));
  EXPECT_EQ(read_file(d / "b/results.json"), read_file(d / "a/results.json"));
  // No temporary file is left behind in the job store.
  for (const auto& e : fs::directory_iterator(fs::path(out_b) / "jobs"))
    EXPECT_EQ(e.path().extension(), ".json") << e.path();

  // A job run as a child (rinskit job SPEC) gives the result the study saved.
  const auto j = nlohmann::json::parse(read_file(d / "a/results.json"));
  const nlohmann::json* nav = nullptr;
  for (const auto& job : j["jobs"])
    if (job["id"] == "navigation/fan48") nav = &job;
  ASSERT_NE(nav, nullptr);
  std::ofstream(d / "spec.json") << (*nav)["spec"].dump();
  const auto child = run_cli("job " + d / "spec.json");
  ASSERT_EQ(child.code, 0) << child.err;
  EXPECT_EQ(nlohmann::json::parse(child.out), (*nav)["result"]);
}

TEST(StudyCli, BadInputIsCaughtBeforeAnyJob) {
  rinskit::test::TempDir d("study_bad");
  std::ofstream(d / "unknown.toml") << "schemes = [\"fan48\", \"nonesuch\"]\n";
  std::ofstream(d / "field.toml") << "schemes = [\"fan48\"]\n[navigation]\nduration = 3\n";
  std::ofstream(d / "blocker") << "a file, not a folder\n";
  for (const auto& [args, want] : std::vector<std::pair<std::string, std::string>>{
           {"study " + d / "unknown.toml" + " --out " + d / "o1", "nonesuch: no such built-in scheme or file"},
           {"study " + d / "field.toml" + " --out " + d / "o2", "field.toml:3: field 'navigation.duration'"},
           {"study " + d / "missing.toml" + " --out " + d / "o3", "missing.toml"},
           {"study " + small() + " --out " + d / "blocker/out", "cannot create the output folder"},
       }) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_THAT(r.err, HasSubstr(want)) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(d / "o1"));
  EXPECT_FALSE(fs::exists(d / "o2"));
  const auto bad_job = run_cli("job " + d / "unknown.toml");
  EXPECT_EQ(bad_job.code, 1);
  EXPECT_THAT(bad_job.err, HasSubstr("not valid JSON"));
  const auto list = run_cli("study --list");
  EXPECT_THAT(list.out, HasSubstr("paper"));
  const auto dump = run_cli("study --dump");
  EXPECT_THAT(dump.out, HasSubstr("[monte_carlo]"));
}

}  // namespace
