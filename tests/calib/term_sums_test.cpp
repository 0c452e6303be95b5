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
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z;
  constexpr int kCols = 66, kStride = 70;
  std::vector<double> c(kTermRows * kTermBatch), s(kStride * kTermBatch), start(kTermRows * kCols);
  for (double& v : start) v = z(rng);
  int kernels = 0;
  for (const char* simd : {"scalar", "sse2", "avx2"}) {
    const TermSumKernel kernel = term_sum_kernel(simd);
    if (kernel == nullptr) continue;
    ++kernels;
    std::mt19937_64 draws(3);
    std::vector<double> T = start, ref = start;
    for (int batch = 0; batch < 25; ++batch) {
      for (double& v : c) v = z(draws);
      for (double& v : s) v = 1e3 * z(draws);  // magnitudes apart: a reordered sum would show
      kernel(T.data(), c.data(), s.data(), kCols, kStride);
      for (int j = 0; j < kCols; ++j)
        for (int i = 0; i < kTermRows; ++i) {
          double t = ref[j * kTermRows + i];
          for (int k = 0; k < kTermBatch; ++k) t = t + c[k * kTermRows + i] * s[k * kStride + j];
          ref[j * kTermRows + i] = t;
        }
    }
    for (int i = 0; i < kTermRows * kCols; ++i) ASSERT_EQ(T[i], ref[i]) << simd << ", element " << i;
  }
  EXPECT_GE(kernels, 2);  // the baseline under two names at least
  EXPECT_NE(term_sum_kernel(), nullptr);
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
