// One vocabulary: the flag table of docs/cli.md against every command's --help. A flag a
// command has and the table does not list for it fails, and so does a flag the table lists that
// the command does not have.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "support/cli.hpp"

namespace {
using rinskit::test::read_file;
using rinskit::test::run_cli;

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t") + 1);
  return s;
}

// docs/cli.md's rows "| `--flag` | meaning | command, command, ... |": flag -> commands.
std::map<std::string, std::set<std::string>> table() {
  std::map<std::string, std::set<std::string>> out;
  std::istringstream in(read_file(std::string(RINSKIT_SOURCE_DIR) + "/docs/cli.md"));
  std::string line;
  const std::regex row(R"(^\| `(--[a-z0-9-]+)[^`]*` \|.*\| ([a-z ,-]+) \|\s*$)");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_match(line, m, row)) {
      std::istringstream cmds(m[2].str());
      std::string c;
      while (std::getline(cmds, c, ',')) out[m[1].str()].insert(trim(c));
    }
  return out;
}

// The flags a command's --help lists (CLI11 prints each option at the start of a line).
std::set<std::string> flags_of(const std::string& command) {
  const auto r = run_cli(command + " --help");
  EXPECT_EQ(r.code, 0) << command << ": " << r.err;
  std::set<std::string> out;
  std::istringstream in(r.out);
  std::string line;
  const std::regex opt(R"(^\s+(?:-[a-zA-Z],)?(--[a-z0-9-]+))");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, opt) && m[1].str() != "--help") out.insert(m[1].str());
  return out;
}

// Every command that takes flags (the subcommands of scheme by their full name).
const char* const kCommands[] = {"scheme list", "scheme show",  "scheme dump",  "scheme analyze", "scheme misalignment",
                                 "scheme search", "observability", "simulate",   "align",          "navigate",
                                 "run",          "calibrate",    "compensate",   "recalibrate",    "study",
                                 "paper",        "job",          "inspect",      "allan",          "trajectory list",
                                 "trajectory show", "trajectory dump"};

TEST(Vocabulary, TheTableOfDocsCliMatchesEveryCommand) {
  const auto t = table();
  ASSERT_GT(t.size(), 20u) << "docs/cli.md has no flag table";
  std::set<std::string> known(std::begin(kCommands), std::end(kCommands));
  for (const auto& [flag, cmds] : t)
    for (const std::string& c : cmds) EXPECT_TRUE(known.count(c)) << flag << ": unknown command '" << c << "' in docs/cli.md";
  for (const std::string& c : known) {
    const std::set<std::string> have = flags_of(c);
    for (const std::string& f : have)
      EXPECT_TRUE(t.count(f) && t.at(f).count(c)) << "rinskit " << c << " has " << f << ", which docs/cli.md does not list for it";
    for (const auto& [flag, cmds] : t)
      if (cmds.count(c)) EXPECT_TRUE(have.count(flag)) << "docs/cli.md lists " << flag << " for rinskit " << c << ", which has no such flag";
  }
}

// The spellings the vocabulary removed stay removed.
TEST(Vocabulary, OldSpellingsAreGone) {
  for (const char* old : {"--static-start", "--static-end", "--align-time", "--coarse-time", "--sigma-velocity",
                          "--sigma-position", "--output", "--coarse", "--align-coarse"})
    for (const char* c : kCommands) EXPECT_FALSE(flags_of(c).count(old)) << "rinskit " << c << " still has " << old;
}

}  // namespace
