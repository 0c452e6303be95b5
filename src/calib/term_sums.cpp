#include "term_sums.hpp"

#include <cstring>
#include <string>

#include "rinskit/math/simd.hpp"
#include "term_sums_kernel.hpp"

namespace rinskit::calib::term_detail {

void term_sums_baseline(double* T, const double* c, const double* s, int cols, int stride) {
  term_sums_loop(T, c, s, cols, stride);
}

TermSumKernel term_sum_kernel(const char* simd) {
  const std::string name = simd;
  bool runs = false;
  for (const std::string& m : machine_simd()) runs = runs || m == name;
  if (!runs) return nullptr;
  if (name == "avx2") return term_sums_avx2();
  if (name == "sse2" || name == "scalar") return &term_sums_baseline;
  return nullptr;
}

TermSumKernel term_sum_kernel() {
  // AVX-512 would add nothing here: 12 rows are one and a half of its vectors.
  for (const std::string& m : machine_simd()) {
    if (m == "avx512" || m == "avx2")
      if (const TermSumKernel k = term_sums_avx2()) return k;
  }
  return &term_sums_baseline;
}

}  // namespace rinskit::calib::term_detail
