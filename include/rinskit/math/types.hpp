#pragma once
/// @file
/// Named fixed-size Eigen types used throughout rinskit. Pass by const&.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rinskit {

template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;
template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

using Vec3 = Vec<3>;
using Vec6 = Vec<6>;
using Vec9 = Vec<9>;
using Mat3 = Mat<3, 3>;
using Mat6 = Mat<6, 6>;
using Mat3x9 = Mat<3, 9>;
using Mat3x6 = Mat<3, 6>;
/// Hamilton unit quaternion. In files it is written [w, x, y, z]; never use coeffs() for IO.
using Quat = Eigen::Quaterniond;

}  // namespace rinskit
