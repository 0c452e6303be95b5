// pipeline::ErrorStatistics keeps maxima per axis and the last horizontal error.
#include "rinskit/pipeline/navigation_errors.hpp"

#include <gtest/gtest.h>

namespace rinskit::pipeline {
namespace {

TEST(ErrorStatistics, MaximaAndFinal) {
  ErrorStatistics s;
  s.add(Vec3(3, 4, 100), Vec3(1, -2, 0), Vec3(0, 0, 0.1));
  s.add(Vec3(0, 1, 0), Vec3(-3, 1, 5), Vec3(0.2, 0, 0));
  EXPECT_DOUBLE_EQ(s.max_horizontal, 5.0);  // the vertical error does not count
  EXPECT_DOUBLE_EQ(s.final_horizontal, 1.0);
  EXPECT_EQ(s.max_abs_dv, Vec3(3, 2, 5));
  EXPECT_DOUBLE_EQ(s.max_att, 0.2);
  EXPECT_EQ(s.max_abs_phi, Vec3(0.2, 0, 0.1));
  EXPECT_EQ(s.compared, 2);
}

}  // namespace
}  // namespace rinskit::pipeline
