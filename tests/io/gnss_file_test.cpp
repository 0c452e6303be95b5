#include "rinskit/io/gnss_file.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {

std::string read(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(GnssFile, MagicHeaderColumnsAndRows) {
  test::TempDir dir("gnss_file");
  {
    GnssWriter w(dir / "g.csv", Vec3(0.0, 2.5, 12.0), {{"seed", "3"}});
    traj::GnssFix f;
    f.t = 1.0;
    f.position = {0.5, 2.0, 10.0};
    f.v_n = Vec3(1.0, 2.0, -0.5);
    w.write(f);
    EXPECT_FALSE(std::filesystem::exists(dir / "g.csv"));  // nothing before commit
    w.commit();
  }
  const std::string g = read(dir / "g.csv");
  EXPECT_EQ(g.rfind("# rinskit gnss 1\n# lever_arm = 0 2.5 12 m\n", 0), 0u) << g;
  EXPECT_NE(g.find("# seed = 3\n"), std::string::npos);
  EXPECT_NE(g.find("t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n1,28.64788975654116,"),
            std::string::npos)
      << g;
  {
    VelocityLogWriter v(dir / "v.csv", {});
    v.write(0.5, Vec3(0.0, 7.0, 0.01));
    v.commit();
  }
  const std::string s = read(dir / "v.csv");
  EXPECT_EQ(s.rfind("# rinskit velocity 1\n", 0), 0u);
  EXPECT_NE(s.find("t [s],v_x [m/s],v_y [m/s],v_z [m/s]\n0.5,0,7,0.01\n"), std::string::npos) << s;
}

void write_text(const std::string& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// what() of the InputError that reading the whole file throws, or "(no error)".
std::string gnss_error(const std::string& p, double t_begin = -kInf, double t_end = kInf) {
  try {
    GnssReader r(p, t_begin, t_end);
    traj::GnssFix f;
    while (r.next(&f)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string velocity_error(const std::string& p, double t_begin = -kInf, double t_end = kInf) {
  try {
    VelocityLogReader r(p, t_begin, t_end);
    double t = 0;
    Vec3 v;
    while (r.next(&t, &v)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A bad input: the file's text, the line its error names, and what the message must say.
struct Bad {
  const char* name;
  std::string text;
  int line;
  std::vector<std::string> says;
};

void expect_errors(const std::vector<Bad>& cases,
                   std::string (*error_of)(const std::string&, double, double)) {
  test::TempDir dir("gnss_reader");
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string p = dir / (std::string(c.name) + ".csv");
    write_text(p, c.text);
    const std::string what = error_of(p, -kInf, kInf);
    EXPECT_THAT(what, ::testing::HasSubstr(fmt::format("{}:{}: ", p, c.line)));
    for (const std::string& s : c.says) EXPECT_THAT(what, ::testing::HasSubstr(s));
  }
}

const std::string kGnssHead = "# rinskit gnss 1\n# lever_arm = 0 2 12 m\n";
const std::string kGnssColumns = "t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n";
const std::string kGnssRow = "1,30,120,10,0.5,1,0\n";
const std::string kVelHead = "# rinskit velocity 1\n# frame = body (x right, y forward, z up)\n";
const std::string kVelColumns = "t [s],v_x [m/s],v_y [m/s],v_z [m/s]\n";
const std::string kVelRow = "1,0,7,0.01\n";

TEST(GnssReader, ReadsBackWhatTheWriterWrote) {
  test::TempDir dir("gnss_reader");
  const std::string p = dir / "g.csv";
  const Vec3 lever(0.1, -2.5, 12.3);
  const LogInfo info = {{"errors", "fan2021-table6"}, {"seed", "3"}};
  std::vector<traj::GnssFix> fixes;
  for (int k = 0; k < 50; ++k) {
    traj::GnssFix f;
    f.t = 0.1 * k + 1e-7;
    f.position = {(28.2 + 0.37 * k) * units::deg - 1e-9 * k, (-120.0 + 7.1 * k) * units::deg,
                  -3.0 + 0.123 * k};
    f.v_n = Vec3(1.0 / 3.0 * k, -2e-5 * k, 0.1 + k);
    fixes.push_back(f);
  }
  GnssWriter w(p, lever, info);
  for (const auto& f : fixes) w.write(f);
  w.commit();

  GnssReader r(p);
  EXPECT_EQ(r.path(), p);
  EXPECT_EQ(r.lever_arm_b(), lever);
  EXPECT_EQ(r.info(), info);  // lever_arm and lever_arm_frame are the reader's, not info
  EXPECT_TRUE(r.has_velocity());
  traj::GnssFix f;
  for (const auto& want : fixes) {
    ASSERT_TRUE(r.next(&f));
    EXPECT_EQ(f.t, want.t);
    EXPECT_EQ(f.position.h, want.position.h);
    EXPECT_EQ(f.v_n, want.v_n);
    // The file holds degrees, printed exactly; rad -> deg -> rad may differ in the last bit.
    EXPECT_DOUBLE_EQ(f.position.lat, want.position.lat);
    EXPECT_DOUBLE_EQ(f.position.lon, want.position.lon);
  }
  EXPECT_FALSE(r.next(&f));
  EXPECT_FALSE(r.next(&f));
}

TEST(GnssReader, FileWithoutVelocityColumns) {
  test::TempDir dir("gnss_reader");
  const std::string p = dir / "g.csv";
  write_text(p,
             "# rinskit gnss 1\n# a comment without a value\n# receiver = u-blox F9P\n"
             "t [s],lat [deg],lon [deg],h [m]\n0.5,28.5,-90.25,12\n\n1.5,-28.5,359.5,-11000\n");
  GnssReader r(p);
  EXPECT_FALSE(r.has_velocity());
  EXPECT_EQ(r.lever_arm_b(), Vec3::Zero());
  EXPECT_EQ(r.info(), (LogInfo{{"receiver", "u-blox F9P"}}));
  traj::GnssFix f;
  f.v_n = Vec3(1, 2, 3);
  ASSERT_TRUE(r.next(&f));
  EXPECT_EQ(f.t, 0.5);
  EXPECT_EQ(f.position.lat, 28.5 * units::deg);
  EXPECT_EQ(f.position.lon, -90.25 * units::deg);
  EXPECT_EQ(f.position.h, 12.0);
  EXPECT_EQ(f.v_n, Vec3::Zero());
  ASSERT_TRUE(r.next(&f));  // the blank line is skipped
  EXPECT_EQ(f.t, 1.5);
  EXPECT_EQ(f.position.lon, 359.5 * units::deg);
  EXPECT_FALSE(r.next(&f));
}

TEST(GnssReader, HeaderWithoutFixesHasNoFix) {
  test::TempDir dir("gnss_reader");
  const std::string p = dir / "g.csv";
  write_text(p, kGnssHead + kGnssColumns);
  GnssReader r(p, 0.0, 3600.0);
  traj::GnssFix f;
  EXPECT_FALSE(r.next(&f));
  EXPECT_EQ(r.lever_arm_b(), Vec3(0, 2, 12));
}

TEST(GnssReader, RejectsAFixOutsideTheImuRecord) {
  test::TempDir dir("gnss_reader");
  const std::string p = dir / "g.csv";
  write_text(p, kGnssHead + kGnssColumns + "0,30,120,10,0,0,0\n3600,30,120,10,0,0,0\n5000,30,120,10,0,0,0\n");
  const std::string what = gnss_error(p, 0.0, 3600.0);
  EXPECT_THAT(what, ::testing::HasSubstr(p + ":6: field 't [s]': "));
  EXPECT_THAT(what, ::testing::HasSubstr("fix at t = 5000 s is outside the IMU record's time 0..3600 s"));
  EXPECT_THAT(gnss_error(p, 1.0, 3600.0), ::testing::HasSubstr(p + ":4: "));
  EXPECT_EQ(gnss_error(p, 0.0, 5000.0), "(no error)");
  EXPECT_THROW(GnssReader(p, 10.0, 0.0), std::invalid_argument);
}

TEST(GnssReader, MissingFileIsAnInputError) {
  test::TempDir dir("gnss_reader");
  EXPECT_THAT(gnss_error(dir / "absent.csv"), ::testing::HasSubstr("absent.csv: cannot open the file"));
  EXPECT_THAT(velocity_error(dir / "absent.csv"), ::testing::HasSubstr("absent.csv: cannot open the file"));
}

TEST(GnssReader, RejectsBadInput) {
  const std::string h = kGnssHead, c = kGnssColumns, ok = kGnssRow;
  const std::string c4 = "t [s],lat [deg],lon [deg],h [m]\n";
  expect_errors(
      {
          {"empty", "", 1, {"the file is empty", "'# rinskit gnss 1'"}},
          {"not-gnss",
           "time,lat,lon\n",
           1,
           {"not a rinskit GNSS fix file", "'# rinskit gnss 1'", "got 'time,lat,lon'"}},
          {"version-2",
           "# rinskit gnss 2\n" + c + ok,
           1,
           {"version '2'", "not supported", "'# rinskit gnss 1'"}},
          {"a-velocity-log", kVelHead + kVelColumns, 1, {"velocity log", "'# rinskit gnss 1'"}},
          {"no-columns", h, 2, {"without a column line"}},
          {"lat-in-rad",
           h + "t [s],lat [rad],lon [deg],h [m]\n" + ok,
           3,
           {"field 'column 2'", "expected 'lat [deg]'", "got 'lat [rad]'", "must be [deg]"}},
          {"no-unit",
           h + "t [s],lat [deg],lon [deg],h\n",
           3,
           {"field 'column 4'", "expected 'h [m]'", "[m] is missing"}},
          {"body-velocity",
           h + "t [s],lat [deg],lon [deg],h [m],v_x [m/s],v_y [m/s],v_z [m/s]\n",
           3,
           {"field 'column 5'", "expected 'v_E [m/s]'", "ENU", "velocity log"}},
          {"two-velocities",
           h + "t [s],lat [deg],lon [deg],h [m],v_E [m/s]\n",
           3,
           {"field 'column 6'", "'v_N [m/s]' is missing", "got 5"}},
          {"three-columns", h + "t [s],lat [deg],lon [deg]\n", 3, {"field 'column 4'", "'h [m]' is missing"}},
          {"extra-column",
           h + "t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s],sats\n",
           3,
           {"field 'column 8'", "'sats' is one too many"}},
          {"missing-field",
           h + c + ok + "2,30,120,10,0.5,1\n",
           5,
           {"field 'record 2'", "expected 7 fields", "got 6", "missing"}},
          {"extra-field",
           h + c4 + "2,30,120,10,0.5\n",
           4,
           {"field 'record 1'", "expected 4 fields", "extra field"}},
          {"not-a-number",
           h + c + "1,30,12O,10,0,0,0\n",
           4,
           {"field 'lon [deg]'", "expected a number, got '12O'"}},
          {"empty-field", h + c + "1,30,120,,0,0,0\n", 4, {"field 'h [m]'", "expected a number, got ''"}},
          {"nan", h + c + "1,30,120,10,nan,0,0\n", 4, {"field 'v_E [m/s]'", "'nan'", "finite"}},
          {"infinite", h + c + "1,inf,120,10,0,0,0\n", 4, {"field 'lat [deg]'", "'inf'", "finite"}},
          {"backwards",
           h + c + "2,30,120,10,0,0,0\n1,30,120,10,0,0,0\n",
           5,
           {"field 't [s]'", "increase strictly", "1 s is not after the previous 2 s (line 4)"}},
          {"repeated", h + c + ok + ok, 5, {"increase strictly", "previous 1 s"}},
          {"beyond-the-poles",
           h + c + "1,90.5,120,10,0,0,0\n",
           4,
           {"field 'lat [deg]'", "90.5 deg", "beyond the poles"}},
          {"south-of-the-pole", h + c4 + "1,-91,120,10\n", 4, {"beyond the poles"}},
          {"longitude",
           h + c + "1,30,-361,10,0,0,0\n",
           4,
           {"field 'lon [deg]'", "-361 deg", "-360..360 deg"}},
          {"deep", h + c + "1,30,120,-13000,0,0,0\n", 4, {"field 'h [m]'", "-13000 m", "-12000..1e6 m"}},
          {"high", h + c + "1,30,120,2e6,0,0,0\n", 4, {"field 'h [m]'", "2000000 m", "-12000..1e6 m"}},
          {"lever-arm-in-cm",
           "# rinskit gnss 1\n# lever_arm = 0 200 1200 cm\n" + c,
           2,
           {"field 'lever_arm'", "the unit must be m, got 'cm'", "'x y z m'"}},
          {"lever-arm-without-unit",
           "# rinskit gnss 1\n# lever_arm = 0 2 12\n" + c,
           2,
           {"field 'lever_arm'", "the unit is missing"}},
          {"lever-arm-not-a-number",
           "# rinskit gnss 1\n# lever_arm = 0 two 12 m\n" + c,
           2,
           {"field 'lever_arm'", "'two' is not a number"}},
          {"lever-arm-two-numbers",
           "# rinskit gnss 1\n# lever_arm = 0 2 m\n" + c,
           2,
           {"field 'lever_arm'", "'x y z m'"}},
          {"lever-arm-nan", "# rinskit gnss 1\n# lever_arm = 0 nan 12 m\n" + c, 2, {"not a finite number"}},
          {"lever-arm-twice",
           h + "# lever_arm = 0 0 0 m\n" + c,
           3,
           {"field 'lever_arm'", "stated twice (first on line 2)"}},
          {"lever-arm-in-enu",
           h + "# lever_arm_frame = ENU\n" + c,
           3,
           {"field 'lever_arm_frame'", "body frame"}},
          {"truncated", h + c + ok + "2,30,120,10,0,0", 5, {"field 'record 2'", "truncated"}},
      },
      gnss_error);
}

TEST(VelocityLogReader, ReadsBackWhatTheWriterWrote) {
  test::TempDir dir("velocity_reader");
  const std::string p = dir / "v.csv";
  const LogInfo info = {{"seed", "3"}};
  VelocityLogWriter w(p, info);
  std::vector<std::pair<double, Vec3>> samples;
  for (int k = 0; k < 50; ++k)
    samples.emplace_back(0.1 * k - 2.0, Vec3(1.0 / 7.0 * k, 7.0 + 1e-9 * k, -0.01 * k));
  for (const auto& [t, v] : samples) w.write(t, v);
  w.commit();
  VelocityLogReader r(p, -2.0, 10.0);
  EXPECT_EQ(r.path(), p);
  EXPECT_EQ(r.info(), info);  // the frame is the reader's
  double t = 0;
  Vec3 v;
  for (const auto& [want_t, want_v] : samples) {
    ASSERT_TRUE(r.next(&t, &v));
    EXPECT_EQ(t, want_t);
    EXPECT_EQ(v, want_v);
  }
  EXPECT_FALSE(r.next(&t, &v));
}

TEST(VelocityLogReader, WithoutAFrameKeyAndWithoutSamples) {
  test::TempDir dir("velocity_reader");
  const std::string p = dir / "v.csv";
  write_text(p, "# rinskit velocity 1\n" + kVelColumns);
  VelocityLogReader r(p);
  double t = 0;
  Vec3 v;
  EXPECT_FALSE(r.next(&t, &v));
  EXPECT_TRUE(r.info().empty());
}

TEST(VelocityLogReader, RejectsASampleOutsideTheImuRecord) {
  test::TempDir dir("velocity_reader");
  const std::string p = dir / "v.csv";
  write_text(p, kVelHead + kVelColumns + "-1,0,0,0\n1,0,0,0\n");
  const std::string what = velocity_error(p, 0.0, 3600.0);
  EXPECT_THAT(what, ::testing::HasSubstr(p + ":4: field 't [s]': "));
  EXPECT_THAT(what, ::testing::HasSubstr("sample at t = -1 s is outside the IMU record's time 0..3600 s"));
  EXPECT_EQ(velocity_error(p, -1.0, 1.0), "(no error)");
  EXPECT_THROW(VelocityLogReader(p, 0.0, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(VelocityLogReader, RejectsBadInput) {
  const std::string h = kVelHead, c = kVelColumns, ok = kVelRow;
  expect_errors(
      {
          {"empty", "", 1, {"the file is empty", "'# rinskit velocity 1'"}},
          {"version-3",
           "# rinskit velocity 3\n" + c,
           1,
           {"version '3'", "not supported", "'# rinskit velocity 1'"}},
          {"a-gnss-file", kGnssHead + kGnssColumns, 1, {"GNSS fix file", "'# rinskit velocity 1'"}},
          {"an-imu-log", "# rinskit imu log 1\n", 1, {"IMU log", "'# rinskit velocity 1'"}},
          {"enu-frame",
           "# rinskit velocity 1\n# frame = ENU\n" + c,
           2,
           {"field 'frame'", "the velocity log must be in the body frame", "got 'ENU'"}},
          {"frame-twice", h + "# frame = body\n" + c, 3, {"field 'frame'", "stated twice"}},
          {"enu-columns",
           h + "t [s],v_E [m/s],v_N [m/s],v_U [m/s]\n",
           3,
           {"field 'column 2'", "expected 'v_x [m/s]'", "body-frame v_x, v_y, v_z",
            "ENU velocities belong in a GNSS file"}},
          {"knots",
           h + "t [s],v_x [kn],v_y [kn],v_z [kn]\n",
           3,
           {"field 'column 2'", "expected 'v_x [m/s]'", "the unit must be [m/s], not [kn]"}},
          {"km-per-h",
           h + "t [s],v_x [m/s],v_y [m/s],v_z [km/h]\n",
           3,
           {"field 'column 4'", "expected 'v_z [m/s]'", "must be [m/s], not [km/h]"}},
          {"time-in-ms",
           h + "t [ms],v_x [m/s],v_y [m/s],v_z [m/s]\n",
           3,
           {"field 'column 1'", "expected 't [s]'"}},
          {"two-axes", h + "t [s],v_x [m/s],v_y [m/s]\n", 3, {"field 'column 4'", "'v_z [m/s]' is missing"}},
          {"missing-field", h + c + ok + "2,0,7\n", 5, {"field 'record 2'", "expected 4 fields", "missing"}},
          {"extra-field", h + c + "2,0,7,0,0\n", 4, {"field 'record 1'", "extra field"}},
          {"not-a-number",
           h + c + "1,0,seven,0\n",
           4,
           {"field 'v_y [m/s]'", "expected a number, got 'seven'"}},
          {"nan", h + c + "1,0,NaN,0\n", 4, {"field 'v_y [m/s]'", "finite"}},
          {"infinite", h + c + "-inf,0,0,0\n", 4, {"field 't [s]'", "finite"}},
          {"backwards",
           h + c + "2,0,0,0\n1.5,0,0,0\n",
           5,
           {"field 't [s]'", "1.5 s is not after the previous 2 s"}},
          {"too-fast",
           h + c + ok + "2,0,1200,0\n",
           5,
           {"field 'speed'", "1200 m/s is above 1000 m/s", "not a velocity log in m/s"}},
          {"truncated", h + c + "1,0,7", 4, {"truncated"}},
      },
      velocity_error);
}

}  // namespace
}  // namespace rinskit::io
