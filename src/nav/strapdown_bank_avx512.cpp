// The strapdown lanes (strapdown_bank_kernel.hpp) for avx512, compiled for it (CMakeLists.txt);
// a build or compiler without it makes none.
#include "strapdown_bank_kernel.hpp"

namespace rinskit::nav::bank_detail {

KernelBase* make_kernel_avx512(BankState* st) {
#if XSIMD_WITH_AVX512F
  return new Kernel<xsimd::avx512f>(st);
#else
  (void)st;
  return nullptr;
#endif
}

}  // namespace rinskit::nav::bank_detail
