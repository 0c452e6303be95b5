#include "job_runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <map>

extern char** environ;

namespace rinskit::cli {
namespace {
std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "rinskit";
  buf[n] = '\0';
  return buf;
}

bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-_./,:=+%").find(c) != std::string_view::npos))
      return true;
  return false;
}
}  // namespace

std::string command_line(const Job& job) {
  std::string out = "rinskit";
  for (const auto& a : job.args) out += " " + (needs_quotes(a) ? "'" + a + "'" : a);
  return out;
}

int run_jobs(std::vector<Job>& jobs, int parallel) {
  using clock = std::chrono::steady_clock;
  const std::string exe = self_path();
  std::map<pid_t, std::pair<size_t, clock::time_point>> running;
  size_t next = 0, done = 0;
  int failed = 0;
  auto start_one = [&](size_t i) {
    Job& job = jobs[i];
    std::vector<std::string> argv_s = {exe};
    argv_s.insert(argv_s.end(), job.args.begin(), job.args.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string out = job.stdout_path.empty() ? "/dev/null" : job.stdout_path;
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    const std::string err = job.stdout_path.empty() ? "/dev/null" : job.stdout_path + ".stderr";
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      job.exit_code = 127;
      ++failed;
      ++done;
      fmt::print(stderr, "[{}/{}] {} could not start\n", done, jobs.size(), job.name);
      return;
    }
    running[pid] = {i, clock::now()};
  };
  while (done < jobs.size()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) start_one(next++);
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    auto it = running.find(pid);
    if (it == running.end()) continue;
    Job& job = jobs[it->second.first];
    job.seconds = std::chrono::duration<double>(clock::now() - it->second.second).count();
    job.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    running.erase(it);
    ++done;
    if (job.exit_code != 0) ++failed;
    const std::string err = job.stdout_path + ".stderr";
    if (!job.stdout_path.empty()) {
      if (job.exit_code != 0) {
        if (FILE* f = std::fopen(err.c_str(), "r")) {
          char line[1024];
          while (std::fgets(line, sizeof line, f)) fmt::print(stderr, "  {}", line);
          std::fclose(f);
        }
      }
      std::remove(err.c_str());
    }
    fmt::print(stderr, "[{}/{}] {} {} ({:.1f} s)\n", done, jobs.size(), job.name,
               job.exit_code == 0 ? "done" : fmt::format("FAILED with exit code {}", job.exit_code), job.seconds);
  }
  return failed;
}

}  // namespace rinskit::cli
