// The ordered sums (math/ordered_sums.hpp): every kernel this machine runs gives, bit for bit,
// the plain scalar sum in the order the header states, on the filters' shapes and others. (A
// whole calibration on every kernel: CalibrateCli.EveryKernelGivesTheSameDocument.)
#include "rinskit/math/ordered_sums.hpp"

#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <string>
#include <vector>


namespace rinskit {
namespace {

TEST(OrderedSums, EveryKernelIsThePlainSumInItsOrder) {
  // The filters' shapes (12 rows of terms, 30 and 40 of the covariance, 9 of the navigation
  // states, 81 of the aided filter's series) and others: rows shorter than a vector, rows that
  // end in a partial vector or in a block of one, and column counts that leave a remainder of
  // every size after the blocks of four and two; with strides as the filters use them.
  int kernels = 0;
  for (const char* simd : {"scalar", "sse2", "avx2", "avx512"}) {
    const SumKernel kernel = sum_kernel(simd);
    if (kernel == nullptr) continue;
    ++kernels;
    for (const auto& [rows, count] :
         {std::pair{1, 5}, std::pair{2, 7}, std::pair{3, 4}, std::pair{5, 9}, std::pair{7, 33}, std::pair{8, 3},
          std::pair{9, 30}, std::pair{12, 4}, std::pair{12, 6}, std::pair{17, 2}, std::pair{30, 30}, std::pair{34, 3},
          std::pair{40, 40}, std::pair{81, 7}})
      for (const int cols : {1, 2, 3, 5, 13}) {
        const int c_stride = rows + 3, s_k = 1, s_j = count + 2;
        std::mt19937_64 draws(static_cast<unsigned>(3 + rows + 100 * cols));
        std::normal_distribution<double> z;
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
        for (size_t i = 0; i < T.size(); ++i)
          ASSERT_EQ(T[i], ref[i]) << simd << ", " << rows << " rows, " << cols << " columns, element " << i;
      }
  }
  EXPECT_GE(kernels, 2);  // the plain loop and the baseline at least
  EXPECT_NE(sum_kernel(), nullptr);
}

}  // namespace
}  // namespace rinskit
