#pragma once
/// @file
/// The white noise every filter assumes when the user states none: paper Table 6's gyro angle
/// random walk, and the accelerometer velocity random walk of data/errors/fan2021-table6.toml
/// (Table 6 gives none; 5 µg/√Hz is rinskit's choice for a navigation-grade accelerometer).
/// One place, so that alignment, calibration, aided navigation and both observability analyses
/// assume the same IMU (the alignment and the static covariance analysis assumed 10 µg/√Hz, the
/// calibration 5).
#include "rinskit/math/units.hpp"

namespace rinskit::imu {

inline constexpr double kDefaultAngleRandomWalk = 0.002 * units::deg_per_sqrt_h;    ///< [rad/√s]
inline constexpr double kDefaultVelocityRandomWalk = 5.0 * units::ug_per_sqrt_hz;  ///< [(m/s)/√s]

}  // namespace rinskit::imu
