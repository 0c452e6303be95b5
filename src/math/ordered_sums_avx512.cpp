// The ordered sums (ordered_sums_kernel.hpp) for AVX-512F, compiled for it with -ffp-contract=off
// (CMakeLists.txt); a build without it makes none.
#include "ordered_sums_kernel.hpp"

namespace rinskit::ordered_sums_detail {

#if XSIMD_WITH_AVX512F
SumKernel avx512() { return &loop<xsimd::avx512f>; }
#else
SumKernel avx512() { return nullptr; }
#endif

}  // namespace rinskit::ordered_sums_detail
