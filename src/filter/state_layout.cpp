#include "rinskit/filter/state_layout.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace rinskit::filter {

StateLayout::StateLayout(const LayoutOptions& o) : options_(o) {
  if (o.lever_reference < 0 || o.lever_reference > 2)
    throw std::invalid_argument(fmt::format("lever_reference must be 0, 1 or 2 (x, y, z), got {}", o.lever_reference));
  if (o.matrices && !o.biases) throw std::invalid_argument("a layout with sensor matrices needs the biases too");
  gyro_idx_.fill(-1);
  accel_idx_.fill(-1);
  lever_idx_.fill(-1);
  auto add = [&](std::string name) {
    names_.push_back(std::move(name));
    return size_++;
  };
  static constexpr const char* kAxes = "xyz";
  att_ = add("phi_E");
  add("phi_N");
  add("phi_U");
  vel_ = add("dv_E");
  add("dv_N");
  add("dv_U");
  if (o.position) {
    pos_ = add("dL");
    add("dlambda");
    add("dh");
  }
  if (o.biases) {
    gyro_bias_ = add("eps_x");
    add("eps_y");
    add("eps_z");
    accel_bias_ = add("nabla_x");
    add("nabla_y");
    add("nabla_z");
  }
  if (o.matrices) {
    // Column-major; the lower triangle only for the reference triad's matrix.
    auto matrix = [&](char sensor, bool lower, std::array<int, 9>* idx) {
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) {
          if (lower && r < c) continue;
          const std::string name = r == c ? fmt::format("dS{}{}", sensor, kAxes[r])
                                          : fmt::format("dM{}{}{}", sensor, kAxes[r], kAxes[c]);
          (*idx)[static_cast<size_t>(3 * c + r)] = add(name);
        }
    };
    matrix('g', o.reference == ReferenceTriad::kGyro, &gyro_idx_);
    matrix('a', o.reference == ReferenceTriad::kAccel, &accel_idx_);
  }
  if (o.nonlinearity) {
    nonlin_ = add("Ka2_x");
    add("Ka2_y");
    add("Ka2_z");
  }
  if (o.lever_arms) {
    for (int k = 0; k < 3; ++k) {
      if (k == o.lever_reference) continue;
      for (int j = 0; j < 3; ++j)
        lever_idx_[static_cast<size_t>(3 * k + j)] = add(fmt::format("r{}_{}", kAxes[k], kAxes[j]));
    }
  }
  if (o.time_offset) time_offset_ = add("tGA");
  if (size_ > kMaxStates) throw std::logic_error("state layout larger than kMaxStates");
}

StateLayout StateLayout::alignment() {
  LayoutOptions o;
  o.position = false;
  o.matrices = false;
  return StateLayout(o);
}

int StateLayout::index(std::string_view name) const {
  for (int i = 0; i < size_; ++i)
    if (names_[static_cast<size_t>(i)] == name) return i;
  return -1;
}

Mat3 gyro_error_matrix(const StateVec& x) {
  Mat3 E = Mat3::Zero();
  for (int c = 0; c < 3; ++c)
    for (int r = c; r < 3; ++r) E(r, c) = x(gyro_matrix_index(r, c));
  return E;
}

Mat3 accel_error_matrix(const StateVec& x) {
  Mat3 K;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) K(r, c) = x(accel_matrix_index(r, c));
  return K;
}

void set_sensor_matrices(const Mat3& E_g, const Mat3& K_a, StateVec* x) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      if (r >= c) (*x)(gyro_matrix_index(r, c)) = E_g(r, c);
      (*x)(accel_matrix_index(r, c)) = K_a(r, c);
    }
}

}  // namespace rinskit::filter
