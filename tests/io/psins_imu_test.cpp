#include "rinskit/io/psins_imu.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
namespace fs = std::filesystem;

const std::string kHeader =
    "% a comment\n"
    "%   another\n"
    "\n"
    "1.5 -2.0 -90.6 0.1 0.2 0.3\n"
    "34.246 108.91 380.0 0.0 10.0 9.780327\n"
    "0.1 0.1 0.1 125.0 125.0 125.0\n";

std::string write_file(const std::string& name, const std::string& text) {
  static const rinskit::test::TempDir dir("psins");
  const fs::path p = dir.path() / (name + ".imu");
  std::ofstream(p) << text;
  return p.string();
}

TEST(PsinsImu, ReadsHeaderAndRecordsInSi) {
  const std::string path = write_file("ok", kHeader + "1 -2 3 0 4 80\n7 8 9 -1 -2 -3\n");
  auto r = open_psins_imu(path);
  const ImuHeader& h = r->header();
  EXPECT_EQ(h.format, "psins-imu");
  EXPECT_DOUBLE_EQ(h.dt, 0.01);
  EXPECT_DOUBLE_EQ(h.t0, 0.0);
  ASSERT_TRUE(h.site && h.att0 && h.vel0_n);
  EXPECT_DOUBLE_EQ(h.site->lat, 34.246 * units::deg);
  EXPECT_DOUBLE_EQ(h.site->lon, 108.91 * units::deg);
  EXPECT_DOUBLE_EQ(h.site->h, 380.0);
  EXPECT_DOUBLE_EQ(h.att0->z(), -90.6 * units::deg);
  EXPECT_DOUBLE_EQ(h.vel0_n->y(), 0.2);
  // Line 2's g is the unit of µg (PSINS writes glv.g0, gravity at the equator, at any site),
  // not the site's gravity: the header states none.
  EXPECT_FALSE(h.gravity);

  imu::ImuSample s;
  ASSERT_TRUE(r->next(s));
  EXPECT_EQ(s.index, 1);
  EXPECT_DOUBLE_EQ(s.t, 0.01);
  EXPECT_DOUBLE_EQ(s.dtheta.x(), 0.1 * units::arcsec);
  EXPECT_DOUBLE_EQ(s.dtheta.y(), -0.2 * units::arcsec);
  // 80 quanta of 125 µg·s with the file's g: 0.01 g·s, i.e. 1 g over 10 ms.
  EXPECT_DOUBLE_EQ(s.dv.z(), 80 * 125e-6 * 9.780327);
  EXPECT_FALSE(s.has_gimbal());
  ASSERT_TRUE(r->next(s));
  EXPECT_EQ(s.index, 2);
  EXPECT_DOUBLE_EQ(s.t, 0.02);
  EXPECT_DOUBLE_EQ(s.dv.x(), -1 * 125e-6 * 9.780327);
  EXPECT_FALSE(r->next(s));
}

struct BadCase {
  const char* name;
  std::string text;
  const char* regex;  // expected message (file:line: ...)
};

class PsinsImuBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(PsinsImuBadInput, ThrowsInputErrorNamingFileAndLine) {
  const BadCase& c = GetParam();
  const std::string path = write_file(c.name, c.text);
  try {
    auto r = open_psins_imu(path);
    imu::ImuSample s;
    while (r->next(s)) {
    }
    FAIL() << "no error for " << c.name;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), MatchesRegex(c.regex)) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, PsinsImuBadInput,
    ::testing::Values(
        BadCase{"truncated", kHeader + "1 2 3 4 5 6\n1 2 3\n", ".*:8: record has 3 fields.*truncated.*"},
        BadCase{"extra", kHeader + "1 2 3 4 5 6 7\n", ".*:7: record has 7 fields.*"},
        BadCase{"corrupt", kHeader + "1 2 x3 4 5 6\n", ".*:7: field 'gyro z': 'x3' is not an integer.*"},
        BadCase{"float", kHeader + "1 2 3 4.5 5 6\n", ".*:7: field 'accel x': '4.5' is not an integer.*"},
        BadCase{"nan_record", kHeader + "1 2 3 nan 5 6\n",
                ".*:7: field 'accel x': 'nan' is not an integer.*"},
        BadCase{"nan_header", "0 0 nan 0 0 0\n34 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n",
                ".*:1: field 'yaw \\[deg\\]': 'nan' is not a finite number.*"},
        BadCase{"missing_field", "0 0 0 0 0 0\n34 108 380 0 10\n0.1 0.1 0.1 125 125 125\n",
                ".*:2: field 'g \\[m/s\\^2\\]': missing header field.*"},
        BadCase{"missing_line", "0 0 0 0 0 0\n34 108 380 0 10 9.78\n",
                ".*field 'gyro x quantum \\[arcsec\\]': missing header line.*"},
        BadCase{"zero_interval", "0 0 0 0 0 0\n34 108 380 0 0 9.78\n0.1 0.1 0.1 125 125 125\n",
                ".*:2: field 'sampling interval \\[ms\\]': must be > 0.*"},
        BadCase{"bad_lat", "0 0 0 0 0 0\n134 108 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n",
                ".*:2: field 'latitude \\[deg\\]': must be within.*"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

TEST(PsinsImu, IncrementsThatOverflowAreRejected) {
  // An input crafted for the fuzz target (fuzz/regressions/psins_imu/): a huge quantum times a huge count gave an infinite increment.
  const std::string path =
      write_file("overflow", "0 0 0 0 0 0\n34 108 380 0 10 9.78\n1e308 0.1 0.1 125 125 125\n9000000000000000000 0 0 0 0 0\n");
  auto r = open_psins_imu(path);
  imu::ImuSample s;
  try {
    r->next(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("overflow.imu:4: field 'gyro x': 9000000000000000000 counts times the header's quantum"));
  }
}

TEST(PsinsImu, MissingFileIsAnInputError) {
  EXPECT_THROW(open_psins_imu("/nonexistent/dir/x.imu"), InputError);
}

TEST(PsinsImu, ReadsTheLaserGyroRecording) {
  const std::string path = rinskit::test::recording("lasergyro.imu");
  auto r = open_psins_imu(path);
  EXPECT_DOUBLE_EQ(r->header().dt, 0.01);
  EXPECT_NEAR(r->header().att0->z(), -90.6 * units::deg, 1e-12);
  imu::ImuSample s;
  long n = 0;
  Vec3 sum_w = Vec3::Zero();
  while (r->next(s)) {
    sum_w += s.dtheta;
    ++n;
  }
  // About 31 minutes at 100 Hz; the mean gyro output is the Earth rate, about 14.9 °/h.
  EXPECT_NEAR(n * 0.01 / 60.0, 30.8, 0.5);
  const double mean_rate_deg_h = sum_w.norm() / (n * 0.01) / units::deg_per_h;
  EXPECT_NEAR(mean_rate_deg_h, 14.9, 0.5);
}

}  // namespace
}  // namespace rinskit::io
