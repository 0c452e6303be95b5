#include "rinskit/io/scheme_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;
using units::deg;

TEST(SchemeFile, EveryBuiltinDumpsAndLoadsBackIdentically) {
  const auto names = builtin_scheme_names();
  ASSERT_GE(names.size(), 5u);
  for (const auto& n : names) {
    const rotation::Scheme a = load_scheme(n);
    const rotation::Scheme b = parse_scheme(scheme_text(n), n + ".toml");
    EXPECT_EQ(a.name, b.name);
    ASSERT_EQ(a.steps.size(), b.steps.size()) << n;
    for (size_t i = 0; i < a.steps.size(); ++i) {
      EXPECT_EQ(a.steps[i].axis, b.steps[i].axis);
      EXPECT_EQ(a.steps[i].angle, b.steps[i].angle);
      EXPECT_EQ(a.steps[i].dwell, b.steps[i].dwell);
    }
    EXPECT_MAT_NEAR(a.turntable.C_b_p0, b.turntable.C_b_p0, 0.0);
  }
}

TEST(SchemeFile, DefaultsRepeatAndInverse) {
  const std::string text = R"(
name = "t"
[defaults]
rate = "5 deg/s"
acceleration = "20 deg/s^2"
dwell = "30 s"
[turntable]
inner_axis = "x"
outer_axis = "U"
initial_attitude = "E,N,U"
max_rate = "20 deg/s"
[[step]]
axis = "+z"
angle = "180 deg"
repeat = 2
[[step]]
axis = "-x"
angle = "90 deg"
dwell = "1 min"
[[step]]
inverse = "1-3"
)";
  const rotation::Scheme s = parse_scheme(text, "t.toml");
  ASSERT_EQ(s.steps.size(), 6u);
  EXPECT_DOUBLE_EQ(s.steps[0].rate, 5 * deg);
  EXPECT_DOUBLE_EQ(s.steps[1].dwell, 30.0);
  EXPECT_DOUBLE_EQ(s.steps[2].dwell, 60.0);
  EXPECT_DOUBLE_EQ(s.steps[3].angle, -90 * deg);  // inverse of step 3 comes first
  EXPECT_DOUBLE_EQ(s.steps[3].dwell, 60.0);
  EXPECT_DOUBLE_EQ(s.steps[5].angle, -180 * deg);
  EXPECT_DOUBLE_EQ(s.turntable.max_rate, 20 * deg);
  const rotation::TurntableMotion m(s);
  EXPECT_MAT_NEAR(m.steps().back().C_b_p_end, Mat3::Identity(), 1e-12);
}

TEST(SchemeFile, ErrorsNameFileLineAndField) {
  auto error_of = [](const std::string& text) {
    try {
      parse_scheme(text, "my.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("name = \"a\"\n[[step]]\naxis = \"+q\"\nangle = \"90 deg\"\n"),
              HasSubstr("my.toml:3: field 'step[1].axis'"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = 90\n"), HasSubstr("my.toml:3: field 'step[1].angle'"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = 90\n"), HasSubstr("no unit"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"90 s\"\n"), HasSubstr("unit of angle"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\n"), HasSubstr("field 'step[1].angle': missing"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"90 deg\"\nspeed = \"1 deg/s\"\n"),
              HasSubstr("field 'step[1].speed': unknown key"));
  EXPECT_THAT(error_of("[[step]]\ninverse = \"1-3\"\n"), HasSubstr("field 'step[1].inverse'"));
  EXPECT_THAT(error_of("name = \n"), HasSubstr("my.toml:1: not valid TOML"));
  EXPECT_THAT(error_of("[turntable]\ninitial_attitude = \"E,N,D\"\n"), HasSubstr("field 'turntable.initial_attitude'"));
  EXPECT_THAT(error_of("name = \"a\"\nstart_after = \"-3 s\"\n"), HasSubstr("my.toml:2: field 'start_after'"));
  EXPECT_THAT(error_of("start_after = 60\n"), HasSubstr("no unit"));
}

TEST(SchemeFile, StartAfterIsReadWithItsUnit) {
  const rotation::Scheme s = parse_scheme("name = \"a\"\nstart_after = \"5 min\"\n[[step]]\naxis = \"+x\"\nangle = \"90 deg\"\n", "a.toml");
  EXPECT_DOUBLE_EQ(s.start_after, 300.0);
  EXPECT_DOUBLE_EQ(load_scheme("fan48").start_after, 0.0);
}

TEST(SchemeFile, UnknownNameListsBuiltins) {
  try {
    load_scheme("fan49");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fan49"));
    EXPECT_THAT(e.what(), HasSubstr("fan48"));
  }
}

TEST(SchemeFile, SizesThatCannotBeRunAreRejected) {
  // Inputs crafted for the fuzz target (fuzz/regressions/scheme/): `repeat = 100000000` allocated
  // steps until memory ran out, an angle of 1e12 deg overflowed an int in the analysis (undefined
  // behaviour) after hours of quadrature, and `repeat = 4294967297` wrapped to 1.
  auto error_of = [](const std::string& text) {
    try {
      parse_scheme(text, "big.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"90 deg\"\nrepeat = 100000000\n"),
              HasSubstr("big.toml:4: field 'step[1].repeat': the scheme would have 100000000 steps; at most 10000"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"90 deg\"\nrepeat = 4294967297\n"),
              HasSubstr("big.toml:4: field 'step[1].repeat': 4294967297 is out of range"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"1e12 deg\"\n"),
              HasSubstr("big.toml:3: field 'step[1].angle': angle 1e+12 deg is beyond ±36000 deg (100 turns)"));
  EXPECT_THAT(error_of("[[step]]\naxis = \"+x\"\nangle = \"90 deg\"\nrepeat = 5000\n[[step]]\ninverse = \"1-5000\"\n"
                       "[[step]]\ninverse = \"1-10000\"\n"),
              HasSubstr("field 'step[3].inverse': the scheme would have 20000 steps; at most 10000"));
  // At the limits, a scheme still parses.
  EXPECT_EQ(parse_scheme("[[step]]\naxis = \"+x\"\nangle = \"36000 deg\"\nrepeat = 10000\n", "ok.toml").steps.size(),
            10000u);
}

TEST(SchemeFile, ADeviceIsNoConfigurationFile) {
  // /dev/zero read whole took all memory, a pipe waited forever: rejected before reading.
  for (const char* path : {"/dev/zero", "/dev/null"}) {
    try {
      load_scheme(path);
      FAIL() << path;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(std::string(path) + ": not a regular file"));
    }
  }
}

}  // namespace
}  // namespace rinskit::io
