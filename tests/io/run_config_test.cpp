#include "rinskit/io/run_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;
using units::deg;

std::string error_of(const std::string& text) {
  RunConfig c;
  try {
    apply_run_config(text, "dir/run.toml", &c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RunConfig, DefaultsAreTheDocumentedOnes) {
  const RunConfig c;
  EXPECT_EQ(c.scheme, "fan48");
  EXPECT_EQ(c.errors, "fan2021-table6");
  EXPECT_EQ(c.duration, 3600.0);
  EXPECT_EQ(c.rate, 100.0);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_TRUE(c.noise);
  EXPECT_NEAR(c.base.position.lat, 34 * deg, 1e-16);
  EXPECT_TRUE(c.base.is_static());
}

TEST(RunConfig, EveryFieldWithUnits) {
  RunConfig c;
  apply_run_config(R"toml(
scheme = "my/scheme.toml"
errors = "fan2021-table7"
duration = "3 d"
rate = "200 Hz"
seed = 42
noise = false
init = "truth"
[site]
latitude = "-12.5 deg"
longitude = "100 deg"
height = "35 m"
[attitude]
pitch = "1 deg"
roll = "-2 deg"
heading = "270 deg"
[timing]
dwell = "60 s"
turn_rate = "9 deg/s"
turn_acceleration = "5 deg/s^2"
[sway]
roll = { amplitude = "5 deg", period = "11 s", phase = "90 deg" }
)toml",
                   "/cfg/run.toml", &c);
  EXPECT_EQ(c.scheme, "/cfg/my/scheme.toml");  // relative to the file
  EXPECT_EQ(c.errors, "fan2021-table7");       // a built-in stays a name
  EXPECT_EQ(c.duration, 3 * 86400.0);
  EXPECT_EQ(c.rate, 200.0);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_FALSE(c.noise);
  EXPECT_EQ(c.init, "truth");
  EXPECT_NEAR(c.base.position.lat, -12.5 * deg, 1e-16);
  EXPECT_EQ(c.base.position.h, 35.0);
  EXPECT_NEAR(c.base.heading, 270 * deg, 1e-15);
  EXPECT_EQ(*c.timing.dwell, 60.0);
  EXPECT_NEAR(*c.timing.rate, 9 * deg, 1e-16);
  EXPECT_NEAR(*c.timing.acceleration, 5 * deg, 1e-16);
  EXPECT_NEAR(c.base.sway_roll.amplitude, 5 * deg, 1e-16);
  EXPECT_EQ(c.base.sway_roll.period, 11.0);
  EXPECT_NEAR(c.base.sway_roll.phase, 90 * deg, 1e-15);
  EXPECT_FALSE(c.base.is_static());
}

TEST(RunConfig, ResolveLoadsAndAppliesTiming) {
  RunConfig c;
  c.timing.dwell = 30.0;
  c.duration = 10.0;
  c.rate = 50.0;
  const ResolvedRun r = resolve_run(c);
  EXPECT_EQ(r.samples, 500);
  EXPECT_EQ(r.simulator.dt, 0.02);
  for (const auto& s : r.scheme.steps) EXPECT_EQ(s.dwell, 30.0);
  EXPECT_EQ(r.errors.name, "fan2021-table6");
  const ImuHeader h = r.header();
  EXPECT_EQ(h.scheme, "fan48");
  ASSERT_TRUE(h.site);
  EXPECT_TRUE(h.has_gimbal);
  bool has_dwell = false;
  for (const auto& [k, v] : r.info()) has_dwell = has_dwell || (k == "dwell" && v == "30 s");
  EXPECT_TRUE(has_dwell);
  c.error_terms = {"gyro.bias", "accel.bias"};
  EXPECT_EQ(resolve_run(c).errors.active(), imu::kGyroBias | imu::kAccelBias);
  c.timing.rate = -1.0;
  EXPECT_THROW(resolve_run(c), InputError);
}

TEST(RunConfig, BadInputNamesFileLineAndField) {
  EXPECT_THAT(error_of("duration = 3600\n"), HasSubstr("dir/run.toml:1: field 'duration': a bare number has no unit"));
  EXPECT_THAT(error_of("rate = \"100 s\"\n"), HasSubstr("field 'rate': unit 's' is a unit of time"));
  EXPECT_THAT(error_of("seed = \"1\"\n"), HasSubstr("field 'seed': expected a whole number"));
  EXPECT_THAT(error_of("init = \"guess\"\n"), HasSubstr("field 'init': expected \"align\" or \"truth\""));
  EXPECT_THAT(error_of("[site]\nlatitude = \"95 deg\"\n"), HasSubstr("run.toml:2: field 'site.latitude'"));
  EXPECT_THAT(error_of("[timing]\ndwel = \"1 s\"\n"), HasSubstr("run.toml:2: field 'timing.dwel': unknown key"));
  EXPECT_THAT(error_of("[sway]\npitch = { amplitude = \"1 deg\" }\n"), HasSubstr("field 'sway.pitch.period': missing"));
  EXPECT_THAT(error_of("duration = \"-1 h\"\n"), HasSubstr("field 'duration': must be positive"));
  EXPECT_THAT(error_of("error_terms = [\"gyro.bias\", \"gyro.bogus\"]\n"), HasSubstr("field 'error_terms[1]'"));
}

}  // namespace
}  // namespace rinskit::io
