// The calibration filter's term-sum kernels (src/calib/term_sums.hpp, white box): every kernel
// this machine runs gives, bit for bit, the plain scalar sum in the order the header states, and
// a calibration filter fed the same samples ends with the same bits whichever kernel it uses.
#include "../../src/calib/term_sums.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "rinskit/calib/calibration_filter.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/simd.hpp"

namespace rinskit::calib::term_detail {
namespace {

TEST(TermSums, EveryKernelIsThePlainSumInItsOrder) {
  // The filter's shapes (12 rows of terms, 30 and 40 of the covariance, 9 of the navigation
  // states) and another (7), with strides as the filter uses them.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z;
  int kernels = 0;
  for (const char* simd : {"scalar", "sse2", "avx2"}) {
    const SumKernel kernel = sum_kernel(simd);
    if (kernel == nullptr) continue;
    ++kernels;
    for (const int rows : {7, 9, 12, 30, 40}) {
      const int cols = 13, count = 33, c_stride = rows + 3, s_k = 1, s_j = count + 2;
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

// A 40-state filter (every optional term) over three windows of a turning IMU, with the widest
// kernel and with the baseline (RINSKIT_SIMD=scalar at construction): the same x and P, bit for bit.
TEST(TermSums, TheFilterEndsWithTheSameBitsOnEveryKernel) {
  const auto run = [](const char* cap) {
    if (cap != nullptr) setenv("RINSKIT_SIMD", cap, 1);
    filter::LayoutOptions lo;
    lo.nonlinearity = lo.lever_arms = lo.time_offset = true;
    const filter::StateLayout L(lo);
    CalibrationFilter kf(L, FilterSite{0.6, 380.0, 9.795}, FilterNoise{5.8e-7, 4.9e-5}, 0.23);
    unsetenv("RINSKIT_SIMD");
    kf.reset(filter::LayoutVec::Zero(L.size()), filter::LayoutMat::Identity(L.size(), L.size()) * 1e-6);
    std::mt19937_64 rng(8);
    std::normal_distribution<double> z;
    const std::array<int, 6> idx{L.vel(), L.vel() + 1, L.vel() + 2, 0, 0, 0};
    for (int window = 0; window < 3; ++window) {
      for (int k = 1; k <= 23; ++k) {  // 23 samples: the last batch of the window is partial
        const Mat3 C = a2m(Vec3(0.1 * z(rng), 0.1 * z(rng), 3 * z(rng)));
        const Vec3 dth = 0.01 * Vec3(0.3 * z(rng), 0.2 * z(rng), 0.5 * z(rng));
        const Vec3 dv = 0.01 * Vec3(z(rng), z(rng), 9.8 + z(rng));
        kf.add_sample(C, dth, dv, Vec3(z(rng), z(rng), z(rng)), 0.01, (23 - k + 0.5) * 0.01);
      }
      kf.predict();
      kf.update(Vec<6>::Constant(1e-3), idx, 3, Vec<6>::Constant(1e-8));
    }
    return kf;
  };
  const CalibrationFilter wide = run(nullptr), base = run("scalar");
  for (int i = 0; i < wide.x().size(); ++i) ASSERT_EQ(wide.x()(i), base.x()(i)) << i;
  for (int i = 0; i < wide.P().size(); ++i) ASSERT_EQ(wide.P().data()[i], base.P().data()[i]) << i;
  EXPECT_NE(wide.x(), filter::LayoutVec::Zero(wide.x().size()));
}

}  // namespace
}  // namespace rinskit::calib::term_detail
