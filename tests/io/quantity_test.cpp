#include "rinskit/io/quantity.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

TEST(Quantity, ParsesFieldUnitsToSi) {
  EXPECT_DOUBLE_EQ(parse_quantity("9 deg/s", Dimension::kAngularRate), 9 * kPi / 180);
  EXPECT_DOUBLE_EQ(parse_quantity("60 s", Dimension::kTime), 60.0);
  EXPECT_DOUBLE_EQ(parse_quantity("3d", Dimension::kTime), 3 * 86400.0);
  EXPECT_DOUBLE_EQ(parse_quantity("6h", Dimension::kTime), 6 * 3600.0);
  EXPECT_DOUBLE_EQ(parse_quantity("0.01 deg/h", Dimension::kAngularRate), 0.01 * kPi / 180 / 3600);
  EXPECT_DOUBLE_EQ(parse_quantity("5 arcsec", Dimension::kAngle), 5 * kPi / 180 / 3600);
  EXPECT_DOUBLE_EQ(parse_quantity("50 ug", Dimension::kAcceleration), 50e-6 * 9.80665);
  EXPECT_DOUBLE_EQ(parse_quantity("10 ppm", Dimension::kRatio), 10e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("-90 deg", Dimension::kAngle), -kPi / 2);
  EXPECT_DOUBLE_EQ(parse_quantity("+90 deg", Dimension::kAngle), kPi / 2);
  EXPECT_DOUBLE_EQ(parse_quantity("10 deg/s^2", Dimension::kAngularAcceleration), 10 * kPi / 180);
}

TEST(Quantity, RandomWalkUnits) {
  // 0.002 deg/√h = 0.002·(π/180)/60 rad/√s.
  EXPECT_DOUBLE_EQ(parse_quantity("0.002 deg/sqrt(h)", Dimension::kAngleRandomWalk),
                   0.002 * kPi / 180 / 60);
  EXPECT_DOUBLE_EQ(parse_quantity("0.002 °/√h", Dimension::kAngleRandomWalk),
                   0.002 * kPi / 180 / 60);
  EXPECT_DOUBLE_EQ(parse_quantity("5 ug/g^2", Dimension::kNonlinearity),
                   5e-6 / 9.80665);
  EXPECT_DOUBLE_EQ(parse_quantity("10 µg", Dimension::kAcceleration), 10 * units::ug);
}

TEST(Quantity, BareNumberNamesExpectedUnit) {
  try {
    parse_quantity("9", Dimension::kAngularRate);
    FAIL();
  } catch (const QuantityError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no unit"));
    EXPECT_THAT(e.what(), HasSubstr("deg/s"));
  }
}

TEST(Quantity, WrongDimensionIsRejected) {
  try {
    parse_quantity("9 s", Dimension::kAngularRate);
    FAIL();
  } catch (const QuantityError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unit of time"));
    EXPECT_THAT(e.what(), HasSubstr("expected a unit of angular rate"));
  }
}

TEST(Quantity, UnknownUnitAndNonFiniteAreRejected) {
  EXPECT_THROW(parse_quantity("9 furlongs", Dimension::kLength), QuantityError);
  EXPECT_THROW(parse_quantity("nan deg", Dimension::kAngle), QuantityError);
  EXPECT_THROW(parse_quantity("inf s", Dimension::kTime), QuantityError);
  EXPECT_THROW(parse_quantity("deg", Dimension::kAngle), QuantityError);
  EXPECT_THROW(parse_quantity("", Dimension::kAngle), QuantityError);
}

TEST(Quantity, OverflowInSiIsRejected) {
  // A finite number that overflows when converted to SI passed as an infinity (an input crafted
  // for the fuzz target, fuzz/regressions/quantity/).
  try {
    parse_quantity("1e308 km", Dimension::kLength);
    FAIL();
  } catch (const QuantityError& e) {
    EXPECT_THAT(e.what(), HasSubstr("out of range"));
  }
  EXPECT_THROW(parse_quantity("1e306 d", Dimension::kTime), QuantityError);
  EXPECT_DOUBLE_EQ(parse_quantity("1e300 m", Dimension::kLength), 1e300);
}

TEST(Quantity, GeographicAnglesTakeBareDegrees) {
  EXPECT_DOUBLE_EQ(parse_degrees("34"), 34 * kPi / 180);
  EXPECT_DOUBLE_EQ(parse_degrees(" -90.6 "), -90.6 * kPi / 180);
  EXPECT_DOUBLE_EQ(parse_degrees("0.5 rad"), 0.5);
  EXPECT_THROW(parse_degrees("nan"), QuantityError);
  EXPECT_THROW(parse_degrees("34 s"), QuantityError);
  EXPECT_THROW(parse_degrees(""), QuantityError);
}

TEST(Quantity, ToUnitInvertsParse) {
  EXPECT_NEAR(to_unit(parse_quantity("0.01 deg/h", Dimension::kAngularRate), "deg/h",
                      Dimension::kAngularRate), 0.01, 1e-15);
}

}  // namespace
}  // namespace rinskit::io
