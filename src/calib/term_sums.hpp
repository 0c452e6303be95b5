#pragma once
// The calibration filter's per-sample sums (calibration_filter.cpp, accumulate_terms): every term
// of a sample is a column of its attitude matrix C times a scalar of the sample, so a window's
// sums are Σ_k vec(C_k)·s_kᵀ, summed kTermBatch samples at a time by a kernel compiled for each
// instruction set and chosen at run time. Each element is the same chain of scalar products and
// sums in every kernel (no fused multiply-add), so every machine gets the same bits (tested).
namespace rinskit::calib::term_detail {

/// vec(C) padded with zeros: the rows of the sums (a multiple of every vector width used).
inline constexpr int kTermRows = 12;
/// Samples summed at once.
inline constexpr int kTermBatch = 4;

/// T(i, j) ← (((T(i, j) + c_0(i)·s_0(j)) + c_1(i)·s_1(j)) + …) for the kTermBatch samples, i <
/// kTermRows, j < cols: T column-major kTermRows × cols, c the samples' padded vec(C) one after
/// the other, s sample k's scalars at s + k·stride.
using TermSumKernel = void (*)(double* T, const double* c, const double* s, int cols, int stride);

void term_sums_baseline(double* T, const double* c, const double* s, int cols, int stride);
/// nullptr where the build has no AVX2 kernel.
TermSumKernel term_sums_avx2();

/// The widest kernel this machine runs (machine_simd(), RINSKIT_SIMD caps it).
TermSumKernel term_sum_kernel();
/// The kernel of an instruction set by name ("avx2", "sse2" or "scalar" for the baseline), or
/// nullptr if the build or the machine has none (tests).
TermSumKernel term_sum_kernel(const char* simd);

}  // namespace rinskit::calib::term_detail
