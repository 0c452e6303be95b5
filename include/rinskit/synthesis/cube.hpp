#pragma once
/// @file
/// The 24 attitudes an IMU can take on a two-axis turntable that turns by multiples of 90° about
/// axes along its frame axes: the proper signed permutation matrices (the rotation group of the
/// cube). The scheme search keys everything it precomputes by these attitudes.
#include <array>

#include "rinskit/math/types.hpp"

namespace rinskit::synthesis {

inline constexpr int kNumCubeAttitudes = 24;

/// The 24 proper signed permutation matrices, in a fixed order (index 0 is the identity).
const std::array<Mat3, kNumCubeAttitudes>& cube_attitudes();

/// Index of C among cube_attitudes(), or −1 if C is not one of them (every element within tol
/// of 0 or ±1 and the pattern a proper signed permutation).
int cube_index(const Mat3& C, double tol = 1e-9);

/// Index of the unit vector v among ±x, ±y, ±z as 0..5 (+x, −x, +y, −y, +z, −z), or −1.
int axis_index(const Vec3& v, double tol = 1e-9);

}  // namespace rinskit::synthesis
