#pragma once
// Runs rinskit subcommands as child processes of this very binary, a few at a time, each with
// its stdout in a file. The main job uses it so that every figure it reports is made by a
// command a user can type, and so that long runs share the machine's cores.
#include <string>
#include <vector>

namespace rinskit::cli {

struct Job {
  std::string name;               ///< shown in progress lines
  std::vector<std::string> args;  ///< arguments after "rinskit"
  std::string stdout_path;        ///< where its standard output goes ("" = /dev/null)
  int exit_code = -1;             ///< filled in by run_jobs
  double seconds = 0.0;           ///< wall time, filled in by run_jobs
};

/// The command line of a job as a user would type it (quoted where needed).
std::string command_line(const Job& job);

/// Run all jobs, at most `parallel` at once, printing one progress line per finished job to
/// stderr. Returns the number of jobs that failed.
int run_jobs(std::vector<Job>& jobs, int parallel);

}  // namespace rinskit::cli
