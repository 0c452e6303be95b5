#include "rinskit/io/error_model_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using units::arcsec;
using units::ppm;
using units::ug;

// Unit conversions are exact to a few ulps of the value.
constexpr double kRel = 1e-15;

// The message of the InputError that parsing `text` throws.
std::string error_of(const std::string& text) {
  try {
    parse_error_model(text, "model.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ErrorModelFile, BuiltinsExist) {
  const auto names = builtin_error_model_names();
  for (const char* n : {"perfect", "fan2021-table6", "fan2021-table6-lower", "fan2021-table7"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_EQ(load_error_model("perfect").active(), 0u);
}

TEST(ErrorModelFile, Table6HasAllSixMisalignmentsOnBothTriads) {
  const imu::ImuErrorModel m = load_error_model("fan2021-table6");
  Mat3 E = Mat3::Constant(5 * arcsec);
  E.diagonal() = Vec3::Constant(1 * ppm);
  Mat3 K = Mat3::Constant(5 * arcsec);
  K.diagonal() = Vec3::Constant(5 * ppm);
  EXPECT_MAT_NEAR(m.gyro.E, E, kRel * 5 * arcsec);
  EXPECT_MAT_NEAR(m.accel.K, K, kRel * 5 * arcsec);
  EXPECT_MAT_NEAR(m.gyro.bias, Vec3::Constant(0.01 * units::deg_per_h), kRel * 0.01 * units::deg_per_h);
  EXPECT_MAT_NEAR(m.accel.bias, Vec3::Constant(10 * ug), kRel * 10 * ug);
  EXPECT_MAT_NEAR(m.accel.nonlinearity, Vec3::Constant(5 * units::ug_per_g2), kRel * 5 * units::ug_per_g2);
  EXPECT_MAT_NEAR(m.gyro.angle_random_walk, Vec3::Constant(0.002 * units::deg_per_sqrt_h), 1e-20);
  EXPECT_MAT_NEAR(m.accel.velocity_random_walk, Vec3::Constant(5 * units::ug_per_sqrt_hz), 1e-20);
  EXPECT_EQ(m.active() & imu::kAccelLeverArm, 0u);
}

TEST(ErrorModelFile, Table6LowerKeepsOnlyTheLowerTriangleOfTheGyros) {
  const imu::ImuErrorModel m = load_error_model("fan2021-table6-lower");
  EXPECT_EQ(m.gyro.E(0, 1), 0.0);
  EXPECT_EQ(m.gyro.E(0, 2), 0.0);
  EXPECT_EQ(m.gyro.E(1, 2), 0.0);
  EXPECT_NEAR(m.gyro.E(1, 0), 5 * arcsec, kRel * arcsec * 5);
  EXPECT_NEAR(m.gyro.E(2, 0), 5 * arcsec, kRel * arcsec * 5);
  EXPECT_NEAR(m.gyro.E(2, 1), 5 * arcsec, kRel * arcsec * 5);
  EXPECT_NEAR(m.accel.K(0, 1), 5 * arcsec, kRel * arcsec * 5);  // all six on the accelerometers
}

TEST(ErrorModelFile, Table7MatchesThePaperInEq13Order) {
  const imu::ImuErrorModel m = load_error_model("fan2021-table7");
  // dSgx, dMgyx, dMgzx, dSgy, dMgzy, dSgz
  const Vec6 g = imu::gyro_calibration_states(m.gyro.E);
  const Vec6 g_expect = (Vec6() << 10 * ppm, 10 * arcsec, 20 * arcsec, 20 * ppm, 30 * arcsec, 30 * ppm).finished();
  EXPECT_MAT_NEAR(g, g_expect, 1e-18);
  // dSax, dMayx, dMazx, dMaxy, dSay, dMazy, dMaxz, dMayz, dSaz
  const Vec9 a = imu::accel_calibration_states(m.accel.K);
  const Vec9 a_expect = (Vec9() << 10 * ppm, 10 * arcsec, -20 * arcsec, -30 * arcsec, 20 * ppm, 30 * arcsec,
                         10 * arcsec, -20 * arcsec, 30 * ppm)
                            .finished();
  EXPECT_MAT_NEAR(a, a_expect, 1e-18);
  EXPECT_MAT_NEAR(m.accel.bias, Vec3::Constant(50 * ug), kRel * 50 * ug);
  EXPECT_EQ(m.gyro.E(0, 1), 0.0);
}

TEST(ErrorModelFile, EveryFieldWithUnitsPerAxisAndLeverArms) {
  const imu::ImuErrorModel m = parse_error_model(R"toml(
name = "all"
disable = ["gyro.asymmetry"]
[gyro]
bias = ["1 deg/h", "-2 deg/h", "3 deg/h"]
scale_factor = "10 ppm"
misalignment = { xy = "1 arcsec", zy = "2 arcsec" }
asymmetry = "3 ppm"
angle_random_walk = "0.01 deg/sqrt(h)"
bias_instability = "0.005 deg/h"
correlation_time = "600 s"
rate_random_walk = "0.001 deg/h/sqrt(h)"
quantum = "2 arcsec"
[accel]
bias = "30 ug"
scale_factor = ["1 ppm", "2 ppm", "3 ppm"]
misalignment = "4 arcsec"
nonlinearity = "7 ug/g^2"
asymmetry = "2 ppm"
velocity_random_walk = "20 ug/sqrt(Hz)"
bias_instability = "5 ug"
correlation_time = "1 h"
random_walk = "1 ug/sqrt(h)"
quantum = "0.0001 m/s"
lever_arm = { x = ["1 cm", "0 cm", "0 cm"], y = ["0 cm", "2 cm", "0 cm"], z = ["0 mm", "0 mm", "-30 mm"] }
)toml",
                                                 "all.toml");
  EXPECT_EQ(m.name, "all");
  EXPECT_NEAR(m.gyro.bias.y(), -2 * units::deg_per_h, 1e-20);
  EXPECT_NEAR(m.gyro.E(0, 1), 1 * arcsec, 1e-20);
  EXPECT_NEAR(m.gyro.E(2, 1), 2 * arcsec, 1e-20);
  EXPECT_EQ(m.gyro.E(1, 0), 0.0);
  EXPECT_NEAR(m.gyro.E(1, 1), 10 * ppm, 1e-20);
  EXPECT_NEAR(m.gyro.correlation_time.z(), 600.0, 0.0);
  EXPECT_NEAR(m.gyro.quantum.x(), 2 * arcsec, 1e-20);
  EXPECT_NEAR(m.accel.K(2, 2), 3 * ppm, 1e-20);
  EXPECT_NEAR(m.accel.K(1, 0), 4 * arcsec, 1e-20);
  EXPECT_NEAR(m.accel.correlation_time.x(), 3600.0, 0.0);
  EXPECT_NEAR(m.accel.quantum.y(), 1e-4, 0.0);
  Mat3 r = Mat3::Zero();
  r.diagonal() = Vec3(0.01, 0.02, -0.03);
  EXPECT_MAT_NEAR(m.accel.lever_arm, r, 1e-17);
  EXPECT_FALSE(m.enabled(imu::kGyroAsymmetry));
  EXPECT_TRUE(m.enabled(imu::kAccelAsymmetry));
}

TEST(ErrorModelFile, BadInputNamesFileLineAndField) {
  EXPECT_THAT(error_of("[gyro]\nbias = 0.01\n"),
              MatchesRegex("model\\.toml:2: field 'gyro\\.bias': a bare number has no unit.*"));
  EXPECT_THAT(error_of("[gyro]\nbias = \"0.01 ug\"\n"),
              AllOf(HasSubstr("model.toml:2: field 'gyro.bias'"), HasSubstr("angular rate")));
  EXPECT_THAT(error_of("[accel]\nbais = \"1 ug\"\n"), HasSubstr("model.toml:2: field 'accel.bais': unknown key"));
  EXPECT_THAT(error_of("[accel]\nbias = [\"1 ug\", \"2 ug\"]\n"),
              HasSubstr("field 'accel.bias': expected one quantity or an array of three"));
  EXPECT_THAT(error_of("[gyro]\nmisalignment = { xx = \"1 arcsec\" }\n"),
              HasSubstr("field 'gyro.misalignment.xx': unknown key"));
  EXPECT_THAT(error_of("[gyro]\nmisalignment = \"5 ppm\"\n"), HasSubstr("field 'gyro.misalignment'"));
  EXPECT_THAT(error_of("[gyro]\nangle_random_walk = \"0.002 deg/h\"\n"), HasSubstr("angle random walk"));
  EXPECT_THAT(error_of("[gyro]\nbias_instability = \"0.003 deg/h\"\n"),
              HasSubstr("model.toml:2: field 'gyro.bias_instability': a bias instability needs its correlation_time"));
  EXPECT_THAT(error_of("[accel]\nlever_arm = { x = [\"1 cm\", \"2\", \"0 cm\"] }\n"),
              HasSubstr("field 'accel.lever_arm.x[1]'"));
  EXPECT_THAT(error_of("disable = [\"gyro.bogus\"]\n"), HasSubstr("field 'disable[0]'"));
  EXPECT_THAT(error_of("[gyro]\nangle_random_walk = \"-1 deg/sqrt(h)\"\n"), HasSubstr(">= 0"));
  EXPECT_THAT(error_of("[gyro\n"), HasSubstr("model.toml:1"));
  EXPECT_THROW(load_error_model("no-such-model"), InputError);
}

}  // namespace
}  // namespace rinskit::io
