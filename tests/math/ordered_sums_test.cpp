// The ordered sums (math/ordered_sums.hpp): every kernel this machine runs gives, bit for bit,
// the plain scalar sum in the order the header states, on the filters' shapes and others. (A
// whole calibration on every kernel: CalibrateCli.EveryKernelGivesTheSameDocument.)
#include "rinskit/math/ordered_sums.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <random>
#include <string>
#include <vector>


namespace rinskit {
namespace {

TEST(OrderedSums, EveryKernelIsThePlainSumInItsOrder) {
  // The filter's shapes (12 rows of terms, 30 and 40 of the covariance, 9 of the navigation
  // states) and another (7), with strides as the filter uses them.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z;
  int kernels = 0;
  for (const char* simd : {"scalar", "sse2", "avx2"}) {
    const SumKernel kernel = sum_kernel(simd);
    if (kernel == nullptr) continue;
    ++kernels;
    for (const auto& [rows, count] : {std::pair{7, 33}, std::pair{9, 30}, std::pair{12, 4}, std::pair{12, 6},
                                      std::pair{30, 30}, std::pair{40, 40}, std::pair{34, 3}}) {
      const int cols = 13, c_stride = rows + 3, s_k = 1, s_j = count + 2;
      std::mt19937_64 draws(3 + rows);
      std::vector<double> T(static_cast<size_t>(rows * cols)), c(static_cast<size_t>(count * c_stride)),
          s(static_cast<size_t>(cols * s_j));
      for (double& v : T) v = z(draws);
      std::vector<double> ref = T;
      for (int pass = 0; pass < 3; ++pass) {
        for (double& v : c) v = z(draws);
        for (double& v : s) v = 1e3 * z(draws);  // magnitudes apart: a reordered sum would show
        kernel(OrderedSums{T.data(), rows, cols, count, c.data(), c_stride, s.data(), s_k, s_j});
        for (int j = 0; j < cols; ++j)
          for (int i = 0; i < rows; ++i) {
            double t = ref[static_cast<size_t>(j * rows + i)];
            for (int k = 0; k < count; ++k)
              t = t + c[static_cast<size_t>(k * c_stride + i)] * s[static_cast<size_t>(k * s_k + j * s_j)];
            ref[static_cast<size_t>(j * rows + i)] = t;
          }
      }
      for (size_t i = 0; i < T.size(); ++i) ASSERT_EQ(T[i], ref[i]) << simd << ", " << rows << " rows, element " << i;
    }
  }
  EXPECT_GE(kernels, 2);  // the plain loop and the baseline at least
  EXPECT_NE(sum_kernel(), nullptr);
}

}  // namespace
}  // namespace rinskit
