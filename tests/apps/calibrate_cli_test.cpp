// CLI tests of `rinskit calibrate` and `rinskit compensate`, and of --calibration on run and
// navigate (they run the built binary on records it simulates).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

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
  EXPECT_EQ(j["schema"], "rinskit.calibration/1");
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
                             "--latitude 34 --longitude 108.9 --height '380 m' --summary -";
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

}  // namespace
