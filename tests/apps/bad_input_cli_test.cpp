// Malformed inputs through the command line, as a user would feed them: every reader's seed files
// of fuzz/corpus/ and the inputs kept in fuzz/regressions/, each mutated in fixed, seeded ways
// (truncated, a byte replaced, a line deleted or repeated, a number made NaN or huge). Whatever
// the input, the command either succeeds and writes whole files, or exits with 1 and one line
// naming the input, and leaves no output and no temporary file. It never crashes or hangs (the
// ctest timeout). docs/robustness.md gives the counts this test prints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {
namespace fs = std::filesystem;
using rinskit::test::CliResult;
using rinskit::test::TempDir;

std::string slurp(const fs::path& p) { return rinskit::test::read_file(p); }

void spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::vector<fs::path> inputs_of(const std::string& target) {
  std::vector<fs::path> v;
  for (const char* sub : {"fuzz/corpus/", "fuzz/regressions/"}) {
    const fs::path d = fs::path(RINSKIT_SOURCE_DIR) / sub / target;
    if (!fs::is_directory(d)) continue;
    for (const auto& e : fs::directory_iterator(d))
      if (e.is_regular_file()) v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

// Fixed mutations of one input: the input itself, truncations, one byte replaced, a line deleted
// or repeated, a number replaced by a non-finite or huge one. Raw engine output only, so the
// draws are the same with every standard library.
std::vector<std::string> mutations(const std::string& in, std::uint64_t seed) {
  std::vector<std::string> out{in};
  if (in.empty()) return out;
  std::mt19937_64 rng(seed);
  for (int k = 1; k <= 5; ++k) out.push_back(in.substr(0, in.size() * k / 6));
  static const char kBytes[] = {'\0', '\n', ',', '"', '[', 'e', '-', '9', '#', '%', '=', '\xff'};
  for (int i = 0; i < 4; ++i) {
    std::string m = in;
    m[rng() % m.size()] = kBytes[rng() % sizeof(kBytes)];
    out.push_back(m);
  }
  std::vector<size_t> starts{0};
  for (size_t i = 0; i + 1 < in.size(); ++i)
    if (in[i] == '\n') starts.push_back(i + 1);
  for (int i = 0; i < 2; ++i) {
    const size_t l = rng() % starts.size();
    const size_t b = starts[l], e = l + 1 < starts.size() ? starts[l + 1] : in.size();
    out.push_back(in.substr(0, b) + in.substr(e));                        // line deleted
    out.push_back(in.substr(0, e) + in.substr(b, e - b) + in.substr(e));  // line repeated
  }
  static const char* const kNumbers[] = {"nan", "1e999", "-1e308", "0",
                                         "-0",  "",      "1e-320", "99999999999999999999"};
  for (int i = 0; i < 3; ++i) {
    std::vector<size_t> digits;
    for (size_t j = 0; j < in.size(); ++j)
      if (in[j] >= '0' && in[j] <= '9' && (j == 0 || !(in[j - 1] >= '0' && in[j - 1] <= '9')))
        digits.push_back(j);
    if (digits.empty()) break;
    const size_t b = digits[rng() % digits.size()];
    size_t e = b;
    while (e < in.size() && ((in[e] >= '0' && in[e] <= '9') || in[e] == '.')) ++e;
    out.push_back(in.substr(0, b) + kNumbers[rng() % 8] + in.substr(e));
  }
  return out;
}

std::vector<std::string> files_in(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

struct Tally {
  int tried = 0, rejected = 0;
};

// Run `command` (with IN and OUT/ substituted) on one input that `write` has put in place.
void check_run(const std::string& what, const std::string& args, const fs::path& out, Tally* t) {
  fs::remove_all(out);
  fs::create_directories(out);
  const CliResult r = rinskit::test::run_cli(args);
  ++t->tried;
  ASSERT_TRUE(r.code == 0 || r.code == 1) << what << ": exit " << r.code << " (a crash?)\n" << r.err;
  const std::vector<std::string> left = files_in(out);
  for (const std::string& f : left) EXPECT_NE(f.front(), '.') << what << ": temporary file left: " << f;
  if (r.code == 1) {
    ++t->rejected;
    EXPECT_EQ(r.err.rfind("rinskit: error: ", 0), 0u) << what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": not one line: " << r.err;
    EXPECT_TRUE(left.empty()) << what << ": output left after an error: " << left.front();
  }
}

// The path in single quotes, for the shell.
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}

class BadInputCli : public ::testing::Test {
 protected:
  TempDir dir_{"bad_input_cli"};
  fs::path out() const { return dir_.path() / "out"; }
  void report(const char* reader, const Tally& t) {
    std::printf("%s: %d inputs, %d rejected with one line, none crashed or left a file\n", reader, t.tried,
                t.rejected);
    EXPECT_GT(t.rejected, 0) << reader;
  }
};

TEST_F(BadInputCli, SchemeFiles) {
  Tally t;
  std::uint64_t seed = 1;
  for (const fs::path& p : inputs_of("scheme"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "in.toml", m);
      check_run(p.filename().string(),
                "scheme misalignment " + q(dir_.path() / "in.toml") + " --duration '60 s' --no-plot --out " +
                    q(out() / "phi.csv"),
                out(), &t);
    }
  report("scheme files", t);
}

TEST_F(BadInputCli, ErrorModelFiles) {
  Tally t;
  std::uint64_t seed = 100;
  for (const fs::path& p : inputs_of("error_model"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "in.toml", m);
      check_run(p.filename().string(),
                "simulate --errors " + q(dir_.path() / "in.toml") + " --duration '0.2 s' --out " +
                    q(out() / "imu.csv") + " --truth " + q(out() / "truth.csv"),
                out(), &t);
    }
  report("error-model files", t);
}

TEST_F(BadInputCli, RunConfigurations) {
  Tally t;
  std::uint64_t seed = 200;
  for (const fs::path& p : inputs_of("run_config"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "in.toml", m);
      check_run(p.filename().string(),
                "simulate --config " + q(dir_.path() / "in.toml") + " --duration '0.2 s' --out " +
                    q(out() / "imu.bin"),
                out(), &t);
    }
  report("run configurations", t);
}

// navigate over a log, with an alignment short enough for the seed logs (a fraction of a second).
std::string navigate(const fs::path& log, const fs::path& out, const std::string& extra = "") {
  return "navigate " + q(log) + " --align-length '0.06 s' --coarse-length '0.02 s' --out " +
         q(out / "nav.csv") + " --summary " + q(out / "summary.json") + extra;
}

TEST_F(BadInputCli, PsinsImuLogs) {
  Tally t;
  std::uint64_t seed = 300;
  for (const fs::path& p : inputs_of("psins_imu"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "in.imu", m);
      check_run(p.filename().string(), navigate(dir_.path() / "in.imu", out()), out(), &t);
    }
  report("PSINS .imu logs", t);
}

TEST_F(BadInputCli, CsvLogs) {
  Tally t;
  std::uint64_t seed = 400;
  for (const fs::path& p : inputs_of("imu_csv"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "in.csv", m);
      check_run(p.filename().string(), navigate(dir_.path() / "in.csv", out(), " --scheme fan48"), out(), &t);
    }
  report("CSV logs", t);
}

TEST_F(BadInputCli, BinaryLogsWithSidecar) {
  // The fuzz target's layout (fuzz/fuzz_imu_bin.cpp): flags, sidecar length, sidecar, log. The
  // sidecar and the log are mutated apart.
  Tally t;
  std::uint64_t seed = 500;
  for (const fs::path& p : inputs_of("imu_bin")) {
    const std::string all = slurp(p);
    if (all.size() < 3) continue;
    const size_t n = std::min<size_t>(
        static_cast<unsigned char>(all[1]) | (static_cast<unsigned char>(all[2]) << 8), all.size() - 3);
    const std::string side = all.substr(3, n), bin = all.substr(3 + n);
    const bool with_side = (all[0] & 1) != 0;
    const std::vector<std::string> sides = with_side ? mutations(side, seed++) : std::vector<std::string>{""};
    const std::vector<std::string> bins = mutations(bin, seed++);
    for (size_t i = 0; i < std::max(sides.size(), bins.size()); ++i) {
      const fs::path log = dir_.path() / "in.bin";
      fs::remove(dir_.path() / "in.bin.json");
      spit(log, i < bins.size() ? bins[i] : bin);
      if (with_side) spit(dir_.path() / "in.bin.json", i < sides.size() ? sides[i] : side);
      check_run(p.filename().string(),
                navigate(log, out(), " --latitude 34 --longitude 108.9 --height '0 m'"), out(), &t);
    }
  }
  report("binary logs with sidecar", t);
}

TEST_F(BadInputCli, CalibrationFiles) {
  // A good log of 2 s, navigated with each malformed calibration file removed from it.
  const fs::path log = dir_.path() / "log.csv";
  ASSERT_EQ(rinskit::test::run_cli("simulate --errors perfect --duration '2 s' --out " + q(log)).code, 0);
  Tally t;
  std::uint64_t seed = 700;
  for (const fs::path& p : inputs_of("calibration"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "cal.toml", m);
      check_run(p.filename().string(),
                navigate(log, out(), " --scheme fan48 --calibration " + q(dir_.path() / "cal.toml")), out(), &t);
    }
  report("calibration files", t);
}

TEST_F(BadInputCli, TruthFiles) {
  // A good log of 2 s from the simulator, compared with each malformed truth file.
  const fs::path log = dir_.path() / "log.csv";
  ASSERT_EQ(rinskit::test::run_cli("simulate --errors perfect --duration '2 s' --out " + q(log)).code, 0);
  Tally t;
  std::uint64_t seed = 600;
  for (const fs::path& p : inputs_of("truth_csv"))
    for (const std::string& m : mutations(slurp(p), seed++)) {
      spit(dir_.path() / "truth.csv", m);
      check_run(p.filename().string(),
                navigate(log, out(), " --scheme fan48 --truth " + q(dir_.path() / "truth.csv")), out(), &t);
    }
  report("truth files", t);
}

}  // namespace
