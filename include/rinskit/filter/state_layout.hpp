#pragma once
/// @file
/// The 30-state error vector of Fan 2021 eq. (13), as a compile-time index map.
/// Order: φ (3, n = ENU, rad), δv (3, m/s), δp = (δL, δλ [rad], δh [m]), ε (3, rad/s),
/// ∇ (3, m/s²), the six gyro scale/misalignment ratios, the nine accelerometer ratios.
/// Sensor error model (eq. 2): δω_ip^p = E_g·ω_ip^p + ε, δf^p = K_a·f^p + ∇, with row = sensor
/// axis and column = input axis; E_g is lower triangular, K_a full. The gyro states are E_g's
/// lower triangle and the accelerometer states K_a's elements, both column-major.
#include <array>
#include <string_view>

#include "rinskit/math/types.hpp"

namespace rinskit::filter {

inline constexpr int kNumStates = 30;

// Block offsets. Use them with .block<3, 3>(kVel, kAtt) and so on; never with bare numbers.
inline constexpr int kAtt = 0;          ///< φ_E, φ_N, φ_U [rad]
inline constexpr int kVel = 3;          ///< δv_E, δv_N, δv_U [m/s]
inline constexpr int kPos = 6;          ///< δL, δλ [rad], δh [m]
inline constexpr int kGyroBias = 9;     ///< ε_x, ε_y, ε_z [rad/s]
inline constexpr int kAccelBias = 12;   ///< ∇_x, ∇_y, ∇_z [m/s²]
inline constexpr int kGyroMatrix = 15;  ///< lower triangle of E_g, column-major (6 ratios)
inline constexpr int kAccelMatrix = 21; ///< K_a, column-major (9 ratios)
inline constexpr int kNumNavStates = 9;
inline constexpr int kNumGyroMatrixStates = 6;
inline constexpr int kNumAccelMatrixStates = 9;
static_assert(kAccelMatrix + kNumAccelMatrixStates == kNumStates);

// Single positions, for readability where one state is meant.
inline constexpr int kLat = kPos + 0;
inline constexpr int kLon = kPos + 1;
inline constexpr int kHeight = kPos + 2;

/// State names in order: the spelling used in JSON output and by the calibration.
inline constexpr std::array<std::string_view, kNumStates> kStateNames = {
    "phi_E", "phi_N", "phi_U", "dv_E",  "dv_N",  "dv_U",  "dL",    "dlambda", "dh",   "eps_x",
    "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z", "dSgx", "dMgyx", "dMgzx", "dSgy", "dMgzy",
    "dSgz",  "dSax",  "dMayx", "dMazx", "dMaxy", "dSay",  "dMazy", "dMaxz", "dMayz", "dSaz"};

/// Index of state `name`, or −1 if there is none.
constexpr int state_index(std::string_view name) {
  for (int i = 0; i < kNumStates; ++i)
    if (kStateNames[static_cast<size_t>(i)] == name) return i;
  return -1;
}

/// State index of E_g(row, col) (row = sensor axis, col = input axis), −1 above the diagonal.
constexpr int gyro_matrix_index(int row, int col) {
  if (row < col) return -1;
  // Column-major lower triangle: column 0 holds 3 entries, column 1 holds 2, column 2 holds 1.
  constexpr std::array<int, 3> kColumnStart = {0, 3, 5};
  return kGyroMatrix + kColumnStart[static_cast<size_t>(col)] + (row - col);
}

/// State index of K_a(row, col) (row = sensor axis, col = input axis).
constexpr int accel_matrix_index(int row, int col) { return kAccelMatrix + 3 * col + row; }

using StateVec = Vec<kNumStates>;
using StateMat = Mat<kNumStates, kNumStates>;

/// E_g from a state vector (zeros above the diagonal).
Mat3 gyro_error_matrix(const StateVec& x);
/// K_a from a state vector.
Mat3 accel_error_matrix(const StateVec& x);
/// Write E_g's lower triangle (the upper part is ignored) and K_a into x's sensor blocks.
void set_sensor_matrices(const Mat3& E_g, const Mat3& K_a, StateVec* x);

}  // namespace rinskit::filter
