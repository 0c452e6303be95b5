#include "rinskit/io/scheme_writer.hpp"

#include <gtest/gtest.h>

#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {

class SchemeWriterRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(SchemeWriterRoundTrip, WrittenSchemeReadsBackToTheSameSteps) {
  const rotation::Scheme a = load_scheme(GetParam());
  const std::string text = format_scheme(a, {"a comment", "another"});
  EXPECT_EQ(text.rfind("# a comment\n# another\n", 0), 0u);
  const rotation::Scheme b = parse_scheme(text, "written.toml");
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.description, a.description);
  EXPECT_TRUE(b.turntable.inner_axis_p.isApprox(a.turntable.inner_axis_p));
  EXPECT_TRUE(b.turntable.outer_axis_b.isApprox(a.turntable.outer_axis_b));
  EXPECT_TRUE(b.turntable.C_b_p0.isApprox(a.turntable.C_b_p0));
  ASSERT_EQ(b.steps.size(), a.steps.size());
  for (size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_EQ(b.steps[k].axis, a.steps[k].axis) << k;
    EXPECT_NEAR(b.steps[k].angle, a.steps[k].angle, 1e-12) << k;
    EXPECT_NEAR(b.steps[k].rate, a.steps[k].rate, 1e-12 * a.steps[k].rate) << k;
    EXPECT_NEAR(b.steps[k].acceleration, a.steps[k].acceleration, 1e-12 * a.steps[k].acceleration) << k;
    EXPECT_NEAR(b.steps[k].dwell, a.steps[k].dwell, 1e-12 * (1.0 + a.steps[k].dwell)) << k;
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIns, SchemeWriterRoundTrip,
                         ::testing::Values("fan48", "yuan16", "cal18", "fan48-table3", "none"));

// Control characters are escaped, not dropped: the text reads back as it was.
TEST(SchemeWriter, ControlCharactersInTextRoundTrip) {
  rotation::Scheme s = load_scheme("fan48");
  s.name = std::string("tab\there\x01" "a");
  s.description = "line one\nline two\r\x7f";
  const rotation::Scheme b = parse_scheme(format_scheme(s, {}), "written.toml");
  EXPECT_EQ(b.name, s.name);
  EXPECT_EQ(b.description, s.description);
}

TEST(SchemeWriter, PerStepTimingAndLimitsAndQuotes) {
  rotation::Scheme s = load_scheme("fan48");
  s.description = "with \"quotes\" and a \\ backslash";
  s.steps[3].dwell = 25.0;
  s.steps[5].rate = 5.0 * units::deg;
  s.turntable.max_rate = 20.0 * units::deg;
  const rotation::Scheme b = parse_scheme(format_scheme(s), "x.toml");
  EXPECT_EQ(b.description, s.description);
  EXPECT_NEAR(b.steps[3].dwell, 25.0, 1e-12);
  EXPECT_NEAR(b.steps[4].dwell, 10.0, 1e-12);
  EXPECT_NEAR(b.steps[5].rate, 5.0 * units::deg, 1e-15);
  EXPECT_NEAR(b.turntable.max_rate, 20.0 * units::deg, 1e-15);
  s.turntable.inner_axis_p = Vec3(1, 1, 0).normalized();
  EXPECT_THROW(format_scheme(s), rotation::SchemeError);
}

}  // namespace
}  // namespace rinskit::io
