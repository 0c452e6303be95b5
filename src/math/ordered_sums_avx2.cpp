// The ordered sums (ordered_sums_kernel.hpp) for AVX2, compiled for it with -ffp-contract=off
// (CMakeLists.txt); a build without it makes none.
#include "ordered_sums_kernel.hpp"

namespace rinskit::ordered_sums_detail {

#if XSIMD_WITH_AVX2
SumKernel avx2() { return &loop<xsimd::avx2>; }
#else
SumKernel avx2() { return nullptr; }
#endif

}  // namespace rinskit::ordered_sums_detail
