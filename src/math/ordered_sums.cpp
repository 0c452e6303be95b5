#include "rinskit/math/ordered_sums.hpp"

#include <string>

#include "ordered_sums_kernel.hpp"
#include "rinskit/math/simd.hpp"

namespace rinskit {

namespace ordered_sums_detail {

// The build's own instruction set (SSE2 on x86-64), as every other unit of the library.
void baseline(const OrderedSums& a) {
#if XSIMD_WITH_SSE2
  loop<xsimd::sse2>(a);
#else
  plain(a);
#endif
}

void plain(const OrderedSums& a) { scalar_rows(a, 0); }

namespace {
SumKernel compiled(const std::string& simd) {
  if (simd == "avx512") return avx512();
  if (simd == "avx2") return avx2();
  if (simd == "sse2") return &baseline;
  if (simd == "scalar") return &plain;
  return nullptr;
}
}  // namespace

}  // namespace ordered_sums_detail

SumKernel sum_kernel(const char* simd) {
  for (const std::string& m : machine_simd())
    if (m == simd) return ordered_sums_detail::compiled(m);
  return nullptr;
}

SumKernel sum_kernel() {
  static const SumKernel widest = [] {
    for (const std::string& m : machine_simd())
      if (const SumKernel k = ordered_sums_detail::compiled(m)) return k;
    return &ordered_sums_detail::plain;
  }();
  return widest;
}

}  // namespace rinskit
