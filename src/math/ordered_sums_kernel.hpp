#pragma once
// The loops of every ordered-sum kernel (rinskit/math/ordered_sums.hpp), compiled once per
// instruction set A.
// The vectors run down the rows, never along a sum: every element's chain of products and sums is
// the header's, in its order, whatever the width.
#include <xsimd/xsimd.hpp>

#include "rinskit/math/ordered_sums.hpp"

namespace rinskit::ordered_sums_detail {

void baseline(const OrderedSums& a);
void plain(const OrderedSums& a);

// Rows i0 … rows − 1, one element at a time (the plain kernel, and the rows the vectors leave).
inline void scalar_rows(const OrderedSums& a, int i0) {
  for (int j = 0; j < a.cols; ++j)
    for (int i = i0; i < a.rows; ++i) {
      double v = a.T[j * a.rows + i];
      for (int k = 0; k < a.count; ++k) v = v + a.c[k * a.c_stride + i] * a.s[k * a.s_k + j * a.s_j];
      a.T[j * a.rows + i] = v;
    }
}
/// nullptr where the build has no AVX2 kernel.
SumKernel avx2();

// Rows i … i + NB·W of every column j, NB vectors held across the whole sum.
template <class A, int NB>
inline void chunk(const OrderedSums& a, int i) {
  using B = xsimd::batch<double, A>;
  constexpr int W = static_cast<int>(B::size);
  double* const T = a.T;
  const double* const c = a.c;
  const double* const s = a.s;
  const int rows = a.rows, cols = a.cols, count = a.count, c_stride = a.c_stride, s_k = a.s_k, s_j = a.s_j;
  for (int j = 0; j < cols; ++j) {
    double* t = T + j * rows + i;
    const double* sj = s + j * s_j;
    B acc[NB];
    for (int b = 0; b < NB; ++b) acc[b] = B::load_unaligned(t + b * W);
    for (int k = 0; k < count; ++k) {
      const B sk(sj[k * s_k]);
      const double* ck = c + k * c_stride + i;
      for (int b = 0; b < NB; ++b) acc[b] = acc[b] + B::load_unaligned(ck + b * W) * sk;
    }
    for (int b = 0; b < NB; ++b) acc[b].store_unaligned(t + b * W);
  }
}

// The calibration filter's window terms: 12 rows, 4 samples a sum, every count at compile time.
template <class A>
inline void terms(const OrderedSums& a) {
  using B = xsimd::batch<double, A>;
  constexpr int W = static_cast<int>(B::size), NB = kOrderedSumsTermRows / W;
  static_assert(kOrderedSumsTermRows % W == 0);
  // The fields as locals: a store through T could otherwise alias them for the compiler.
  double* const T = a.T;
  const double* const c = a.c;
  const double* const s = a.s;
  const int cols = a.cols, c_stride = a.c_stride, s_k = a.s_k, s_j = a.s_j;
  B ck[kOrderedSumsTermCount][NB];
  for (int k = 0; k < kOrderedSumsTermCount; ++k)
    for (int b = 0; b < NB; ++b) ck[k][b] = B::load_unaligned(c + k * c_stride + b * W);
  for (int j = 0; j < cols; ++j) {
    double* t = T + j * kOrderedSumsTermRows;
    B acc[NB];
    for (int b = 0; b < NB; ++b) acc[b] = B::load_unaligned(t + b * W);
    for (int k = 0; k < kOrderedSumsTermCount; ++k) {
      const B sk(s[k * s_k + j * s_j]);
      for (int b = 0; b < NB; ++b) acc[b] = acc[b] + ck[k][b] * sk;
    }
    for (int b = 0; b < NB; ++b) acc[b].store_unaligned(t + b * W);
  }
}

template <class A>
void loop(const OrderedSums& a) {
  if (a.rows == kOrderedSumsTermRows && a.count == kOrderedSumsTermCount) return terms<A>(a);
  constexpr int W = static_cast<int>(xsimd::batch<double, A>::size);
  int i = 0;
  for (; i + 4 * W <= a.rows; i += 4 * W) chunk<A, 4>(a, i);
  switch ((a.rows - i) / W) {
    case 3: chunk<A, 3>(a, i), i += 3 * W; break;
    case 2: chunk<A, 2>(a, i), i += 2 * W; break;
    case 1: chunk<A, 1>(a, i), i += W; break;
    default: break;
  }
  scalar_rows(a, i);
}

}  // namespace rinskit::ordered_sums_detail
