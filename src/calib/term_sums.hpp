#pragma once
// Ordered sums of products for the calibration filter (calibration_filter.cpp): a window's
// per-sample terms and the time update's products, by a kernel compiled for each instruction set
// and chosen at run time. Each element of a result is the same chain of scalar products and sums,
// in the same order, in every kernel (no fused multiply-add; the vectors run across the rows, never
// along a sum), so every machine gets the same bits (tested).
namespace rinskit::calib::term_detail {

/// vec(C) padded with zeros: the rows of the window's term sums.
inline constexpr int kTermRows = 12;
/// Samples summed at once.
inline constexpr int kTermBatch = 4;

/// T(i, j) ← (((T(i, j) + c_0(i)·s_0(j)) + c_1(i)·s_1(j)) + …) + c_{count−1}(i)·s_{count−1}(j) for
/// i < rows, j < cols: T column-major with leading dimension `rows`, c_k(i) = c[k·c_stride + i],
/// s_k(j) = s[k·s_k + j·s_j]. A matrix product T += C·S with C = [c_0 … ] and S(k, j) = s_k(j).
struct OrderedSums {
  double* T = nullptr;
  int rows = 0, cols = 0, count = 0;
  const double* c = nullptr;
  int c_stride = 0;
  const double* s = nullptr;
  int s_k = 0, s_j = 0;
};
using SumKernel = void (*)(const OrderedSums&);

/// The loops compiled for the build's own instruction set (SSE2 on x86-64).
void ordered_sums_baseline(const OrderedSums& a);
/// One element at a time, no fixed shapes (what the compiler does not vectorize).
void ordered_sums_plain(const OrderedSums& a);
/// nullptr where the build has no AVX2 kernel.
SumKernel ordered_sums_avx2();

/// The widest kernel this machine runs (machine_simd(), RINSKIT_SIMD caps it).
SumKernel sum_kernel();
/// The kernel of an instruction set by name ("avx2"; "sse2": the baseline; "scalar": the plain
/// loop), or nullptr if the build or the machine has none (tests).
SumKernel sum_kernel(const char* simd);

}  // namespace rinskit::calib::term_detail
