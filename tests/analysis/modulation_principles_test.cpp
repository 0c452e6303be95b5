#include "rinskit/analysis/modulation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {
namespace {
using ::testing::HasSubstr;
using units::deg;

std::map<std::string, PrincipleCheck> check(const rotation::Scheme& s) {
  const rotation::TurntableMotion m(s);
  std::map<std::string, PrincipleCheck> out;
  for (const auto& p : check_principles(m, analyze_sequences(m))) out[p.id] = p;
  return out;
}

// The ids that fail, in order, as one string ("2.2.5 2.2.6").
std::string failing(const std::map<std::string, PrincipleCheck>& c) {
  std::string out;
  for (const auto& [id, p] : c)
    if (!p.holds) out += (out.empty() ? "" : " ") + id;
  return out;
}

TEST(ModulationPrinciples, Fan48SatisfiesAllSix) {
  const auto c = check(io::load_scheme("fan48"));
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(failing(c), "");
  for (const auto& [id, p] : c) EXPECT_FALSE(p.evidence.empty()) << id;
  EXPECT_THAT(c.at("2.2.3").evidence, HasSubstr("half period"));
  EXPECT_THAT(c.at("2.2.5").evidence, HasSubstr("x, y, z"));
}

TEST(ModulationPrinciples, Yuan16FailsThreeAxesAndFlips) {
  const auto c = check(io::load_scheme("yuan16"));
  EXPECT_EQ(failing(c), "2.2.5 2.2.6");
  // Only IMU x and z are rotation axes, so the y column of E is never excited.
  EXPECT_THAT(c.at("2.2.5").evidence, HasSubstr("never excited: E12, E22, E32"));
  // The outer axis is vertical and the inner axis is IMU x: x and y stay level.
  EXPECT_THAT(c.at("2.2.6").evidence, HasSubstr("IMU x, y never point(s) up"));
  EXPECT_THAT(c.at("2.2.6").evidence, HasSubstr("no 90 deg turn"));
}

TEST(ModulationPrinciples, Cal18FailsCentrosymmetryAndShortCycle) {
  const auto c = check(io::load_scheme("cal18"));
  EXPECT_EQ(failing(c), "2.2.1 2.2.3");
  EXPECT_THAT(c.at("2.2.1").evidence, HasSubstr("accumulates most"));
  // Every rotation of the calibration path is retraced, so Δφ cancels over T but not in T/2.
  EXPECT_THAT(c.at("2.2.3").evidence, HasSubstr("over the whole period T it cancels"));
}

TEST(ModulationPrinciples, NoRotationFailsAll) {
  const auto c = check(io::load_scheme("none"));
  EXPECT_EQ(failing(c), "2.2.1 2.2.2 2.2.3 2.2.4 2.2.5 2.2.6");
}

TEST(ModulationPrinciples, AsymmetricTimingBreaksCentrosymmetryAndInverse) {
  // One rotation of fan48 at another rate: positions still symmetric, timing not.
  rotation::Scheme s = io::load_scheme("fan48");
  s.steps[0].rate = 5 * deg;
  const auto c = check(s);
  EXPECT_EQ(failing(c), "2.2.1 2.2.2");
  EXPECT_THAT(c.at("2.2.1").evidence, HasSubstr("the rotation timing is not"));
  EXPECT_THAT(c.at("2.2.2").evidence, HasSubstr("another rate"));
}

TEST(ModulationPrinciples, MissingInverseAndMissingDwell) {
  // fan48 without its last sequence: 47 no longer returns to A and 1 has no retrace... and
  // a zero dwell after sequence 3.
  rotation::Scheme s = io::load_scheme("fan48");
  s.steps.pop_back();
  s.steps[2].dwell = 0.0;
  const auto c = check(s);
  EXPECT_FALSE(c.at("2.2.2").holds);
  EXPECT_THAT(c.at("2.2.2").evidence, HasSubstr("no inverse path"));
  EXPECT_THAT(c.at("2.2.2").evidence, HasSubstr("25"));  // 48 retraced 25
  EXPECT_FALSE(c.at("2.2.4").holds);
  EXPECT_THAT(c.at("2.2.4").evidence, HasSubstr("sequence(s) 3 "));
  EXPECT_FALSE(c.at("2.2.1").holds);
  EXPECT_THAT(c.at("2.2.1").evidence, HasSubstr("does not return"));
}

}  // namespace
}  // namespace rinskit::analysis
