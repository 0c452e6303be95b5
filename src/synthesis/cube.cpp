#include "rinskit/synthesis/cube.hpp"

#include <cmath>

namespace rinskit::synthesis {

const std::array<Mat3, kNumCubeAttitudes>& cube_attitudes() {
  static const std::array<Mat3, kNumCubeAttitudes> all = [] {
    std::array<Mat3, kNumCubeAttitudes> out{};
    int n = 0;
    // Permutations of the columns in lexicographic order, then the eight sign patterns; keep
    // those with determinant +1. The identity comes first.
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& p : perms)
      for (int s = 0; s < 8; ++s) {
        Mat3 C = Mat3::Zero();
        for (int col = 0; col < 3; ++col) C(p[col], col) = (s >> col) & 1 ? -1.0 : 1.0;
        if (C.determinant() > 0) out[static_cast<size_t>(n++)] = C;
      }
    return out;
  }();
  return all;
}

int cube_index(const Mat3& C, double tol) {
  // Row of the ±1 in each column, and its sign, identify the matrix.
  int row[3], sign[3];
  for (int col = 0; col < 3; ++col) {
    row[col] = -1;
    for (int r = 0; r < 3; ++r) {
      const double v = C(r, col);
      if (std::abs(std::abs(v) - 1.0) <= tol) {
        if (row[col] >= 0) return -1;
        row[col] = r;
        sign[col] = v > 0 ? 1 : -1;
      } else if (std::abs(v) > tol) {
        return -1;
      }
    }
    if (row[col] < 0) return -1;
  }
  const auto& all = cube_attitudes();
  for (int k = 0; k < kNumCubeAttitudes; ++k) {
    bool match = true;
    for (int col = 0; col < 3 && match; ++col) match = all[static_cast<size_t>(k)](row[col], col) == sign[col];
    if (match) return k;
  }
  return -1;  // an improper permutation
}

int axis_index(const Vec3& v, double tol) {
  for (int j = 0; j < 3; ++j) {
    if (std::abs(v(j) - 1.0) <= tol && std::abs(v((j + 1) % 3)) <= tol && std::abs(v((j + 2) % 3)) <= tol)
      return 2 * j;
    if (std::abs(v(j) + 1.0) <= tol && std::abs(v((j + 1) % 3)) <= tol && std::abs(v((j + 2) % 3)) <= tol)
      return 2 * j + 1;
  }
  return -1;
}

}  // namespace rinskit::synthesis
