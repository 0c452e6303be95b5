// rinskit scheme analyze / misalignment, run as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {
using ::testing::HasSubstr;
namespace fs = std::filesystem;

using rinskit::test::CliResult;
using rinskit::test::read_file;

// Run the CLI with arguments (already shell-quoted), capturing stdout and stderr.
CliResult run(const std::string& args) { return rinskit::test::run_cli(args); }

std::string data(const std::string& name) {
  return std::string(RINSKIT_SOURCE_DIR) + "/tests/data/schemes/" + name;
}

// JSON arrays must have the stated shape.
void expect_shape(const nlohmann::json& a, size_t rows, size_t cols, const std::string& what) {
  ASSERT_TRUE(a.is_array()) << what;
  ASSERT_EQ(a.size(), rows) << what;
  for (const auto& r : a) {
    ASSERT_TRUE(r.is_array()) << what;
    EXPECT_EQ(r.size(), cols) << what;
  }
}

// Coefficients must be the paper's values to the rounding of the closed forms.
constexpr double kExact = 1e-12;

TEST(SchemeCli, HelpListsTheAnalysisCommands) {
  const CliResult r = run("scheme --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("analyze"));
  EXPECT_THAT(r.out, HasSubstr("misalignment"));
  const CliResult a = run("scheme analyze --help");
  EXPECT_EQ(a.code, 0);
  for (const char* opt : {"--json", "--ts", "--finite-rate", "--dwell", "--turn-rate"}) EXPECT_THAT(a.out, HasSubstr(opt));
  const CliResult m = run("scheme misalignment --help");
  for (const char* opt : {"--duration", "--rate", "--gyro-misalignment", "--gyro-bias", "--out", "--physical-sign"})
    EXPECT_THAT(m.out, HasSubstr(opt));
}

TEST(SchemeCli, AnalyzeFan48JsonHasTheIssueKeys) {
  const CliResult r = run("scheme analyze fan48 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sequences"].size(), 48u);
  for (const auto& s : j["sequences"]) {
    for (const char* k : {"index", "axis_imu", "axis_nav", "angle_deg", "delta_phi"}) EXPECT_TRUE(s.contains(k)) << k;
    expect_shape(s["delta_phi"], 3, 9, "delta_phi");
  }
  EXPECT_EQ(j["sequences"][1]["axis_imu"], "+z");
  EXPECT_EQ(j["sequences"][1]["axis_nav"], "-N");
  EXPECT_EQ(j["sequences"][1]["table2_nav"], "-90 N");
  EXPECT_DOUBLE_EQ(j["sequences"][1]["angle_deg"].get<double>(), 90.0);
  for (const char* k : {"delta_phi_half_period", "delta_phi_period"}) {
    expect_shape(j[k], 3, 9, k);
    for (const auto& row : j[k])
      for (const auto& v : row) EXPECT_NEAR(v.get<double>(), 0.0, kExact) << k;
  }
  expect_shape(j["drift_integral"], 3, 3, "drift_integral");
  ASSERT_EQ(j["sawtooth_east"].size(), 48u);
  ASSERT_EQ(j["sawtooth_north"].size(), 48u);
  EXPECT_EQ(j["sawtooth_east"][0].size(), 9u);
  ASSERT_EQ(j["sawtooth_east_mean"].size(), 9u);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(j["sawtooth_east_mean"][k].get<double>(), k == 6 ? -1.0 : 0.0, kExact);
  EXPECT_EQ(j["sawtooth_east_mean_symbolic"], "-E31");
  ASSERT_EQ(j["principles"].size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(j["principles"][k]["id"], "2.2." + std::to_string(k + 1));
    EXPECT_TRUE(j["principles"][k]["holds"].get<bool>());
    EXPECT_FALSE(j["principles"][k]["evidence"].get<std::string>().empty());
  }
}

TEST(SchemeCli, PrincipleOutcomesOfTheBuiltins) {
  auto failing = [](const std::string& scheme) {
    const CliResult r = run("scheme analyze " + scheme + " --json");
    std::string out;
    if (r.code != 0) return std::string("exit ") + std::to_string(r.code) + ": " + r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const auto& p : j["principles"])
      if (!p["holds"].get<bool>()) {
        if (!out.empty()) out += ' ';
        out += p["id"].get<std::string>();
      }
    return out;
  };
  EXPECT_EQ(failing("fan48"), "");
  EXPECT_EQ(failing("yuan16"), "2.2.5 2.2.6");
  EXPECT_EQ(failing("cal18"), "2.2.1 2.2.3");
}

TEST(SchemeCli, Table3FileGivesTheCorrectedRow) {
  const CliResult r = run("scheme analyze fan48-table3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sawtooth_east_symbolic"].size(), 32u);
  EXPECT_EQ(j["sawtooth_east_symbolic"][3], "3*E21+2*pi*E22-9*E31-5*pi*E33");  // row "5,6", erratum
  EXPECT_EQ(j["sawtooth_east_symbolic"][31], "-48*E31");
  EXPECT_DOUBLE_EQ(j["sawtooth_sequences"].get<double>(), 48.0);
}

TEST(SchemeCli, TextReportAndOptions) {
  const CliResult r = run("scheme analyze yuan16");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("-2*E23"));
  EXPECT_THAT(r.out, HasSubstr("5/2*E13+3/2*E31"));
  EXPECT_THAT(r.out, HasSubstr("2.2.5"));
  EXPECT_THAT(r.out, HasSubstr("FAILS"));
  // T_S = 5 s: every 10 s dwell counts twice, the mean is unchanged.
  const auto j5 = nlohmann::json::parse(run("scheme analyze yuan16 --json --ts '5 s'").out);
  EXPECT_DOUBLE_EQ(j5["ts_s"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(j5["sawtooth_sequences"].get<double>(), 32.0);
  EXPECT_EQ(j5["sawtooth_east_mean_symbolic"], "5/2*E13+3/2*E31");
  // The finite-rate version adds what accumulates while rotating: another, non-symbolic mean.
  const auto jf = nlohmann::json::parse(run("scheme analyze yuan16 --json --finite-rate").out);
  EXPECT_TRUE(jf["finite_rate"].get<bool>());
  EXPECT_NE(jf["sawtooth_east_mean_symbolic"], "5/2*E13+3/2*E31");
  // Timing overrides reach the analysis.
  const auto jd = nlohmann::json::parse(run("scheme analyze fan48 --json --dwell '30 s'").out);
  EXPECT_DOUBLE_EQ(jd["sequences"][0]["dwell_s"].get<double>(), 30.0);
}

TEST(SchemeCli, MisalignmentWritesTheFig3Series) {
  const rinskit::test::TempDir td("cli_mis");
  const fs::path& dir = td.path();
  const fs::path out16 = dir / "yuan16.csv", out48 = dir / "fan48.csv";
  const std::string opts = " --duration '20 min' --rate 1Hz --gyro-misalignment '5 arcsec' --no-plot --out ";
  ASSERT_EQ(run("scheme misalignment yuan16" + opts + "'" + out16.string() + "'").code, 0);
  ASSERT_EQ(run("scheme misalignment fan48" + opts + "'" + out48.string() + "'").code, 0);
  // Only the two CSV files: no temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 2);
  auto read = [](const fs::path& p, double* max_abs_n, double* mean_n) {
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "t_s,phi_E_arcsec,phi_N_arcsec,phi_U_arcsec");
    int rows = 0;
    *max_abs_n = 0.0;
    *mean_n = 0.0;
    while (std::getline(in, line)) {
      double t, e, n, u;
      char c1, c2, c3;
      std::istringstream is(line);
      is >> t >> c1 >> e >> c2 >> n >> c3 >> u;
      EXPECT_TRUE(is && c1 == ',' && c2 == ',' && c3 == ',') << line;
      EXPECT_NEAR(t, rows * 1.0, 1e-6);
      *max_abs_n = std::max(*max_abs_n, std::abs(n));
      *mean_n += n;
      ++rows;
    }
    *mean_n /= rows;
    return rows;
  };
  double max16, mean16, max48, mean48;
  EXPECT_EQ(read(out16, &max16, &mean16), 1201);
  EXPECT_EQ(read(out48, &max48, &mean48), 1201);
  // Fig. 3's finding: both the mean and the maximum of φ_N are smaller with 48 sequences.
  EXPECT_LT(max48, max16);
  EXPECT_LT(std::abs(mean48), std::abs(mean16));
  // A 5″ misalignment makes φ of tens of arcseconds, not more (2 rad·5″ per 180° turn).
  EXPECT_GT(max16, 5.0);
  EXPECT_LT(max16, 100.0);
}

TEST(SchemeCli, BadCommandLineValuesNameTheOption) {
  const rinskit::test::TempDir td("cli_badopt");
  const fs::path& dir = td.path();
  const CliResult r = run("scheme misalignment fan48 --duration '5 kg' --out '" + (dir / "x.csv").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--duration"));
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
  const CliResult t = run("scheme analyze fan48 --ts '0 s'");
  EXPECT_EQ(t.code, 1);
  EXPECT_THAT(t.err, HasSubstr("--ts"));
  const CliResult e = run("scheme misalignment fan48 --E 'E44=1 ppm' --out '" + (dir / "x.csv").string() + "'");
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("Eij=VALUE"));
  EXPECT_EQ(run("scheme analyze '" + data("limited.toml") + "' --turn-rate '15 deg/s'").code, 0);
  const CliResult lim = run("scheme analyze '" + data("limited.toml") + "' --turn-rate '30 deg/s'");
  EXPECT_EQ(lim.code, 1);
  EXPECT_THAT(lim.err, HasSubstr("--turn-rate"));
  EXPECT_THAT(lim.err, HasSubstr("exceeds the turntable's limit of 20 deg/s"));
}

// Each bad scheme file: exit 1, and one line naming the file, the line, the field, and what
// was expected.
struct BadCase {
  const char* file;
  int line;
  const char* field;
  const char* expected;
};

class SchemeCliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(SchemeCliBadInput, OneLineNamingFileLineFieldAndExpectation) {
  const BadCase& c = GetParam();
  const std::string path = data(c.file);
  const CliResult r = run("scheme analyze '" + path + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  EXPECT_THAT(r.err, HasSubstr(path + ":" + std::to_string(c.line) + ":"));
  EXPECT_THAT(r.err, HasSubstr(std::string("field '") + c.field + "'"));
  EXPECT_THAT(r.err, HasSubstr(c.expected));
}

INSTANTIATE_TEST_SUITE_P(
    Files, SchemeCliBadInput,
    ::testing::Values(BadCase{"bad-unknown-axis.toml", 11, "step[2].axis", "expected an axis"},
                      BadCase{"bad-missing-rate.toml", 10, "step[1].rate", "unit of angular rate"},
                      BadCase{"bad-zero-rate.toml", 10, "step[1].rate", "expected a positive, finite rotation rate"},
                      BadCase{"bad-negative-rate.toml", 3, "defaults.rate", "expected a positive, finite rotation rate"},
                      BadCase{"bad-unit.toml", 9, "step[1].angle", "expected a unit of angle"},
                      BadCase{"bad-bare-number.toml", 9, "step[1].angle", "a bare number has no unit"},
                      BadCase{"bad-nonfinite.toml", 9, "step[1].angle", "expected a finite number"},
                      BadCase{"bad-nan-dwell.toml", 10, "step[1].dwell", "expected a finite number"},
                      BadCase{"bad-inverse-range.toml", 12, "step[2].inverse", "outside the 2 steps defined before it"},
                      BadCase{"bad-rate-limit.toml", 15, "step[2].rate", "exceeds the turntable's limit of 20 deg/s"},
                      BadCase{"bad-zero-limit.toml", 5, "turntable.max_rate", "must be positive"},
                      BadCase{"bad-gimbal-axis.toml", 8, "step[1].axis", "along neither gimbal axis"}),
    [](const ::testing::TestParamInfo<BadCase>& i) {
      std::string n = i.param.file;
      n = n.substr(4, n.size() - 9);  // strip "bad-" and ".toml"
      for (char& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

}  // namespace
