#pragma once
// The loop of every term-sum kernel (term_sums.hpp), compiled once per instruction set. The inner
// loop runs down the kTermRows contiguous rows, which the compiler turns into that set's vectors;
// the order of the products and sums of each element is the source's in every one.
#include "term_sums.hpp"

namespace rinskit::calib::term_detail {

inline void term_sums_loop(double* __restrict T, const double* __restrict c, const double* __restrict s, int cols,
                           int stride) {
  for (int j = 0; j < cols; ++j) {
    double t[kTermRows];
    for (int i = 0; i < kTermRows; ++i) t[i] = T[j * kTermRows + i];
    for (int k = 0; k < kTermBatch; ++k) {
      const double sk = s[k * stride + j];
      for (int i = 0; i < kTermRows; ++i) t[i] = t[i] + c[k * kTermRows + i] * sk;
    }
    for (int i = 0; i < kTermRows; ++i) T[j * kTermRows + i] = t[i];
  }
}

}  // namespace rinskit::calib::term_detail
