// CLI tests of `rinskit align` and `rinskit navigate` (they run the built binary).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <vector>
#include <sstream>
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace {

namespace fs = std::filesystem;
using rinskit::Mat3;
using rinskit::Vec3;
using ::testing::HasSubstr;
namespace units = rinskit::units;

struct Result {
  int code = -1;
  std::string out;
};

// stdout and stderr together, as a user sees them.
Result run(const std::string& args) {
  const rinskit::test::CliResult r = rinskit::test::run_cli(args);
  return Result{r.code, r.out + r.err};
}

std::string lasergyro() { return rinskit::test::recording("lasergyro.imu"); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AlignCli, JsonReportOnTheLaserGyroRecording) {
  const Result r = run("align " + lasergyro() + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k :
       {"pitch_deg", "roll_deg", "heading_deg", "sigma_pitch_deg", "sigma_roll_deg", "sigma_heading_deg"})
    ASSERT_TRUE(j.contains(k)) << k;
  EXPECT_NEAR(j["heading_deg"].get<double>(), 90.6, 0.3);
  EXPECT_GT(j["sigma_heading_deg"].get<double>(), 0.0);
  EXPECT_LT(j["sigma_heading_deg"].get<double>(), 0.2);
}

TEST(AlignCli, WindowOptionsAndTextReport) {
  const Result r = run("align " + lasergyro() + " --align-start '10 min' --align-length '3 min' --coarse-length '30 s'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("ending at t = 780.00 s"));
  EXPECT_THAT(r.out, HasSubstr("heading"));
  const Result bad = run("align " + lasergyro() + " --align-length 300");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.out, HasSubstr("--align-length"));
}

TEST(AlignCli, BadFilesGiveOneLineErrors) {
  const rinskit::test::TempDir td("navcli_bad");
  const fs::path& d = td.path();
  std::ofstream(d / "t.imu") << "0 0 0 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n1 2 3 4 5\n";
  const Result r = run("align " + (d / "t.imu").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("t.imu:4: record has 5 fields"));
  const Result missing = run("align " + (d / "none.imu").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.out, HasSubstr("none.imu: no such file"));
  std::ofstream(d / "t.txt") << "hello\n";
  const Result other = run("align " + (d / "t.txt").string());
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.out, HasSubstr("unknown IMU log type"));
}

TEST(NavigateCli, LaserGyroCsvAndSummary) {
  const rinskit::test::TempDir td("navcli_lg");
  const fs::path& d = td.path();
  const Result r = run("navigate " + lasergyro() + " --out " + (d / "nav.csv").string() + " --summary " +
                       (d / "s.json").string() + " --output-rate '0.5 Hz' --frame ned");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "s.json"));
  for (const char* k : {"max_horizontal_position_error_m", "max_horizontal_position_error_nmi",
                        "final_horizontal_position_error_m", "max_attitude_error_arcsec", "duration_s"})
    ASSERT_TRUE(j.contains(k)) << k;
  for (const char* k : {"E", "N", "U"}) ASSERT_TRUE(j["max_abs_velocity_error_mps"].contains(k)) << k;
  // 31 min minus the 5-min alignment.
  EXPECT_NEAR(j["duration_s"].get<double>(), 1547.2, 1.0);
  EXPECT_NEAR(j["max_horizontal_position_error_nmi"].get<double>(),
              j["max_horizontal_position_error_m"].get<double>() / 1852.0, 1e-12);
  // A navigation-grade INS after 5 minutes' alignment: well under 1 nmi in 26 minutes.
  EXPECT_LT(j["max_horizontal_position_error_nmi"].get<double>(), 1.0);
  std::istringstream csv(slurp(d / "nav.csv"));
  std::string header;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr("vN [m/s],vE [m/s],vD [m/s]"));
  long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_NEAR(rows, 1547.2 * 0.5 + 1, 2);
  // Nothing but the two outputs in the folder: no temporary left.
  long files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

// A PSINS file of a perfect static IMU with tiny quanta (pulse counting with carry), and its truth.
void write_static_case(const fs::path& d, const Vec3& att, double seconds) {
  const rinskit::earth::Geodetic site{30.0 * units::deg, 114.0 * units::deg, 50.0};
  const Mat3 C_n_p = rinskit::a2m(att);
  const double dt = 0.01;
  const Vec3 w = C_n_p.transpose() * rinskit::earth::w_ie_n(site.lat) * dt;
  const Vec3 f = C_n_p.transpose() * Vec3(0.0, 0.0, rinskit::earth::normal_gravity(site.lat, site.h)) * dt;
  const double g = 9.78;
  const double qg = 1e-6 * units::arcsec, qa = 1e-6 * 1e-6 * g;  // 1e-6 arcsec, 1e-6 ug*s
  std::ofstream o(d / "static.imu");
  o.precision(12);
  o << "% perfect static IMU\n"
    << att.x() / units::deg << " " << att.y() / units::deg << " " << att.z() / units::deg << " 0 0 0\n"
    << site.lat / units::deg << " " << site.lon / units::deg << " " << site.h << " 0 10 " << g << "\n"
    << "1e-6 1e-6 1e-6 1e-6 1e-6 1e-6\n";
  Vec3 cw = Vec3::Zero(), ca = Vec3::Zero();  // carried remainders
  const long n = std::lround(seconds / dt);
  for (long k = 0; k < n; ++k) {
    long long c[6];
    for (int i = 0; i < 3; ++i) {
      cw(i) += w(i) / qg;
      ca(i) += f(i) / qa;
      c[i] = std::llround(cw(i));
      c[3 + i] = std::llround(ca(i));
      cw(i) -= static_cast<double>(c[i]);
      ca(i) -= static_cast<double>(c[3 + i]);
    }
    o << c[0] << " " << c[1] << " " << c[2] << " " << c[3] << " " << c[4] << " " << c[5] << "\n";
  }
  std::ofstream t(d / "truth.csv");
  t.precision(15);
  t << "# static truth\nt [s],lat [deg],lon [deg],h [m],vE [m/s],vN [m/s],vU [m/s],pitch [deg],roll "
       "[deg],yaw [deg]\n";
  for (int s = 0; s <= static_cast<int>(seconds); s += 10)
    t << s << "," << site.lat / units::deg << "," << site.lon / units::deg << "," << site.h << ",0,0,0,"
      << att.x() / units::deg << "," << att.y() / units::deg << "," << att.z() / units::deg << "\n";
}

TEST(NavigateCli, PerfectStaticImuFromTruthStaysPut) {
  const rinskit::test::TempDir td("navcli_static");
  const fs::path& d = td.path();
  const Vec3 att(2.0 * units::deg, -1.0 * units::deg, 35.0 * units::deg);
  write_static_case(d, att, 600.0);
  const Result r = run("navigate " + (d / "static.imu").string() + " --init truth --truth " +
                       (d / "truth.csv").string() + " --summary " + (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "s.json"));
  EXPECT_EQ(j["reference"], "truth file");
  EXPECT_GT(j["comparisons"].get<int>(), 50);
  // The header stores the attitude to 12 digits (1e-12 deg ≈ 4e-9 arcsec) and the quanta are
  // 1e-6 arcsec: the 10-minute errors stay far below a millimetre and a milliarcsecond.
  EXPECT_LT(j["max_horizontal_position_error_m"].get<double>(), 1e-3);
  EXPECT_LT(j["max_attitude_error_arcsec"].get<double>(), 1e-3);
  EXPECT_LT(j["max_abs_velocity_error_mps"]["E"].get<double>(), 1e-5);
}

TEST(NavigateCli, SimulatedPerfectFan48AgainstItsTruth) {
  // rinskit simulate (the imu module) → rinskit navigate: 10 minutes of fan48 at 10°/s.
  const rinskit::test::TempDir td("navcli_sim");
  const fs::path& d = td.path();
  const std::string imu = (d / "sim.csv").string(), truth = (d / "truth.csv").string();
  Result r =
      run("simulate --errors perfect --noise off --duration 10min --latitude 34deg --height 380m --out " +
          imu + " --truth " + truth);
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("navigate " + imu + " --init truth --truth " + truth + " --summary " + (d / "s.json").string() +
          " --out " + (d / "nav.csv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(d / "s.json"));
  EXPECT_EQ(j["reference"], "truth file");
  EXPECT_EQ(j["comparisons"].get<int>(), 600);  // the truth's 1 Hz rows after t = 0
  // The 1-hour rotating bounds of tests/nav scaled to 10 minutes (measured: 3e-7 m, 2e-8″).
  EXPECT_LT(j["max_horizontal_position_error_m"].get<double>(), 1e-3);
  EXPECT_LT(j["max_attitude_error_arcsec"].get<double>(), 2e-5);
}

TEST(AlignCli, SimulatedTurningImuAgainstItsTruth) {
  // fan48 turns from t = 0: the coarse part works in the body frame through the encoder angles.
  const rinskit::test::TempDir td("navcli_simalign");
  const fs::path& d = td.path();
  const std::string imu = (d / "sim.csv").string(), truth = (d / "truth.csv").string();
  Result r = run(
      "simulate --errors perfect --noise off --duration 6min --latitude 34deg --heading 30deg --pitch 1deg"
      " --out " +
      imu + " --truth " + truth);
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("align " + imu + " --json --truth " + truth);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["heading_deg"].get<double>(), 30.0, 1e-3);
  EXPECT_NEAR(j["pitch_deg"].get<double>(), 1.0, 1e-4);
  // Exact data: the errors are far inside the 1σ (a few % at most, as in tests/nav).
  for (const char* k : {"pitch", "roll", "heading"}) {
    const double e = std::abs(j[std::string("error_") + k + "_deg"].get<double>());
    EXPECT_LT(e, 0.05 * j[std::string("sigma_") + k + "_deg"].get<double>()) << k;
  }
}

TEST(NavigateCli, ErrorMidFileLeavesNoOutput) {
  const rinskit::test::TempDir td("navcli_mid");
  const fs::path& d = td.path();
  write_static_case(d, Vec3::Zero(), 20.0);
  std::ofstream(d / "static.imu", std::ios::app) << "1 2 three 4 5 6\n";
  const Result r = run("navigate " + (d / "static.imu").string() + " --init truth --out " +
                       (d / "nav.csv").string() + " --summary " + (d / "s.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("static.imu:2005: field 'gyro z': 'three' is not an integer"));
  EXPECT_FALSE(fs::exists(d / "nav.csv"));
  EXPECT_FALSE(fs::exists(d / "s.json"));
  long files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // the inputs only
}

TEST(NavigateCli, BadFlagsAreNamed) {
  const rinskit::test::TempDir td("navcli_flags");
  const fs::path& d = td.path();
  write_static_case(d, Vec3::Zero(), 2.0);
  const std::string imu = (d / "static.imu").string();
  Result r = run("navigate " + imu + " --init truth --frame xyz");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--frame"));
  r = run("navigate " + imu + " --init truth --output-rate 5");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--output-rate"));
  r = run("navigate " + imu + " --init truth --truth " + (d / "none.csv").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("none.csv"));
}

// ---- The rest check of the alignment window (imu/rest_detector.hpp) ---------------------------

std::string fan48_psins() {
  return "'" + rinskit::test::recording("psins-fan48/imu.bin") + "' --latitude 34 --longitude 108.9 --height '380 m'";
}

TEST(AlignCli, TheDefaultWindowEndsWhereThePsinsFan48RecordStartsToTurn) {
  // 62 s at rest, then the scheme, no encoder angles: the 5-minute window used to give roll
  // +89.99° with a 1σ of 0.00023°. The truth is level with yaw 0 (its README).
  const rinskit::test::CliResult r = rinskit::test::run_cli("align " + fan48_psins() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("turns from t = 61."));
  EXPECT_THAT(r.err, HasSubstr("the alignment window ends there"));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["roll_deg"].get<double>(), 0.0, 0.03);
  EXPECT_NEAR(j["pitch_deg"].get<double>(), 0.0, 0.03);
  EXPECT_NEAR(j["window_shortened_at_s"].get<double>(), 61.7, 0.3);
  EXPECT_THAT(j["note"].get<std::string>(), HasSubstr("turns from t = 61."));
}

TEST(AlignCli, AGivenWindowOverTurnsIsAnErrorNamingWhereTheTurningStarts) {
  const rinskit::test::CliResult r = rinskit::test::run_cli("align " + fan48_psins() + " --align-length '5 min'");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("field '--align-length'"));
  EXPECT_THAT(r.err, HasSubstr("turns from t = 61."));
  EXPECT_THAT(r.err, HasSubstr("no encoder angles"));
  // Inside the static start it aligns, with no note.
  const rinskit::test::CliResult ok = rinskit::test::run_cli("align " + fan48_psins() + " --align-length '60 s' --coarse-length '30 s'");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.err, ::testing::Not(HasSubstr("note:")));
}

TEST(AlignCli, TheShakingLaserGyroRecordAlignsOverItsWholeDefaultWindow) {
  const rinskit::test::CliResult r = rinskit::test::run_cli("align " + lasergyro() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("note:")));
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("window_shortened_at_s"));
  EXPECT_NEAR(j["window_end_s"].get<double>(), 300.0, 0.02);
}

TEST(NavigateCli, ThePsinsFan48RecordNavigatesFromItsStaticStart) {
  const rinskit::test::TempDir d("navigate_fan48_rest");
  const std::string summary = d / "summary.json";
  const rinskit::test::CliResult r =
      rinskit::test::run_cli("navigate " + fan48_psins() + " --summary '" + summary + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("turns from t = 61."));
  const auto j = nlohmann::json::parse(slurp(summary));
  EXPECT_THAT(j["alignment"]["note"].get<std::string>(), HasSubstr("the alignment window ends there"));
  EXPECT_NEAR(j["alignment"]["window_shortened_at_s"].get<double>(), 61.7, 0.3);
  // Before: 7.2 km, from an attitude 90° off. Measured now: 1.70 km over 912 s, the
  // uncalibrated IMU's (PSINS's applied errors: 300 µg, 0.3 °/h, 0.46° of heading error).
  EXPECT_LT(j["max_horizontal_position_error_m"].get<double>(), 2000.0);
}

// The last row's height error [m] of a navigation CSV (its column dU [m]); NaN without one.
double final_height_error(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, header, last;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    (header.empty() ? header : last) = line;
  }
  const std::vector<std::string> names = rinskit::test::csv_cells(header);
  const std::vector<std::string> cells = rinskit::test::csv_cells(last);
  const auto it = std::find(names.begin(), names.end(), "dU [m]");
  if (it == names.end() || cells.size() != names.size()) return std::nan("");
  return std::stod(cells[static_cast<size_t>(it - names.begin())]);
}

// A new user's case (issue 14): a 20-minute trajectory simulated by the PSINS toolbox (perfect
// IMU, 20 Hz; data/recordings/psins-trajectory/README.md), navigated pure inertial with a free
// vertical channel. The record's gravity is PSINS's model, 5.4e-6 m/s^2 above WGS-84 normal
// gravity at the start: with PSINS's value there (--gravity) rinskit is at PSINS's own level,
// without it the free vertical channel runs away. PSINS's own navigation of the record:
// 0.189 m horizontal, 0.315 m vertical, 7.2e-4 m/s vertical velocity at the end.
TEST(NavigateCli, ThePsinsTrajectoryNavigatesAtPsinsLevelWithItsGravity) {
  const rinskit::test::TempDir td("navigate_psins_trajectory");
  const fs::path& d = td.path();
  const std::string base = "navigate '" + rinskit::test::recording("psins-trajectory/trajectory.imu") +
                           "' --init truth --truth '" +
                           rinskit::test::recording("psins-trajectory/truth.csv") + "' --vertical free";
  const std::string psins_gravity = " --gravity '9.7953250876 m/s^2'";  // PSINS earth() at the start
  struct Case {
    std::string name, flags;
    double horizontal_m = 0, height_m = 0, v_up_mps = 0;
  };
  std::vector<Case> cases = {{"with", psins_gravity}, {"without", ""},
                             {"with1", psins_gravity + " --samples-per-update 1"},
                             {"without1", " --samples-per-update 1"}};
  for (Case& c : cases) {
    const Result r = run(base + c.flags + " --summary '" + (d / (c.name + ".json")).string() + "' --out '" +
                         (d / (c.name + ".csv")).string() + "'");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(slurp(d / (c.name + ".json")));
    EXPECT_EQ(j["comparisons"].get<int>(), 1200) << c.name;
    c.horizontal_m = j["final_horizontal_position_error_m"].get<double>();
    c.v_up_mps = j["max_abs_velocity_error_mps"]["U"].get<double>();
    c.height_m = std::abs(final_height_error(d / (c.name + ".csv")));
  }
  const Case &with = cases[0], &without = cases[1], &with1 = cases[2], &without1 = cases[3];
  // With PSINS's gravity (measured 0.49 m, 1.1e-3 m/s): near PSINS's 0.315 m; the 0.28 m that
  // WGS-84's height gradient, 0.37% steeper than PSINS's, leaves over the 113 m climb is in it.
  EXPECT_LT(with.height_m, 1.0);
  EXPECT_LT(with.v_up_mps, 2e-3);
  // Without (measured 6.0 m, 0.0135 m/s): the 5.4e-6 m/s^2 through the vertical instability.
  EXPECT_GT(without.height_m, 4.0);
  EXPECT_GT(without.v_up_mps, 1e-2);
  // Horizontally (measured 0.180 m; PSINS 0.189 m) both navigators see the same error of
  // two-sample updates on PSINS's 20 Hz increments; one sample per update removes it
  // (0.019 m), and then the vertical error's Coriolis coupling shows without --gravity (0.232 m).
  EXPECT_LT(with.horizontal_m, 0.25);
  EXPECT_LT(with1.horizontal_m, 0.05);
  EXPECT_GT(without1.horizontal_m, 0.15);
  EXPECT_LT(with1.height_m, 1.0);
  EXPECT_GT(without.height_m, 8.0 * with.height_m);
}

}  // namespace

namespace {

// rinskit simulate on a trajectory with GNSS fixes and a velocity log → rinskit navigate aided:
// the fixes bound the position error to their noise's level; the smoother does better in the
// outage; the summary carries the aiding section and the CSV the filter's 1σ.
TEST(NavigateCli, AidedByGnssOnTheHarbourTrajectory) {
  const rinskit::test::TempDir td("navcli_aided");
  const fs::path& d = td.path();
  const std::string imu = (d / "imu.csv").string(), truth = (d / "truth.csv").string(),
                    gnss = (d / "gnss.csv").string(), vel = (d / "vel.csv").string();
  Result r = run("simulate --trajectory harbour --duration 10min --errors fan2021-table6 --error-terms "
                 "gyro.bias,accel.bias,gyro.angle_random_walk,accel.velocity_random_walk --out " +
                 imu + " --truth " + truth + " --gnss " + gnss +
                 " --gnss-position-noise 1m --gnss-velocity-noise 0.05m/s --gnss-outages 300s-420s"
                 " --gnss-lever-arm 0m,2m,10m --velocity-log " + vel);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string base = "navigate " + imu + " --init truth --truth " + truth + " --gnss " + gnss;
  r = run(base + " --summary " + (d / "f.json").string() + " --out " + (d / "nav.csv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("aided: 481 GNSS fixes"));
  const auto f = nlohmann::json::parse(slurp(d / "f.json"));
  EXPECT_EQ(f["aiding"]["mode"], "filter");
  EXPECT_EQ(f["vertical_channel"], "free");  // the default with fixes
  EXPECT_EQ(f["aiding"]["states"].size(), 15u);
  // The sensor estimates by state name, in calibrate's units.
  EXPECT_EQ(f["aiding"]["units"]["eps_x"], "deg/h");
  EXPECT_EQ(f["aiding"]["units"]["nabla_z"], "ug");
  EXPECT_NEAR(f["aiding"]["estimates"]["nabla_z"].get<double>(), 10.0, 10.0);  // Table 6: 10 ug
  EXPECT_NEAR(f["gravity_m_s2"].get<double>(), rinskit::earth::normal_gravity(36.06 * units::deg, 0.0), 1e-5);
  // A surveyed gravity is used as given.
  r = run(base + " --gravity 9.8m/s^2 --summary " + (d / "g.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NEAR(nlohmann::json::parse(slurp(d / "g.json"))["gravity_m_s2"].get<double>(), 9.8, 1e-12);
  r = run(base + " --gravity 5m/s^2");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--gravity"));
  const double filtered = f["max_horizontal_position_error_m"].get<double>();
  EXPECT_LT(filtered, 15.0);  // a 2-minute outage (measured about 5 m)
  EXPECT_LT(f["final_horizontal_position_error_m"].get<double>(), 3.0);
  const std::string csv = slurp(d / "nav.csv");
  EXPECT_THAT(csv, HasSubstr(",sigma_E [m],sigma_N [m],sigma_U [m],sigma_vE [m/s]"));
  // The smoother bridges the outage.
  r = run(base + " --smooth --summary " + (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto s = nlohmann::json::parse(slurp(d / "s.json"));
  EXPECT_TRUE(s["aiding"]["smoothed"].get<bool>());
  EXPECT_GT(s["aiding"]["smoother_bytes_per_epoch"].get<int>(), 1000);
  EXPECT_LT(s["max_horizontal_position_error_m"].get<double>(), 0.5 * filtered);
  EXPECT_NEAR(s["aiding"]["forward"]["max_horizontal_position_error_m"].get<double>(), filtered, 1e-9);
  // Aided by the velocity log with its states beside the fixes; damped by the log alone.
  r = run(base + " --velocity-log " + vel + " --velocity-log-states --summary " + (d / "v.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("velocity log: scale"));
  r = run("navigate " + imu + " --init truth --truth " + truth + " --velocity-log " + vel + " --damping");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("damped by the velocity log's velocity (601 readings)"));
}

// Each bad aid is a one-line error naming the file, line and field before any navigation.
TEST(NavigateCli, BadAidsAreNamedBeforeAnyWork) {
  const rinskit::test::TempDir td("navcli_badaid");
  const fs::path& d = td.path();
  const std::string imu = (d / "imu.csv").string();
  Result r = run("simulate --trajectory land --duration 20s --errors perfect --noise off --out " + imu);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string head = "# rinskit gnss 1\nt [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "1,30,120,0,0,0,0\n0.5,30,120,0,0,0,0\n", "not after"},
      {head + "1,30,120,0,0,0\n", ".csv:3: field 'record 1': expected 7 fields"},
      {head + "1,nan,120,0,0,0,0\n", "lat"},
      {head + "1,95,120,0,0,0,0\n", "beyond the poles"},
      {"# rinskit gnss 1\nt [s],lat [rad],lon [deg],h [m]\n", "[deg]"},
  };
  int i = 0;
  for (const auto& [text, want] : cases) {
    const std::string g = (d / fmt::format("g{}.csv", i++)).string();
    std::ofstream(g) << text;
    r = run("navigate " + imu + " --init truth --gnss " + g + " --out " + (d / "nav.csv").string());
    EXPECT_EQ(r.code, 1) << text;
    EXPECT_THAT(r.out, HasSubstr(g)) << text;
    EXPECT_THAT(r.out, HasSubstr(want)) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(fs::exists(d / "nav.csv"));
  }
  // A fix after the record's end: a binary log says its length, so this is known at once.
  const std::string bin = (d / "imu.bin").string();
  r = run("simulate --trajectory land --duration 20s --errors perfect --noise off --out " + bin);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string late = (d / "late.csv").string();
  std::ofstream(late) << head << "1,34,108.9,380,0,0,0\n50,34,108.9,380,0,0,0\n";
  r = run("navigate " + bin + " --init truth --gnss " + late);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("late.csv:4"));
  EXPECT_THAT(r.out, HasSubstr("outside the IMU record's time"));
  const std::string v = (d / "v.csv").string();
  std::ofstream(v) << "# rinskit velocity 1\nt [s],v_E [m/s],v_N [m/s],v_U [m/s]\n1,0,0,0\n";
  r = run("navigate " + imu + " --init truth --velocity-log " + v);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("must be body-frame v_x, v_y, v_z"));
  r = run("navigate " + imu + " --init truth --damping");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--damping"));
  r = run("navigate " + imu + " --init truth --smooth");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--smooth"));
  r = run("navigate " + imu + " --init truth --gnss " + (d / "g0.csv").string() + " --gnss-position-noise 0m");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--gnss-position-noise"));
}

}  // namespace

namespace {

// --init gnss: aligned on the move by the fixes' velocities over the window (the land vehicle's
// acceleration), then navigated aided; a window at rest is refused with the reason.
TEST(NavigateCli, AlignedOnTheMoveByGnssVelocity) {
  const rinskit::test::TempDir td("navcli_motion");
  const fs::path& d = td.path();
  const std::string imu = (d / "imu.bin").string(), truth = (d / "truth.csv").string(),
                    gnss = (d / "gnss.csv").string();
  Result r = run("simulate --trajectory land --duration 8min --errors fan2021-table6 --out " + imu + " --truth " +
                 truth + " --gnss " + gnss + " --gnss-position-noise 1m --gnss-velocity-noise 0.05m/s"
                 " --gnss-lever-arm 0m,1m,1.5m");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("navigate " + imu + " --init gnss --align-start 300s --align-length 140s --gnss " + gnss + " --truth " +
          truth + " --summary " + (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("aligned on the move from 300 s to 440 s by 141 fixes"));
  const auto j = nlohmann::json::parse(slurp(d / "s.json"));
  EXPECT_EQ(j["init"], "gnss");
  EXPECT_EQ(j["motion_alignment"]["fixes"].get<int>(), 141);
  EXPECT_LT(std::abs(j["motion_alignment"]["heading_deg"].get<double>()), 0.5);  // true heading 0 deg
  EXPECT_LT(j["motion_alignment"]["sigma_arcsec"][2].get<double>(), 3600.0);
  EXPECT_LT(j["max_horizontal_position_error_m"].get<double>(), 5.0);
  r = run("navigate " + imu + " --init gnss --align-start 0s --align-length 30s --gnss " + gnss);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--align-start"));
  EXPECT_THAT(r.out, HasSubstr("hardly accelerates or turns"));
  r = run("navigate " + imu + " --init gnss");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--gnss"));
}

}  // namespace

namespace {

// --zupt: zero-velocity updates while the harbour's vessel is at its berth (the first 120 s).
// Table 7's 50 µg accelerometer biases drive the free inertial velocity to centimetres per
// second there; the updates hold it to millimetres per second.
TEST(NavigateCli, ZeroVelocityUpdatesAtTheBerth) {
  const rinskit::test::TempDir td("navcli_zupt");
  const fs::path& d = td.path();
  const std::string imu = (d / "imu.bin").string(), truth = (d / "truth.csv").string();
  Result r = run("simulate --trajectory harbour --duration 115s --errors fan2021-table7 --noise off --out " + imu +
                 " --truth " + truth);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string base = "navigate " + imu + " --init truth --truth " + truth;
  r = run(base + " --summary " + (d / "free.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run(base + " --zupt 0s-120s --velocity-noise 0.005m/s --summary " + (d / "zupt.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto f = nlohmann::json::parse(slurp(d / "free.json")), z = nlohmann::json::parse(slurp(d / "zupt.json"));
  const auto horizontal = [](const nlohmann::json& j) {
    return std::hypot(j["max_abs_velocity_error_mps"]["E"].get<double>(), j["max_abs_velocity_error_mps"]["N"].get<double>());
  };
  EXPECT_GE(z["aiding"]["zero_velocity_updates"].get<int>(), 110);
  EXPECT_GT(horizontal(f), 0.01);
  EXPECT_LT(horizontal(z), 0.3 * horizontal(f));
  r = run(base + " --zupt 120s-10s");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("--zupt"));
}

}  // namespace
