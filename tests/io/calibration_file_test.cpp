#include "rinskit/io/calibration_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;

imu::ImuErrorModel every_term() {
  imu::ImuErrorModel m = load_error_model("fan2021-table6");
  m.name = "all \"terms\"";
  m.gyro.bias = Vec3(0.011, -0.02, 0.0301) * units::deg_per_h;
  m.gyro.E(0, 1) = 7 * units::arcsec;
  m.gyro.asymmetry = Vec3(1, 2, 3) * units::ppm;
  m.gyro.bias_instability = Vec3::Constant(0.003 * units::deg_per_h);
  m.gyro.rate_random_walk = Vec3::Constant(1e-9);
  m.gyro.quantum = Vec3::Constant(1 * units::arcsec);
  m.accel.lever_arm.col(0) = Vec3(0.01, -0.02, 0.03);
  m.accel.lever_arm.col(1) = Vec3(0.04, 0.05, 0.06);
  m.accel.time_offset = 0.005;
  m.accel.random_walk = Vec3::Constant(1e-7);
  m.accel.quantum = Vec3::Constant(1e-4);
  m.mask &= ~imu::kGyroAsymmetry;
  return m;
}

void expect_same(const imu::ImuErrorModel& a, const imu::ImuErrorModel& b) {
  // 17 significant digits in the unit, then times the unit: equal to an ulp or two.
  EXPECT_MAT_NEAR(a.gyro.bias, b.gyro.bias, 1e-15 * b.gyro.bias.norm());
  EXPECT_MAT_NEAR(a.gyro.E, b.gyro.E, 1e-19);
  EXPECT_MAT_NEAR(a.accel.K, b.accel.K, 1e-19);
  EXPECT_MAT_NEAR(a.accel.bias, b.accel.bias, 1e-19);
  EXPECT_MAT_NEAR(a.accel.nonlinearity, b.accel.nonlinearity, 1e-20);
  EXPECT_MAT_NEAR(a.accel.lever_arm, b.accel.lever_arm, 1e-17);
  EXPECT_NEAR(a.accel.time_offset, b.accel.time_offset, 1e-18);
  EXPECT_MAT_NEAR(a.gyro.angle_random_walk, b.gyro.angle_random_walk, 1e-20);
  EXPECT_MAT_NEAR(a.accel.velocity_random_walk, b.accel.velocity_random_walk, 1e-20);
  EXPECT_MAT_NEAR(a.gyro.rate_random_walk, b.gyro.rate_random_walk, 1e-22);
  EXPECT_MAT_NEAR(a.accel.random_walk, b.accel.random_walk, 1e-22);
  EXPECT_MAT_NEAR(a.gyro.quantum, b.gyro.quantum, 1e-20);
  EXPECT_MAT_NEAR(a.gyro.bias_instability, b.gyro.bias_instability, 1e-22);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.active(), b.active());
  EXPECT_EQ(a.name, b.name);
}

TEST(CalibrationFile, ErrorModelWriterRoundTrips) {
  const imu::ImuErrorModel m = every_term();
  const std::string text = format_error_model(m);
  EXPECT_THAT(text, HasSubstr("disable = [\"gyro.asymmetry\"]"));
  EXPECT_THAT(text, ::testing::ContainsRegex("time_offset = \"5(\\.0*[0-9]*)? ms\""));
  expect_same(parse_error_model(text, "written.toml"), m);
  for (const std::string& name : builtin_error_model_names()) {
    const imu::ImuErrorModel b = load_error_model(name);
    expect_same(parse_error_model(format_error_model(b), name), b);
  }
}

// Every character TOML requires escaped reads back as written: a name with control characters
// (a fuzz finding: the writer escaped only quotes, backslashes and newlines, and its own file
// did not parse; fuzz/regressions/calibration/control-characters-in-name.toml).
TEST(CalibrationFile, TextFieldsWithControlCharactersRoundTrip) {
  imu::ImuErrorModel m = load_error_model("fan2021-table6");
  m.name = std::string("a\x01" "b\rc\td\x7f" "\x1f \"q\" \\ e\nf");
  m.description = std::string("\b\f\0" "end", 6);
  m.source = "''' and \"\"\" triple quotes";
  const imu::ImuErrorModel b = parse_error_model(format_error_model(m), "written.toml");
  EXPECT_EQ(b.name, m.name);
  EXPECT_EQ(b.description, m.description);
  EXPECT_EQ(b.source, m.source);
}

calib::CalibrationResult a_result() {
  calib::CalibrationOptions o;
  o.states.nonlinearity = o.states.lever_arms = o.states.time_offset = true;
  o.site = earth::Geodetic{34 * units::deg, 108.9 * units::deg, 380.0};
  o.gravity = 9.7953;
  calib::CalibrationResult r;
  r.layout = filter::StateLayout(o.states);
  r.options = o;
  r.record.name = "rec.bin";
  r.calibration = every_term();
  r.calibration.mask = imu::kAllTerms & ~imu::kRandomTerms;
  r.estimate = calib::sensor_states(r.calibration, r.layout);
  r.sigma = filter::LayoutVec::LinSpaced(r.layout.size(), 1e-9, 1e-6);
  r.passes.resize(2);
  r.passes[0].correction = 255.0;
  r.passes[1].correction = 0.004;
  r.converged = true;
  r.static_end = 119.0;
  r.duration = 3600.0;
  return r;
}

TEST(CalibrationFile, CalibrationRoundTripsWithSigmaAndOrigin) {
  const calib::CalibrationResult r = a_result();
  const std::string text = format_calibration(r, "fan48");
  const CalibrationFile f = parse_calibration(text, "cal.toml");
  EXPECT_EQ(f.info.record, "rec.bin");
  EXPECT_EQ(f.info.scheme, "fan48");
  EXPECT_EQ(f.info.reference, "gyro");
  EXPECT_THAT(f.info.options, ::testing::ElementsAre("nonlinearity", "lever-arms", "time-offset"));
  ASSERT_EQ(static_cast<int>(f.info.states.size()), r.layout.size() - r.layout.num_nav());
  EXPECT_EQ(f.info.states.front(), "eps_x");
  EXPECT_EQ(f.info.states.back(), "tGA");
  EXPECT_TRUE(f.info.converged);
  ASSERT_EQ(f.info.corrections.size(), 2u);
  EXPECT_DOUBLE_EQ(f.info.corrections[1], 0.004);
  for (int i = r.layout.num_nav(); i < r.layout.size(); ++i) {
    ASSERT_TRUE(f.info.sigma.count(r.layout.name(i))) << r.layout.name(i);
    EXPECT_NEAR(f.info.sigma.at(r.layout.name(i)), r.sigma(i), 1e-15 * r.sigma(i)) << r.layout.name(i);
  }
  // The errors come back as written; the file is an error model (simulate --errors reads it).
  EXPECT_MAT_NEAR(f.errors.gyro.E, r.calibration.gyro.E, 1e-19);
  EXPECT_NEAR(f.errors.accel.time_offset, 0.005, 1e-18);
  EXPECT_NO_THROW(parse_error_model(text, "cal.toml"));
}

TEST(CalibrationFile, BadCalibrationFieldsNameFileLineAndField) {
  const std::string base = format_calibration(a_result(), "fan48");
  auto error_of = [&](const std::string& extra) {
    try {
      parse_calibration(base + extra, "cal.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("nope = 3\n"), HasSubstr("field 'calibration.sigma.nope'"));
  const std::string bad_unit = format_calibration(a_result(), "x");
  const std::string replaced = std::regex_replace(bad_unit, std::regex("eps_x = \"[^\"]*\""), "eps_x = \"3 ppm\"");
  try {
    parse_calibration(replaced, "cal.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cal.toml:"));
    EXPECT_THAT(e.what(), HasSubstr("calibration.sigma.eps_x"));
  }
  try {
    parse_calibration("[calibration]\nreference = \"both\"\n", "c.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.toml:2: field 'calibration.reference'"));
  }
}

// The calibration's JSON document is pipeline::calibration_json (tests/pipeline/json_test.cpp).
TEST(CalibrationFile, Curves) {
  calib::CalibrationResult r = a_result();
  r.curves.t = {0.0, 10.0};
  r.curves.estimate = {r.estimate, r.estimate};
  r.curves.sigma = {r.sigma, r.sigma};
  const test::TempDir dir;
  write_calibration_curves(dir / "c.csv", r);
  const std::string csv = [&] {
    std::ifstream in(dir / "c.csv");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  EXPECT_EQ(csv.rfind("t [s],phi_E [arcsec],phi_E_sigma [arcsec]", 0), 0u);
  EXPECT_THAT(csv, HasSubstr("tGA [ms],tGA_sigma [ms]"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
}

TEST(CalibrationFile, OptionLists) {
  filter::LayoutOptions o;
  parse_layout_options("nonlinearity, time-offset", &o);
  EXPECT_TRUE(o.nonlinearity);
  EXPECT_FALSE(o.lever_arms);
  EXPECT_TRUE(o.time_offset);
  parse_layout_options("all", &o);
  EXPECT_TRUE(o.lever_arms);
  try {
    parse_layout_options("nonlinearity,leverarms", &o);
    FAIL();
  } catch (const std::invalid_argument& e) {  // the caller names its field (--with, "with")
    EXPECT_THAT(e.what(), HasSubstr("unknown option 'leverarms'"));
    EXPECT_THAT(e.what(), HasSubstr("lever-arms"));
  }
  filter::LayoutOptions none;
  parse_layout_options("none", &none);
  parse_layout_options("", &none);
  EXPECT_FALSE(none.nonlinearity || none.lever_arms || none.time_offset);
}

}  // namespace
}  // namespace rinskit::io
