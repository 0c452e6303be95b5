#include "term_sums.hpp"

#include <string>

#include "rinskit/math/simd.hpp"
#include "term_sums_kernel.hpp"

namespace rinskit::calib::term_detail {

// The build's own instruction set (SSE2 on x86-64), as every other unit of the library.
void ordered_sums_baseline(const OrderedSums& a) {
#if XSIMD_WITH_SSE2
  ordered_sums_loop<xsimd::sse2>(a);
#else
  ordered_sums_plain(a);
#endif
}

void ordered_sums_plain(const OrderedSums& a) {
  for (int j = 0; j < a.cols; ++j)
    for (int i = 0; i < a.rows; ++i) {
      double v = a.T[j * a.rows + i];
      for (int k = 0; k < a.count; ++k) v = v + a.c[k * a.c_stride + i] * a.s[k * a.s_k + j * a.s_j];
      a.T[j * a.rows + i] = v;
    }
}

namespace {
SumKernel compiled(const std::string& simd) {
  if (simd == "avx2") return ordered_sums_avx2();
  if (simd == "sse2") return &ordered_sums_baseline;
  if (simd == "scalar") return &ordered_sums_plain;
  return nullptr;  // AVX-512 would add little: the sums here are 9 to 40 rows long
}
}  // namespace

SumKernel sum_kernel(const char* simd) {
  for (const std::string& m : machine_simd())
    if (m == simd) return compiled(m);
  return nullptr;
}

SumKernel sum_kernel() {
  for (const std::string& m : machine_simd())
    if (const SumKernel k = compiled(m)) return k;
  return &ordered_sums_plain;
}

}  // namespace rinskit::calib::term_detail
