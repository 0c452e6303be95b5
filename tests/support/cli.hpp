#pragma once
/// @file
/// Running the rinskit binary from tests, as a user runs it.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/temp_dir.hpp"

namespace rinskit::test {

struct CliResult {
  int code = -1;
  std::string out, err;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The comma-separated cells of one line of a CSV file that rinskit writes (no quoting).
inline std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

/// Run `rinskit ARGS` (a shell-quoted string), capturing stdout, stderr and the exit code.
inline CliResult run_cli(const std::string& args) {
  const TempDir dir("cli_stderr");
  const std::string err = dir / "stderr.txt";
  const std::string cmd = std::string(RINSKIT_CLI) + " " + args + " 2>'" + err + "' </dev/null";
  CliResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_file(err);
  return r;
}

}  // namespace rinskit::test
