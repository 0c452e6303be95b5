#include "rinskit/synthesis/cube.hpp"

#include <gtest/gtest.h>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::synthesis {
namespace {

TEST(Cube, TwentyFourDistinctProperRotationsIdentityFirst) {
  const auto& all = cube_attitudes();
  EXPECT_TRUE(all[0].isIdentity(0.0));
  for (int i = 0; i < kNumCubeAttitudes; ++i) {
    const Mat3& C = all[static_cast<size_t>(i)];
    EXPECT_NEAR(C.determinant(), 1.0, 0.0);
    EXPECT_TRUE((C.transpose() * C).isIdentity(0.0));
    EXPECT_EQ(cube_index(C), i);
    for (int j = 0; j < i; ++j) EXPECT_FALSE(C == all[static_cast<size_t>(j)]) << i << " " << j;
  }
}

TEST(Cube, QuarterTurnsStayOnTheCubeAndOthersDoNot) {
  const Mat3 C = rotation_matrix(Vec3::UnitX(), 0.5 * units::pi) * rotation_matrix(Vec3::UnitZ(), -0.5 * units::pi);
  EXPECT_GE(cube_index(C), 0);  // rounding of cos(π/2) is within the tolerance
  EXPECT_EQ(cube_index(rotation_matrix(Vec3::UnitZ(), 0.1)), -1);
  EXPECT_EQ(cube_index(-Mat3::Identity()), -1);  // improper
  Mat3 twice = Mat3::Zero();
  twice(0, 0) = twice(1, 0) = 1.0;
  twice(2, 2) = 1.0;
  EXPECT_EQ(cube_index(twice), -1);  // two ±1 in a column
}

TEST(Cube, AxisIndex) {
  EXPECT_EQ(axis_index(Vec3::UnitX()), 0);
  EXPECT_EQ(axis_index(-Vec3::UnitX()), 1);
  EXPECT_EQ(axis_index(Vec3::UnitY()), 2);
  EXPECT_EQ(axis_index(-Vec3::UnitZ()), 5);
  EXPECT_EQ(axis_index(Vec3(1, 1, 0).normalized()), -1);
}

}  // namespace
}  // namespace rinskit::synthesis
