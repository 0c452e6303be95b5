#pragma once
/// @file
/// gtest assertions for Eigen values that print both sides on failure.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <sstream>

namespace rinskit::test {

/// Max-abs-difference comparison of two matrices of the same shape; fails on NaN or infinity.
template <typename A, typename B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  }
  // Every coefficient of both sides must be finite: NaN compares false both ways, so a
  // max-abs test alone could let a NaN pass (and inf − inf is NaN).
  if (!a.allFinite() || !b.allFinite()) {
    std::ostringstream os;
    os << "not finite:\na =\n" << a << "\nb =\n" << b;
    return ::testing::AssertionFailure() << os.str();
  }
  const double err = a.rows() * a.cols() == 0 ? 0.0 : (a - b).cwiseAbs().maxCoeff();
  if (err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max |a-b| = " << err << " > " << tol << "\na =\n" << a << "\nb =\n" << b;
  return ::testing::AssertionFailure() << os.str();
}

/// Quaternions equal up to sign (q and −q are one rotation); fails on NaN or infinity.
inline ::testing::AssertionResult QuatNear(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                                           double tol) {
  if (!a.coeffs().allFinite() || !b.coeffs().allFinite())
    return ::testing::AssertionFailure() << "not finite: [" << a.w() << " " << a.vec().transpose() << "] vs ["
                                         << b.w() << " " << b.vec().transpose() << "]";
  const double e = std::min((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(),
                            (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff());
  if (e <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "quaternions differ by " << e << ": [" << a.w() << " "
                                       << a.vec().transpose() << "] vs [" << b.w() << " "
                                       << b.vec().transpose() << "]";
}

}  // namespace rinskit::test

#define EXPECT_MAT_NEAR(a, b, tol) EXPECT_TRUE(::rinskit::test::MatrixNear((a), (b), (tol)))
#define EXPECT_QUAT_NEAR(a, b, tol) EXPECT_TRUE(::rinskit::test::QuatNear((a), (b), (tol)))
