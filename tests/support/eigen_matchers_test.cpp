// The test assertions themselves: they must fail on NaN and infinity, which compare false both
// ways and so could pass a max-abs test.
#include "support/eigen_matchers.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace rinskit::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(MatrixNear, PassesWithinAndFailsBeyondTheTolerance) {
  const Eigen::Vector3d a(1.0, 2.0, 3.0);
  EXPECT_TRUE(MatrixNear(a, Eigen::Vector3d(1.0, 2.0, 3.0 + 1e-10), 1e-9));
  EXPECT_FALSE(MatrixNear(a, Eigen::Vector3d(1.0, 2.0, 3.0 + 1e-8), 1e-9));
  EXPECT_FALSE(MatrixNear(Eigen::VectorXd(a), Eigen::VectorXd(Eigen::Vector2d(1.0, 2.0)), 1.0));
}

TEST(MatrixNear, FailsOnNaNOnEitherSide) {
  const Eigen::Vector3d a(1.0, 2.0, 3.0), n(1.0, kNaN, 3.0);
  EXPECT_FALSE(MatrixNear(a, n, 1e300));
  EXPECT_FALSE(MatrixNear(n, a, 1e300));
  EXPECT_FALSE(MatrixNear(n, n, 1e300));
  // A NaN among the coefficients was missed when only the maximum of |a − b| was looked at.
  EXPECT_FALSE(MatrixNear(Eigen::Vector3d(kNaN, kNaN, kNaN), Eigen::Vector3d::Zero(), 1.0));
}

TEST(MatrixNear, FailsOnInfinity) {
  const Eigen::Vector3d i(kInf, 0.0, 0.0);
  EXPECT_FALSE(MatrixNear(i, i, 1.0));
  EXPECT_FALSE(MatrixNear(i, Eigen::Vector3d::Zero(), kInf));
}

TEST(QuatNear, EqualUpToSignAndFailsOnNaN) {
  const Eigen::Quaterniond q(0.5, 0.5, -0.5, 0.5);
  EXPECT_TRUE(QuatNear(q, Eigen::Quaterniond(-0.5, -0.5, 0.5, -0.5), 1e-15));
  EXPECT_FALSE(QuatNear(q, Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), 0.1));
  EXPECT_FALSE(QuatNear(q, Eigen::Quaterniond(kNaN, 0.5, -0.5, 0.5), 10.0));
  EXPECT_FALSE(QuatNear(Eigen::Quaterniond(kNaN, kNaN, kNaN, kNaN), q, 10.0));
}

}  // namespace
}  // namespace rinskit::test
