#include "rinskit/analysis/modulation_symbolic.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/math/units.hpp"

namespace rinskit::analysis {
namespace {
using units::pi;

TEST(ModulationSymbolic, Coefficients) {
  EXPECT_EQ(coefficient_text(1.0), "1");
  EXPECT_EQ(coefficient_text(-2.0), "-2");
  EXPECT_EQ(coefficient_text(2.5), "5/2");
  EXPECT_EQ(coefficient_text(-1.0 / 3.0), "-1/3");
  EXPECT_EQ(coefficient_text(pi), "pi");
  EXPECT_EQ(coefficient_text(-pi), "-pi");
  EXPECT_EQ(coefficient_text(pi / 2), "pi/2");
  EXPECT_EQ(coefficient_text(-3 * pi / 2), "-3*pi/2");
  EXPECT_EQ(coefficient_text(6 * pi), "6*pi");
  EXPECT_EQ(coefficient_text(1 + pi / 2), "(1+pi/2)");
  EXPECT_EQ(coefficient_text(3 - 2 * pi), "(3-2*pi)");
  // Not a simple form: printed as a number.
  EXPECT_EQ(coefficient_text(0.123456789), "0.123457");
  // Rounding of sin(π) and the like is absorbed.
  EXPECT_EQ(coefficient_text(2.0 + 3e-16), "2");
}

TEST(ModulationSymbolic, RecognizeGivesTheParts) {
  const auto r = recognize_coefficient(-5.0 + 3 * pi / 4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->a_num, -5);
  EXPECT_EQ(r->a_den, 1);
  EXPECT_EQ(r->b_num, 3);
  EXPECT_EQ(r->b_den, 4);
  EXPECT_FALSE(recognize_coefficient(std::sqrt(2.0)).has_value());
}

TEST(ModulationSymbolic, CombinationsAsThePaperWritesThem) {
  Vec9 v = Vec9::Zero();
  EXPECT_EQ(symbolic_combination(v), "0");
  v(0) = pi / 2;
  EXPECT_EQ(symbolic_combination(v), "pi/2*E11");
  v.setZero();
  v(3) = 1;
  v(6) = -1;
  EXPECT_EQ(symbolic_combination(v), "E21-E31");
  v.setZero();
  v(5) = -2;
  EXPECT_EQ(symbolic_combination(v), "-2*E23");
  v.setZero();
  v(2) = 2.5;
  v(6) = 1.5;
  EXPECT_EQ(symbolic_combination(v), "5/2*E13+3/2*E31");
  v.setZero();
  v(3) = 3;
  v(6) = -9;
  v(8) = -5 * pi;
  v(4) = 2 * pi;
  EXPECT_EQ(symbolic_combination(v), "3*E21+2*pi*E22-9*E31-5*pi*E33");
  v.setZero();
  v(8) = 1e-17;  // rounding noise is no term
  EXPECT_EQ(symbolic_combination(v), "0");
}

}  // namespace
}  // namespace rinskit::analysis
