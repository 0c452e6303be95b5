#pragma once
/// @file
/// Sums of products in a fixed order, in the machine's widest vectors: T += C·S for the small
/// dense products of the filters' time updates (calib/calibration_filter.hpp, the aided filter's
/// filter/nav_rows_transition.hpp) and the calibration's per-sample terms. A kernel is compiled
/// for each instruction set and chosen at run time (math/simd.hpp). Every element of a result is
/// the same chain of scalar products and sums, in the same order, in every kernel (no fused
/// multiply-add; the vectors run across the rows, never along a sum), so every machine gets the
/// same bits (tested); the order is that of Eigen's coefficient-based (lazy) product.
namespace rinskit {

/// T(i, j) ← (((T(i, j) + c_0(i)·s_0(j)) + c_1(i)·s_1(j)) + …) + c_{count−1}(i)·s_{count−1}(j) for
/// i < rows, j < cols: T column-major with leading dimension `rows`, c_k(i) = c[k·c_stride + i],
/// s_k(j) = s[k·s_k + j·s_j]. That is T += C·S with C's column k = c_k and S(k, j) = s_k(j); T
/// must not overlap c or s.
struct OrderedSums {
  double* T = nullptr;
  int rows = 0, cols = 0, count = 0;
  const double* c = nullptr;
  int c_stride = 0;
  const double* s = nullptr;
  int s_k = 0, s_j = 0;
};
using SumKernel = void (*)(const OrderedSums&);

/// The widest kernel this machine runs: machine_simd() at the first call (RINSKIT_SIMD caps it),
/// kept for the process.
SumKernel sum_kernel();
/// The kernel of an instruction set by name ("avx512", "avx2"; "sse2": the build's baseline;
/// "scalar": one element at a time), or nullptr if the build or the machine has none (tests,
/// benchmarks).
SumKernel sum_kernel(const char* simd);

/// The calibration filter's window terms (12 rows, 4 samples a sum) take a path of their own.
inline constexpr int kOrderedSumsTermRows = 12;
inline constexpr int kOrderedSumsTermCount = 4;

}  // namespace rinskit
