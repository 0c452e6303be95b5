// Runs the built rinskit binary (RINSKIT_CLI) for the observability command.
#include <gtest/gtest.h>

#include "support/cli.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

Result run(const std::string& args) {
  const rinskit::test::CliResult r = rinskit::test::run_cli("observability " + args);
  return Result{r.code, r.out, r.err};
}

nlohmann::json run_json(const std::string& args) {
  const Result r = run(args + " --json");
  EXPECT_EQ(r.code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Dwells only in the covariance analysis keeps these runs short.
const std::string kFast = " --cov-rotation-step '0 s'";

TEST(ObservabilityCli, Fan48JsonHoldsTable4AndTheRequiredKeys) {
  const nlohmann::json j = run_json("fan48" + kFast);
  ASSERT_EQ(j["states"].size(), 30u);
  EXPECT_EQ(j["states"][0], "phi_E");
  EXPECT_EQ(j["states"][7], "dlambda");
  EXPECT_EQ(j["states"][29], "dSaz");
  const std::vector<int> ranks = j["rank_by_position"];
  ASSERT_EQ(ranks.size(), 49u);
  EXPECT_EQ(std::vector<int>(ranks.begin(), ranks.begin() + 6), (std::vector<int>{12, 17, 23, 29, 30, 30}));
  const std::vector<double> sv = j["singular_values"];
  ASSERT_EQ(sv.size(), 30u);
  for (size_t k = 1; k < sv.size(); ++k) EXPECT_GE(sv[k - 1], sv[k]);
  ASSERT_EQ(j["sigma_ratio"].size(), 30u);
  for (const auto& [name, v] : j["sigma_ratio"].items()) {
    EXPECT_GT(v.get<double>(), 0.0) << name;
    EXPECT_LE(v.get<double>(), 1.0 + 1e-9) << name;
  }
  EXPECT_TRUE(j["unobservable"].empty());
}

TEST(ObservabilityCli, Table5Fan48Conditions) {
  const nlohmann::json j =
      run_json("fan48 --latitude 28.2 --gravity '9.79 m/s^2' --start N,E,D --no-covariance");
  const std::vector<double> sv = j["singular_values"];
  // Table 5: the 10th, 15th, 24th and 30th singular values, within the 2%.
  EXPECT_NEAR(sv[9], 40.33, 0.02 * 40.33);
  EXPECT_NEAR(sv[14], 9.89, 0.02 * 9.89);
  EXPECT_NEAR(sv[23], 0.0044, 0.02 * 0.0044);
  EXPECT_NEAR(sv[29], 0.0018, 0.02 * 0.0018);
  EXPECT_EQ(j["site"]["start"], "x:N y:E z:-U");
  EXPECT_FALSE(j.contains("sigma_ratio"));
}

TEST(ObservabilityCli, Cal18PerSequenceAndNewAttitudeRanks) {
  const nlohmann::json j = run_json("cal18 --no-covariance");
  const std::vector<int> ranks = j["rank_by_position"];
  EXPECT_EQ(std::vector<int>(ranks.begin(), ranks.begin() + 9), (std::vector<int>{12, 18, 23, 23, 23, 23, 23, 29, 30}));
  const std::vector<int> fresh = j["rank_new_attitudes"];
  EXPECT_EQ(std::vector<int>(fresh.begin(), fresh.begin() + 6), (std::vector<int>{12, 18, 23, 23, 29, 30}));
  EXPECT_EQ(j["positions"][4]["new_attitude"], false);
}

TEST(ObservabilityCli, VelocityOnlyAndSequences) {
  const nlohmann::json j = run_json("cal18 --measure velocity --sequences 48 --no-covariance");
  EXPECT_EQ(j["rank_by_position"].size(), 49u);
  EXPECT_EQ(j["rank_by_position"][0], 9);
  EXPECT_EQ(j["measure"], "velocity");
}

TEST(ObservabilityCli, SideBySideReport) {
  const Result r = run("cal18 fan48" + kFast);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cal18 sigma"), std::string::npos);
  EXPECT_NE(r.out.find("fan48 sigma"), std::string::npos);
  EXPECT_NE(r.out.find("sorted"), std::string::npos);
  EXPECT_NE(r.out.find("dSaz"), std::string::npos);
  const nlohmann::json j = run_json("cal18 fan48" + kFast);
  ASSERT_EQ(j["schemes"].size(), 2u);
  EXPECT_EQ(j["schemes"][0]["scheme"], "cal18");
  EXPECT_EQ(j["schemes"][1]["scheme"], "fan48");
}

TEST(ObservabilityCli, SchemeFileNamesItsUnobservableDirections) {
  const std::string file = std::string(RINSKIT_SOURCE_DIR) + "/tests/data/observability/z_only.toml";
  const nlohmann::json j = run_json(file + " --no-covariance");
  EXPECT_EQ(j["rank_by_position"].back(), 20);
  ASSERT_EQ(j["unobservable"].size(), 10u);
  bool found = false;
  for (const auto& d : j["unobservable"]) found |= d["dominant"].contains("dSax");
  EXPECT_TRUE(found);
}

TEST(ObservabilityCli, WritesOutputFile) {
  const rinskit::test::TempDir dir("obs_cli_out");
  const std::string path = dir / "out.json";
  const Result r = run("cal18 --no-covariance --json --out " + path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::ifstream f(path);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["scheme"], "cal18");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

// On a moving base: which of the calibration's 30 states a voyage with GNSS fixes sees
// (the library's checks are pipeline/voyage_observability_test.cpp).
TEST(ObservabilityCli, OnATrajectoryTheVoyagesDocumentAndReport) {
  const std::string args = "fan48 --trajectory harbour --duration 10min --rate 10Hz";
  const nlohmann::json j = run_json(args);
  EXPECT_EQ(j["schema"], "rinskit.voyage-observability/1");
  EXPECT_EQ(j["trajectory"], "harbour");
  EXPECT_NEAR(j["duration_s"].get<double>(), 600.0, 1e-9);
  EXPECT_EQ(j["gnss"]["fixes"].get<int>(), 601);
  ASSERT_EQ(j["state_order"].size(), 30u);
  for (const auto& [name, st] : j["states"].items()) {
    EXPECT_GT(st["sigma_ratio"].get<double>(), 0.0) << name;
    EXPECT_LE(st["sigma_ratio"].get<double>(), 1.0 + 1e-9) << name;
  }
  const Result r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* text : {"moving base: fan48 on harbour", "Total observability matrix", "numerical rank",
                           "Covariance analysis", "dSgx"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
}

struct BadCase {
  const char* args;
  const char* expect;  // text the one-line message must hold
};

class ObservabilityCliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ObservabilityCliBadInput, OneLineErrorExitOne) {
  const Result r = run(GetParam().args);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().expect), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ObservabilityCliBadInput,
    ::testing::Values(BadCase{"fan48 --measure attitude", "--measure"}, BadCase{"fan48 --latitude 95", "[-90, 90]"},
                      BadCase{"fan48 --latitude -90.5", "--latitude"}, BadCase{"none", "no dwell"},
                      BadCase{"fan48 --gravity 9.79", "--gravity"}, BadCase{"fan48 --start N,E,U", "--start"},
                      BadCase{"fan48 --sigma0 eps_q=1", "--sigma0"}, BadCase{"no_such_scheme", "no_such_scheme"},
                      BadCase{"fan48 --sequences abc", "--sequences"}, BadCase{"fan48 --sequences 0", "--sequences"},
                      BadCase{"fan48 --rank-tol 2", "--rank-tol"},
                      BadCase{"fan48 --trajectory harbour --latitude 30", "--latitude"},
                      BadCase{"fan48 --duration 1h", "--duration"},
                      BadCase{"fan48 cal18 --trajectory harbour", "one scheme"},
                      BadCase{"fan48 --trajectory harbour --duration 30d", "longer than the trajectory"},
                      BadCase{"fan48 --trajectory harbour --gnss-position-noise '0 m'", "gnss_position_noise"},
                      BadCase{"fan48 --trajectory no_such_voyage", "no_such_voyage"}));

}  // namespace
