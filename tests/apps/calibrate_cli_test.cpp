// CLI tests of `rinskit calibrate` and `rinskit compensate`, and of --calibration on run and
// navigate (they run the built binary on records it simulates).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using rinskit::test::run_cli;
using rinskit::test::TempDir;

// A 40-minute fan48 calibration record with a 2-minute static start, Table 7's errors.
std::string simulate(const TempDir& dir, const std::string& extra = "--start-after 2min") {
  const std::string rec = dir / "rec.bin";
  const auto r = run_cli("simulate --scheme fan48 --errors fan2021-table7 --noise off --duration 40min " + extra +
                         " --latitude 34 --longitude 108.9 --height '380 m' --out '" + rec + "'");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  return rec;
}

TEST(CalibrateCli, CalibratesASimulatedRecordAndWritesItsFiles) {
  const TempDir dir("calibrate_cli");
  const std::string rec = simulate(dir);
  const auto r = run_cli("calibrate '" + rec + "' --json --out '" + (dir / "cal.toml") + "' --curves '" +
                         (dir / "curves.csv") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["schema"], "rinskit.calibration/2");
  EXPECT_EQ(j["reference"], "gyro");
  EXPECT_EQ(j["scheme"], "fan48");  // from the record's sidecar
  EXPECT_EQ(j["states"].size(), 30u);
  EXPECT_EQ(j["states"][15], "dSgx");
  EXPECT_EQ(j["units"]["nabla_x"], "ug");
  EXPECT_NEAR(j["estimates"]["eps_x"].get<double>(), 0.01, 1e-4);     // deg/h
  EXPECT_NEAR(j["estimates"]["nabla_z"].get<double>(), 50.0, 0.5);    // ug
  EXPECT_NEAR(j["estimates"]["dMazy"].get<double>(), 30.0, 0.3);      // arcsec
  EXPECT_NEAR(j["estimates"]["dSgz"].get<double>(), 30.0, 0.3);       // ppm
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GE(j["passes"].size(), 2u);
  EXPECT_NEAR(j["static_start_s"][1].get<double>(), 119.0, 1.0);
  EXPECT_TRUE(fs::exists(dir / "cal.toml"));
  EXPECT_THAT(rinskit::test::read_file(dir / "cal.toml"), HasSubstr("[calibration.sigma]"));
  EXPECT_EQ(rinskit::test::read_file(dir / "curves.csv").rfind("t [s],phi_E [arcsec]", 0), 0u);
  // The text report lists every sensor state with its unit.
  const auto t = run_cli("calibrate '" + rec + "' --passes 2");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("dMayz"));
  EXPECT_THAT(t.out, HasSubstr("arcsec"));
}

TEST(CalibrateCli, CompensationUndoesTheErrorsAndRunTakesTheCalibration) {
  const TempDir dir("compensate_cli");
  const std::string rec = simulate(dir);
  ASSERT_EQ(run_cli("calibrate '" + rec + "' --out '" + (dir / "cal.toml") + "'").code, 0);
  // A calibration file is an error model: simulate the same IMU with it, and compensate.
  const auto c = run_cli("compensate '" + rec + "' '" + (dir / "cal.toml") + "' --out '" + (dir / "comp.csv") + "'");
  ASSERT_EQ(c.code, 0) << c.err;
  // The compensated record calibrates to (nearly) nothing.
  const auto r = run_cli("calibrate '" + (dir / "comp.csv") + "' --json --passes 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["estimates"]["eps_x"].get<double>(), 0.0, 1e-5);
  EXPECT_NEAR(j["estimates"]["nabla_y"].get<double>(), 0.0, 0.05);
  EXPECT_NEAR(j["estimates"]["dSaz"].get<double>(), 0.0, 0.05);
  // run --calibration: Table 7's IMU compensated with its calibration navigates far better.
  const std::string common = "run --scheme fan48 --errors fan2021-table7 --noise off --duration 2h --init truth "
                             "--latitude 34 --longitude 108.9 --height '380 m' --json";
  const auto raw = run_cli(common);
  const auto cal = run_cli(common + " --calibration '" + (dir / "cal.toml") + "'");
  ASSERT_EQ(raw.code, 0) << raw.err;
  ASSERT_EQ(cal.code, 0) << cal.err;
  const double e_raw = nlohmann::json::parse(raw.out)["max_horizontal_position_error_m"].get<double>();
  const double e_cal = nlohmann::json::parse(cal.out)["max_horizontal_position_error_m"].get<double>();
  EXPECT_LT(e_cal, 0.05 * e_raw) << e_cal << " m against " << e_raw << " m";
}

TEST(CalibrateCli, BadInputIsAClearErrorAndWritesNothing) {
  const TempDir dir("calibrate_bad");
  const std::string out = dir / "cal.toml";
  const auto unknown = run_cli("calibrate x.bin --with nonlinearity,levers --out '" + out + "'");
  EXPECT_NE(unknown.code, 0);
  EXPECT_THAT(unknown.err, HasSubstr("no such file"));
  const std::string rec = simulate(dir);
  const auto opt = run_cli("calibrate '" + rec + "' --with nonlinearity,levers --out '" + out + "'");
  EXPECT_NE(opt.code, 0);
  EXPECT_THAT(opt.err, HasSubstr("--with"));
  EXPECT_THAT(opt.err, HasSubstr("unknown option 'levers'"));
  const auto ref = run_cli("calibrate '" + rec + "' --reference both");
  EXPECT_NE(ref.code, 0);
  EXPECT_THAT(ref.err, HasSubstr("--reference"));
  // No static start: the scheme turns from t = 0.
  const TempDir d2("calibrate_turning");
  const std::string turning = simulate(d2, "");
  const auto ns = run_cli("calibrate '" + turning + "' --out '" + out + "'");
  EXPECT_NE(ns.code, 0);
  EXPECT_THAT(ns.err, HasSubstr("no static start"));
  // The site missing (the PSINS record has no sidecar).
  const auto site = run_cli("calibrate '" + rinskit::test::recording("psins-fan48/imu.bin") + "' --out '" + out + "'");
  EXPECT_NE(site.code, 0);
  EXPECT_THAT(site.err, HasSubstr("--latitude"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(d2.path()) || !fs::exists(d2 / "cal.toml"));
}

// One request, whoever asks: the command line and a study job (rinskit job) calibrate the same
// file to the same estimates and 1 sigma, bit for bit (JSON keeps every double's 17 digits).
TEST(CalibrateCli, TheCommandAndAStudyJobGiveTheSameCalibration) {
  const TempDir dir("calibrate_same");
  const std::string rec = simulate(dir);
  const auto cli = run_cli("calibrate '" + rec + "' --passes 2 --json");
  ASSERT_EQ(cli.code, 0) << cli.err;
  const std::string spec = dir / "spec.json";
  std::ofstream(spec) << nlohmann::json{{"id", "c"}, {"type", "calibration"}, {"record", rec}, {"max_passes", 2}}.dump();
  const auto job = run_cli("job '" + spec + "'");
  ASSERT_EQ(job.code, 0) << job.err;
  const nlohmann::json a = nlohmann::json::parse(cli.out), b = nlohmann::json::parse(job.out);
  ASSERT_EQ(a["states"], b["states"]);
  EXPECT_EQ(a["estimates"], b["estimates"]);
  EXPECT_EQ(a["sigma"], b["sigma"]);
  EXPECT_EQ(a["static_start_s"], b["static_start_s"]);
}

// A field that does not apply is an error naming it, before any work: a recorded file is not
// simulated, so --duration, --seed, --noise and --errors' simulation meaning do not apply.
TEST(CalibrateCli, SimulationFlagsOnARecordAreErrors) {
  const TempDir dir("calibrate_applies");
  const std::string rec = simulate(dir);
  for (const char* flag : {"--duration 1h", "--seed 3", "--noise off", "--rate 200", "--start-after 1min"}) {
    const auto r = run_cli("calibrate '" + rec + "' " + flag);
    EXPECT_NE(r.code, 0) << flag;
    EXPECT_THAT(r.err, HasSubstr(std::string(flag).substr(0, std::string(flag).find(' ')))) << flag;
    EXPECT_THAT(r.err, HasSubstr("applies to a simulated record only")) << flag;
  }
  const auto g = run_cli("calibrate --simulate --gravity '9 m/s^2' --duration 10min");
  EXPECT_NE(g.code, 0);
  EXPECT_THAT(g.err, HasSubstr("--gravity"));
  const auto p = run_cli("calibrate --simulate --passes 21");
  EXPECT_NE(p.code, 0);
  EXPECT_THAT(p.err, HasSubstr("--passes"));
  const auto rp = run_cli("recalibrate --errors-after fan2021-table7 --passes 0");
  EXPECT_NE(rp.code, 0);
  EXPECT_THAT(rp.err, HasSubstr("--passes"));
}

// A simulated truth with a term the default states do not have: the defaults estimate what the
// truth has, and say so; with the states narrowed by hand, the command says what is absorbed.
TEST(CalibrateCli, DefaultsEstimateWhatTheTruthHas) {
  const std::string common = "calibrate --simulate --errors fan2021-table6 --noise off --duration 32min "
                             "--start-after 2min --passes 3 --json";
  const auto r = run_cli(common);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("estimating nonlinearity as well"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["options"], nlohmann::json::array({"nonlinearity"}));
  EXPECT_EQ(j["truth_errors"], "fan2021-table6");
  // Table 6's 10 ug biases come back to a fraction of a ug (they were 3.2-3.7 ug off without
  // the nonlinearity states, 22-27 sigma).
  for (const char* b : {"nabla_x", "nabla_y", "nabla_z"})
    EXPECT_LT(std::abs(j["errors_against_truth"][b].get<double>()), 0.5) << b;
  const auto narrowed = run_cli(common + " --with none");
  ASSERT_EQ(narrowed.code, 0) << narrowed.err;
  EXPECT_THAT(narrowed.err, HasSubstr("does not estimate: accel.nonlinearity"));
  EXPECT_THAT(nlohmann::json::parse(narrowed.out)["notes"].dump(), HasSubstr("accel.nonlinearity"));
}

}  // namespace

namespace {

// In service: 2 hours of the ocean voyage with fan48 running and Table 7's errors, noise free,
// calibrated by the aided filter with its GNSS fixes. Started from the truth with fixes it
// trusts to 0.1 m and 0.01 m/s, every one of the 21 parameters comes within 0.5% of the truth
// (measured: 0.2% at worst); from an alignment on the move with the default 1σ of the fixes,
// every error is within 3σ of the filter's. The calibration file compensates the record: its
// inertial navigation over the 2 hours stays within metres where the raw record's is 100 nmi off.
TEST(CalibrateCli, InServiceOnAVoyageWithGnssRecoversTable7) {
  const TempDir dir("calibrate_sea");
  const std::string rec = dir / "rec.bin", truth = dir / "truth.csv", gnss = dir / "gnss.csv";
  auto r = run_cli("simulate --trajectory ocean-3d --duration 2h --scheme fan48 --errors fan2021-table7 --noise off"
                   " --out '" + rec + "' --truth '" + truth + "' --gnss '" + gnss + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("calibrate '" + rec + "' --gnss '" + gnss + "' --gnss-position-noise 0.1m --gnss-velocity-noise 0.01m/s"
              " --truth '" + truth + "' --errors fan2021-table7 --json --out '" + (dir / "cal.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"].size(), 30u);
  int checked = 0;
  for (const auto& [name, truth_value] : j["truth"].items()) {
    const double t = truth_value.get<double>();
    if (t == 0.0) continue;
    EXPECT_LT(std::abs(j["estimates"][name].get<double>() - t), 5e-3 * std::abs(t)) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 21);
  // From an alignment on the move over the first 10 minutes, with the default 1σ of the fixes.
  r = run_cli("calibrate '" + rec + "' --gnss '" + gnss + "' --errors fan2021-table7 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  for (const auto& [name, truth_value] : j["truth"].items()) {
    const double e = j["estimates"][name].get<double>() - truth_value.get<double>();
    EXPECT_LT(std::abs(e), 3.0 * j["sigma"][name].get<double>()) << name;
  }
  // The file compensates the record.
  r = run_cli("navigate '" + rec + "' --calibration '" + (dir / "cal.toml") + "' --init truth --truth '" + truth +
              "' --vertical free --summary '" + (dir / "nav.json") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto nav = nlohmann::json::parse(rinskit::test::read_file(dir / "nav.json"));
  EXPECT_LT(nav["max_horizontal_position_error_m"].get<double>(), 20.0);
  // What does not apply in service is refused.
  r = run_cli("calibrate '" + rec + "' --gnss '" + gnss + "' --with nonlinearity");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--with"));
  r = run_cli("calibrate '" + rec + "' --truth '" + truth + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--truth"));
}

// --simulate --trajectory: the same simulator as `simulate --trajectory --gnss` (the fixes from the
// same --seed, the noise flags the 1σ of each fix in both), calibrated in service from the truth,
// gives the same estimates as the files `simulate` writes, calibrated with --truth: the only
// differences are the files' rounding (the fixes are written to the last bit; the truth's first
// row and the header's attitude may differ in their last digits), far below a thousandth of any 1σ.
// A voyage that cannot see a state says so and does not invent an estimate: a parked turntable
// on a ship at rest never turns the gyros, so their scale factors (Earth rate × dS, the same in
// the IMU's axes all along) cannot be told from the biases, and their 1σ stays at the prior.
TEST(CalibrateCli, InServiceSaysWhichStatesTheVoyageDidNotObserve) {
  const TempDir dir("calibrate_unobserved");
  const std::string traj = dir / "rest.toml";
  {
    std::ofstream f(traj);
    f << "name = \"rest\"\n[start]\nlatitude = \"34 deg\"\nlongitude = \"0 deg\"\n"
         "[[segment]]\nkind = \"rest\"\nduration = \"40 min\"\n";
  }
  const auto r = run_cli("calibrate --simulate --trajectory '" + traj +
                         "' --duration 30min --scheme none --errors fan2021-table7 --rate 20Hz --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("the voyage did not observe"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["unobserved"].is_array());
  std::set<std::string> un;
  for (const auto& n : j["unobserved"]) un.insert(n.get<std::string>());
  for (const char* n : {"dSgx", "dSgy", "dSgz"}) EXPECT_TRUE(un.count(n)) << n << " " << j["unobserved"].dump();
  // The navigation states are never listed, and the biases' combination with them is seen.
  for (const char* n : {"phi_E", "dv_E", "dh", "nabla_x", "nabla_y"}) EXPECT_FALSE(un.count(n)) << n;
}

TEST(CalibrateCli, SimulatedTrajectoryEqualsTheSimulatedFiles) {
  const TempDir dir("calibrate_sim_sea");
  const std::string rec = dir / "rec.bin", truth = dir / "truth.csv", gnss = dir / "gnss.csv";
  // (--start-after: calibrate --simulate's default rest is 5 min, simulate's the scheme's own.)
  const std::string common = " --duration 20min --start-after 5min --scheme fan48 --errors fan2021-table7 --seed 7 "
                             "--gnss-position-noise 0.5m --gnss-velocity-noise 0.02m/s";
  auto r = run_cli("simulate --trajectory harbour" + common + " --out '" + rec + "' --truth '" + truth +
                   "' --gnss '" + gnss + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("calibrate '" + rec + "' --gnss '" + gnss + "' --truth '" + truth + "' --errors fan2021-table7" +
              " --gnss-position-noise 0.5m --gnss-velocity-noise 0.02m/s --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json files = nlohmann::json::parse(r.out);
  r = run_cli("calibrate --simulate --trajectory harbour" + common + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("trajectory harbour simulated with GNSS fixes"));
  const nlohmann::json sim = nlohmann::json::parse(r.out);
  ASSERT_EQ(sim["states"].size(), 30u);
  int compared = 0;
  for (const auto& [name, unused] : files["truth"].items()) {
    const double value = files["estimates"][name].get<double>(), sigma = files["sigma"][name].get<double>();
    EXPECT_LT(std::abs(sim["estimates"][name].get<double>() - value), 1e-3 * sigma) << name;
    EXPECT_NEAR(sim["sigma"][name].get<double>(), sigma, 1e-3 * sigma) << name;
    ++compared;
  }
  EXPECT_EQ(compared, 21);
  // Bad input names the field.
  r = run_cli("calibrate --simulate --trajectory no-such-voyage");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--trajectory"));
  r = run_cli("calibrate --simulate --trajectory harbour --duration 2h");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--duration"));
  r = run_cli("calibrate --simulate --trajectory harbour --latitude 10");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--latitude"));
  r = run_cli("calibrate --simulate --trajectory harbour --monte-carlo 4");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--monte-carlo"));
  r = run_cli("calibrate --simulate --trajectory harbour --gyro-matrix-random-walk 1deg");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--gyro-matrix-random-walk"));
}

// The filters' sums run in the machine's widest vectors (math/ordered_sums.hpp): a whole
// calibration with every optional state, a Monte Carlo on a shared covariance and a calibration
// in service by the aided filter give the same documents to the last bit with the plain
// one-element-at-a-time kernel (RINSKIT_SIMD=scalar).
TEST(CalibrateCli, EveryKernelGivesTheSameDocument) {
  const std::vector<std::string> runs = {
      "calibrate --simulate --duration 20min --start-after 2min --with all --json",
      "calibrate --simulate --duration 20min --start-after 2min --monte-carlo 3 --threads 1 --json",
      "calibrate --simulate --trajectory harbour --duration 10min --json"};
  const auto run = [&](const char* simd) {
    if (simd != nullptr) setenv("RINSKIT_SIMD", simd, 1);
    std::vector<nlohmann::json> docs;
    for (const std::string& args : runs) {
      const auto r = run_cli(args);
      EXPECT_EQ(r.code, 0) << args << ": " << r.err;
      nlohmann::json j = r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
      j.erase("wall_time_s");
      if (j.contains("passes"))
        for (auto& p : j["passes"]) p.erase("seconds");
      docs.push_back(j);
    }
    unsetenv("RINSKIT_SIMD");
    return docs;
  };
  const auto wide = run(nullptr), plain = run("scalar");
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(wide[k], plain[k]) << runs[k];
  EXPECT_FALSE(wide[0]["estimates"].empty());
  EXPECT_FALSE(wide[2]["estimates"].empty());
}

}  // namespace
