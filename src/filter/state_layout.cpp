#include "rinskit/filter/state_layout.hpp"

namespace rinskit::filter {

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
