#pragma once
/// @file
/// The 30-state error vector of Fan 2021 eq. (13), as a compile-time index map.
/// Order: φ (3, n = ENU, rad), δv (3, m/s), δp = (δL, δλ [rad], δh [m]), ε (3, rad/s),
/// ∇ (3, m/s²), the six gyro scale/misalignment ratios, the nine accelerometer ratios.
/// Sensor error model (eq. 2): δω_ip^p = E_g·ω_ip^p + ε, δf^p = K_a·f^p + ∇, with row = sensor
/// axis and column = input axis; E_g is lower triangular, K_a full. The gyro states are E_g's
/// lower triangle and the accelerometer states K_a's elements, both column-major.
#include <array>
#include <string>
#include <string_view>
#include <vector>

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

// ---- Layouts chosen at run time ---------------------------------------------------------
// The 30 states above are one layout of a family: the calibration adds states by option and
// may take the accelerometer triad as the frame p; the fine alignment uses φ, δv, ε, ∇ only.
// Every layout keeps the blocks in the order of eq. (13) and appends the options after them:
// φ, δv, [δp], [ε, ∇], [E_g, K_a], [K2], [lever arms], [τ].

/// Largest layout: 30 + 3 nonlinearity + 6 lever-arm + 1 time-offset states.
inline constexpr int kMaxStates = 40;

/// How a sensor matrix is parametrised: lower triangle (6 states, column-major) or full (9).
enum class MatrixForm { kLowerTriangular, kFull };

/// Which triad defines the IMU frame p: the gyros' (eq. 13: E_g lower triangular, K_a full)
/// or the accelerometers' (PSINS: E_g full, K_a lower triangular).
enum class ReferenceTriad { kGyro, kAccel };

/// What a layout holds.
struct LayoutOptions {
  bool position = true;  ///< δL, δλ, δh
  bool biases = true;    ///< ε, ∇
  bool matrices = true;  ///< E_g and K_a
  ReferenceTriad reference = ReferenceTriad::kGyro;
  bool nonlinearity = false;  ///< Ka2_x, Ka2_y, Ka2_z: K2 of the error model [1/(m/s²)]
  /// Inner lever arms of the two accelerometers other than lever_reference (6 states,
  /// rx_x … named by accelerometer and component, in p [m]); the reference accelerometer's
  /// proof mass is the point whose velocity is measured (its lever arm is zero by definition).
  bool lever_arms = false;
  int lever_reference = 2;   ///< 0, 1, 2 = x, y, z accelerometer
  bool time_offset = false;  ///< tGA: accelerometer lag behind the gyros [s]
};

/// A state layout: offsets of each block (−1 where absent), names, size.
class StateLayout {
 public:
  /// @throws std::invalid_argument for a lever_reference outside 0..2, or options that need
  ///         a block the layout lacks (matrices without biases).
  explicit StateLayout(const LayoutOptions& options = {});
  /// The 30 states of eq. (13) (the compile-time constants above).
  static StateLayout paper() { return StateLayout(LayoutOptions{}); }
  /// φ, δv, ε, ∇: the fine alignment's 12 states.
  static StateLayout alignment();

  int size() const { return size_; }
  const LayoutOptions& options() const { return options_; }
  int att() const { return att_; }
  int vel() const { return vel_; }
  int pos() const { return pos_; }
  int gyro_bias() const { return gyro_bias_; }
  int accel_bias() const { return accel_bias_; }
  int nonlinearity() const { return nonlin_; }
  int time_offset() const { return time_offset_; }
  /// Navigation states (φ, δv and δp if present) come first: their count.
  int num_nav() const { return pos_ >= 0 ? 9 : 6; }
  /// Index of E_g(row, col) / K_a(row, col), −1 if that element is not a state.
  int gyro_matrix_index(int row, int col) const { return gyro_idx_[static_cast<size_t>(3 * col + row)]; }
  int accel_matrix_index(int row, int col) const { return accel_idx_[static_cast<size_t>(3 * col + row)]; }
  /// Index of component `comp` of accelerometer `accel`'s lever arm, −1 if not a state.
  int lever_index(int accel, int comp) const { return lever_idx_[static_cast<size_t>(3 * accel + comp)]; }

  /// Names in order ("phi_E", …, "dMgyx", …, "Ka2_x", "rx_y", "tGA").
  const std::vector<std::string>& names() const { return names_; }
  const std::string& name(int i) const { return names_.at(static_cast<size_t>(i)); }
  /// Index of a named state, −1 if the layout has none.
  int index(std::string_view name) const;

 private:
  LayoutOptions options_;
  int size_ = 0;
  int att_ = -1, vel_ = -1, pos_ = -1, gyro_bias_ = -1, accel_bias_ = -1, nonlin_ = -1, time_offset_ = -1;
  std::array<int, 9> gyro_idx_{}, accel_idx_{}, lever_idx_{};
  std::vector<std::string> names_;
};

/// E_g from a state vector (zeros above the diagonal).
Mat3 gyro_error_matrix(const StateVec& x);
/// K_a from a state vector.
Mat3 accel_error_matrix(const StateVec& x);
/// Write E_g's lower triangle (the upper part is ignored) and K_a into x's sensor blocks.
void set_sensor_matrices(const Mat3& E_g, const Mat3& K_a, StateVec* x);

}  // namespace rinskit::filter
