// The strapdown lanes (strapdown_bank_kernel.hpp) for sse2, compiled for it (CMakeLists.txt);
// a build or compiler without it makes none.
#include "strapdown_bank_kernel.hpp"

namespace rinskit::nav::bank_detail {

KernelBase* make_kernel_sse2(BankState* st) {
#if XSIMD_WITH_SSE2
  return new Kernel<xsimd::sse2>(st);
#else
  (void)st;
  return nullptr;
#endif
}

}  // namespace rinskit::nav::bank_detail
