// The ordered sums (term_sums_kernel.hpp) for AVX2, compiled for it with -ffp-contract=off
// (CMakeLists.txt); a build without it makes none.
#include "term_sums_kernel.hpp"

namespace rinskit::calib::term_detail {

#if XSIMD_WITH_AVX2
SumKernel ordered_sums_avx2() { return &ordered_sums_loop<xsimd::avx2>; }
#else
SumKernel ordered_sums_avx2() { return nullptr; }
#endif

}  // namespace rinskit::calib::term_detail
