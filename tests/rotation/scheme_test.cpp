#include "rinskit/rotation/scheme.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rinskit/math/units.hpp"

namespace rinskit::rotation {
namespace {
using units::deg;

Step step(AxisSpec a, double angle) {
  Step s;
  s.axis = a;
  s.angle = angle;
  s.rate = 10 * deg;
  s.acceleration = 10 * deg;
  s.dwell = 10.0;
  return s;
}

TEST(Scheme, AxisTextRoundTrips) {
  for (const char* t : {"+x", "-y", "+z", "+E", "-N", "+U", "+inner", "-outer"}) {
    const auto a = parse_axis(t);
    ASSERT_TRUE(a.has_value()) << t;
    EXPECT_EQ(to_string(*a), t);
  }
  EXPECT_EQ(to_string(*parse_axis("x")), "+x");
  EXPECT_EQ(to_string(*parse_axis("outer")), "+outer");
  EXPECT_FALSE(parse_axis("w").has_value());
  EXPECT_FALSE(parse_axis("+xy").has_value());
  EXPECT_FALSE(parse_axis("").has_value());
}

TEST(Scheme, InversePathRetracesWithOppositeSigns) {
  const std::vector<Step> s = {step({AxisKind::kImu, 0, 1}, 90 * deg), step({AxisKind::kImu, 2, 1}, 90 * deg),
                               step({AxisKind::kImu, 1, -1}, 180 * deg)};
  const auto inv = inverse_path(s, 1, 3);
  ASSERT_EQ(inv.size(), 3u);
  EXPECT_EQ(inv[0].axis, s[2].axis);
  EXPECT_DOUBLE_EQ(inv[0].angle, -180 * deg);
  EXPECT_EQ(inv[2].axis, s[0].axis);
  EXPECT_DOUBLE_EQ(inv[2].angle, -90 * deg);
  EXPECT_EQ(inverse_path(s, 2, 2).size(), 1u);
  EXPECT_THROW(inverse_path(s, 0, 2), SchemeError);
  EXPECT_THROW(inverse_path(s, 2, 4), SchemeError);
  EXPECT_THROW(inverse_path(s, 3, 2), SchemeError);
}

TEST(Scheme, ValidateNamesStepAndField) {
  Scheme sc;
  sc.steps = {step({AxisKind::kImu, 0, 1}, 90 * deg), step({AxisKind::kImu, 0, 1}, 90 * deg)};
  EXPECT_NO_THROW(validate(sc));
  auto expect_error = [&](Scheme bad, int step_index, const std::string& field) {
    try {
      validate(bad);
      FAIL() << field;
    } catch (const SchemeError& e) {
      EXPECT_EQ(e.step(), step_index);
      EXPECT_EQ(e.field(), field);
    }
  };
  Scheme b = sc;
  b.steps[1].rate = 0.0;
  expect_error(b, 1, "rate");
  b = sc;
  b.steps[0].acceleration = std::numeric_limits<double>::quiet_NaN();
  expect_error(b, 0, "acceleration");
  b = sc;
  b.steps[1].dwell = -1.0;
  expect_error(b, 1, "dwell");
  b = sc;
  b.steps[1].dwell = 1e308;  // once accepted, with a period of inf s
  expect_error(b, 1, "dwell");
  b = sc;
  b.steps[0].dwell = kMaxDwell;
  EXPECT_NO_THROW(validate(b));
  b.start_after = 1e300;
  expect_error(b, -1, "start_after");
  b = sc;
  b.steps[0].angle = std::numeric_limits<double>::infinity();
  expect_error(b, 0, "angle");
  b = sc;
  b.turntable.max_rate = 5 * deg;
  expect_error(b, 0, "rate");
  b = sc;
  b.turntable.inner_axis_p = Vec3(1, 1, 0);
  expect_error(b, -1, "inner_axis");
}

TEST(Scheme, TimingOverrideAppliesToEveryStep) {
  Scheme sc;
  sc.steps = {step({AxisKind::kImu, 0, 1}, 90 * deg), step({AxisKind::kImu, 2, 1}, 90 * deg)};
  TimingOverride t;
  t.dwell = 60.0;
  t.rate = 5 * deg;
  const Scheme o = with_timing(sc, t);
  for (const auto& s : o.steps) {
    EXPECT_DOUBLE_EQ(s.dwell, 60.0);
    EXPECT_DOUBLE_EQ(s.rate, 5 * deg);
    EXPECT_DOUBLE_EQ(s.acceleration, 10 * deg);  // not overridden
  }
}

}  // namespace
}  // namespace rinskit::rotation
