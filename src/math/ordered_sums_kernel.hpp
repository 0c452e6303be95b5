#pragma once
// The loops of every ordered-sum kernel (rinskit/math/ordered_sums.hpp), compiled once per
// instruction set A.
// The vectors run down the rows, never along a sum: every element's chain of products and sums is
// the header's, in its order, whatever the width. What the loops choose is only which chains run
// side by side: a chain's sums depend on each other, so a block holds several vectors of rows of
// several columns at once (up to eight accumulators) to keep the floating-point units busy
// instead of waiting on one chain's additions.
#include <xsimd/xsimd.hpp>

#include "rinskit/math/ordered_sums.hpp"

namespace rinskit::ordered_sums_detail {

void baseline(const OrderedSums& a);
void plain(const OrderedSums& a);

// Rows i0 … rows − 1, one element at a time (the plain kernel, and a T shorter than a vector).
inline void scalar_rows(const OrderedSums& a, int i0) {
  for (int j = 0; j < a.cols; ++j)
    for (int i = i0; i < a.rows; ++i) {
      double v = a.T[j * a.rows + i];
      for (int k = 0; k < a.count; ++k) v = v + a.c[k * a.c_stride + i] * a.s[k * a.s_k + j * a.s_j];
      a.T[j * a.rows + i] = v;
    }
}
/// nullptr where the build has no kernel for the instruction set.
SumKernel avx2();
SumKernel avx512();

// NB vectors of rows of the JB columns j0 … j0 + JB − 1, every sum held in a register throughout.
// The vectors start at rows i, i + W, …; with Tail the last one starts at rows − W instead and
// ends T's column: its lanes below rows − r (r = rows mod W) belong to the vectors before it and
// are written back as they were read. It is stored first, so that when those vectors are in the
// same block their own (equal) results are the ones that stay.
template <class A, int NB, int JB, bool Tail>
inline void block(const OrderedSums& a, int i, int j0) {
  using B = xsimd::batch<double, A>;
  constexpr int W = static_cast<int>(B::size);
  // The fields as locals: a store through T could otherwise alias them for the compiler.
  double* const T = a.T;
  const double* const c = a.c;
  const double* const s = a.s;
  const int rows = a.rows, count = a.count, c_stride = a.c_stride, s_k = a.s_k, s_j = a.s_j;
  int off[NB];
  for (int b = 0; b < NB; ++b) off[b] = i + b * W;
  if constexpr (Tail) off[NB - 1] = rows - W;
  B acc[JB][NB];
  for (int q = 0; q < JB; ++q)
    for (int b = 0; b < NB; ++b) acc[q][b] = B::load_unaligned(T + (j0 + q) * rows + off[b]);
  for (int k = 0; k < count; ++k) {
    const double* ck = c + k * c_stride;
    const double* sk = s + k * s_k + j0 * s_j;
    B bs[JB];
    for (int q = 0; q < JB; ++q) bs[q] = B(sk[q * s_j]);
    for (int b = 0; b < NB; ++b) {
      const B cb = B::load_unaligned(ck + off[b]);
      for (int q = 0; q < JB; ++q) acc[q][b] = acc[q][b] + cb * bs[q];
    }
  }
  if constexpr (Tail) {
    alignas(64) static constexpr double kLane[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    const auto own = B::load_aligned(kLane) >= B(static_cast<double>(W - rows % W));
    for (int q = 0; q < JB; ++q) {
      double* t = T + (j0 + q) * rows + off[NB - 1];
      xsimd::select(own, acc[q][NB - 1], B::load_unaligned(t)).store_unaligned(t);
    }
  }
  for (int q = 0; q < JB; ++q)
    for (int b = 0; b < NB - (Tail ? 1 : 0); ++b) acc[q][b].store_unaligned(T + (j0 + q) * rows + off[b]);
}

// Every column for the rows of one block: as many columns at a time as keep the sums, the
// broadcasts and the loads in the registers (16 vector registers below AVX-512, 32 with it), then
// the rest one by one.
template <class A, int NB, bool Tail>
inline void columns(const OrderedSums& a, int i) {
  constexpr bool wide = xsimd::batch<double, A>::size >= 8;
  constexpr int JB = NB <= 2 ? (wide ? 8 : 4) : (wide ? 4 : 2);
  int j = 0;
  for (; j + JB <= a.cols; j += JB) block<A, NB, JB, Tail>(a, i, j);
  if constexpr (JB > 2)
    for (; j + 2 <= a.cols; j += 2) block<A, NB, 2, Tail>(a, i, j);
  for (; j < a.cols; ++j) block<A, NB, 1, Tail>(a, i, j);
}

template <class A, bool Tail>
inline void columns(const OrderedSums& a, int i, int nb) {
  switch (nb) {
    case 4: return columns<A, 4, Tail>(a, i);
    case 3: return columns<A, 3, Tail>(a, i);
    case 2: return columns<A, 2, Tail>(a, i);
    default: return columns<A, 1, Tail>(a, i);
  }
}

// The calibration filter's window terms: 12 rows, 4 samples a sum, every count at compile time,
// C held in registers for all the columns (the general blocks reload it for every column pair:
// 1.5 times the time). At most four lanes: 12 rows are three vectors of four, but a vector and a
// half of eight.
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
  constexpr int W = static_cast<int>(xsimd::batch<double, A>::size);
  if (a.rows == kOrderedSumsTermRows && a.count == kOrderedSumsTermCount) {
#if XSIMD_WITH_AVX2
    if constexpr (W > 4) return terms<xsimd::avx2>(a);
#endif
    if constexpr (W <= 4) return terms<A>(a);
  }
  if (a.rows < W) return scalar_rows(a, 0);
  // The rows in vectors, four to a block; a last partial vector (rows mod W) ends T's column.
  const int full = a.rows / W;
  const bool tail = a.rows % W != 0;
  const int vectors = full + (tail ? 1 : 0);
  for (int v = 0; v < vectors; v += 4) {
    const int nb = vectors - v < 4 ? vectors - v : 4;
    if (tail && v + nb == vectors)
      columns<A, true>(a, v * W, nb);
    else
      columns<A, false>(a, v * W, nb);
  }
}

}  // namespace rinskit::ordered_sums_detail
