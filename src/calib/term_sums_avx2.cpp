// The term sums (term_sums_kernel.hpp) for AVX2, compiled for it with -ffp-contract=off
// (CMakeLists.txt); a build without it makes none.
#include "term_sums_kernel.hpp"

namespace rinskit::calib::term_detail {

#if defined(__AVX2__)
namespace {
void term_sums_avx2_kernel(double* T, const double* c, const double* s, int cols, int stride) {
  term_sums_loop(T, c, s, cols, stride);
}
}  // namespace
TermSumKernel term_sums_avx2() { return &term_sums_avx2_kernel; }
#else
TermSumKernel term_sums_avx2() { return nullptr; }
#endif

}  // namespace rinskit::calib::term_detail
