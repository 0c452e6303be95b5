#pragma once
/// @file
/// The time update of an error model whose sensor states are constants, driven at most by white
/// noise: A = [[A_nn, A_ns], [0, 0]] with the 9 navigation states (φ, δv, δp) first, and a
/// diagonal Q_c. Then Φ(s) = [[Φ_nn(s), Ψ(s)·A_ns], [0, I]], with the series of exp(A_nn·s) and
/// Ψ(s) = ∫₀ˢ exp(A_nn·u) du, and only the navigation rows of Φ and of Q_d differ from I and from
/// diag(q)·T. Computed on those rows, the update costs 9·N² products instead of the general
/// 2·N³, and Φ and Q_d no 2N×2N exponential (Van Loan). Shared by the aided filter
/// (aid/aided_filter.hpp) and the static covariance analysis (analysis/observability.hpp).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "rinskit/math/ordered_sums.hpp"

namespace rinskit::filter {

/// The longest interval for which the series keep every element of Φ within 1e-9 of itself
/// (tested in aid/aided_filter_test.cpp) [s]. Longer intervals take the general exponential.
inline constexpr double kNavRowsMaxInterval = 2.0;

/// The navigation rows of Φ(T) and of Q_d(T) = ∫₀ᵀ Φ(s)·Q_c·Φ(s)ᵀ ds.
/// @param qc the diagonal of Q_c (N values); @param noisy the indices j with qc[j] ≠ 0.
template <int N>
void nav_rows_transition(const Eigen::Matrix<double, 9, 9>& Ann, const Eigen::Matrix<double, 9, N - 9>& Ans,
                         const double* qc, const std::vector<int>& noisy, double T, Eigen::Matrix<double, 9, N>* M,
                         Eigen::Matrix<double, 9, N>* Q) {
  constexpr int kM = N - 9;  // the sensor states
  // The series' last power: the sixth keeps every element of Φ, the small couplings included,
  // within 1e-9 of itself for T ≤ 2 s (tested; the fourth does not, even on the largest).
  constexpr std::size_t kOrder = 6;
  using NavMat = Eigen::Matrix<double, 9, 9>;
  using NavVec = Eigen::Matrix<double, 9, 1>;
  // Φ_nn = Σ A^k s^k/k!, Ψ = Σ A^k s^(k+1)/(k+1)! to the power kOrder; the powers of A_nn are
  // formed once and weighted for each s (the interval's end and the three quadrature nodes).
  // The products are the ordered sums of math/ordered_sums.hpp (T += C·S, every element in one
  // fixed order) in the machine's vectors.
  const SumKernel sums = sum_kernel();
  std::array<NavMat, kOrder + 1> Ak;
  Ak[0].setIdentity();
  Ak[1] = Ann;
  for (std::size_t k = 2; k <= kOrder; ++k) {
    Ak[k].setZero();
    sums(OrderedSums{Ak[k].data(), 9, 9, 9, Ak[k - 1].data(), 9, Ann.data(), 1, 9});  // A^(k−1)·A
  }
  static_assert(sizeof(std::array<NavMat, kOrder + 1>) == (kOrder + 1) * 81 * sizeof(double));  // one stride
  // The weights of the series at the four s of an interval (28 divisions) are those of the last
  // interval when T is the same, as it is epoch after epoch: kept per thread.
  using Weights = std::array<double, 2 * (kOrder + 1)>;
  struct WeightCache {
    double s[4] = {-1.0, -1.0, -1.0, -1.0};
    Weights w[4];
  };
  thread_local WeightCache cache;
  int slot = 0;
  auto series = [&](double s, NavMat* phi, NavMat* psi) {
    // Φ_nn(s) and Ψ(s) side by side: Σ_k A^k·s^k/k! and Σ_k A^k·s^(k+1)/(k+1)!.
    Weights& w = cache.w[slot];
    if (cache.s[slot] != s) {
      double c = 1.0;  // s^k/k!
      for (std::size_t k = 0; k <= kOrder; ++k) {
        if (k > 0) c *= s / static_cast<double>(k);
        w[k] = c;
        w[kOrder + 1 + k] = c * s / static_cast<double>(k + 1);
      }
      cache.s[slot] = s;
    }
    slot = (slot + 1) % 4;
    Eigen::Matrix<double, 81, 2> both = Eigen::Matrix<double, 81, 2>::Zero();
    sums(OrderedSums{both.data(), 81, 2, kOrder + 1, Ak[0].data(), 81, w.data(), 1, kOrder + 1});
    *phi = Eigen::Map<const NavMat>(both.data());
    *psi = Eigen::Map<const NavMat>(both.data() + 81);
  };
  // Ψ(s)·A_ns: 9 × kM.
  auto psi_ans = [&](const NavMat& psi, double* out) {
    std::fill_n(out, 9 * kM, 0.0);
    sums(OrderedSums{out, 9, kM, 9, psi.data(), 9, Ans.data(), 1, 9});
  };
  NavMat phi, psi;
  series(T, &phi, &psi);
  M->template leftCols<9>() = phi;
  psi_ans(psi, M->data() + 81);

  // Q = ∫₀ᵀ Φ(s)·Q_c·Φ(s)ᵀ ds by three-point Gauss–Legendre (exact to the fifth power of s,
  // which covers the leading term of every element: the s⁴ of a bias random walk reaching the
  // position). Q_c is diagonal, and the sensor rows of Φ(s) are the identity, so the sensor
  // block is Q_c·T exactly, the cross block's column j is ∫ Φ_n(s)·e_j ds·q_j, and only the
  // columns j with q_j ≠ 0 enter: Q_nn = Σ_j q_j·∫ Φ_n(s)e_j·(Φ_n(s)e_j)ᵀ ds, the sum of a node
  // formed as V·(c∘V)ᵀ with V's columns v_j = Φ_n(s)·e_j.
  Q->setZero();
  const int nj = static_cast<int>(noisy.size());
  // The noisy sensor columns of A_ns side by side: Ψ(s)·A_ns is needed at the nodes for those only.
  Eigen::Matrix<double, 9, kM> An, PA;
  int na = 0;
  for (const int j : noisy)
    if (j >= 9) An.col(na++) = Ans.col(j - 9);
  Eigen::Matrix<double, 9, N> V, cV;
  const double a = 0.5 * std::sqrt(0.6);
  for (const auto& [node, weight] :
       {std::pair{0.5 - a, 5.0 / 18.0}, std::pair{0.5, 8.0 / 18.0}, std::pair{0.5 + a, 5.0 / 18.0}}) {
    NavMat ph, ps;
    series(node * T, &ph, &ps);
    PA.leftCols(na).setZero();
    sums(OrderedSums{PA.data(), 9, na, 9, ps.data(), 9, An.data(), 1, 9});
    for (int q = 0, p = 0; q < nj; ++q) {
      const int j = noisy[static_cast<std::size_t>(q)];
      V.col(q) = j < 9 ? NavVec(ph.col(j)) : NavVec(PA.col(p++));
      const double c = weight * T * qc[j];
      cV.col(q) = c * V.col(q);
      if (j >= 9) Q->col(j) += cV.col(q);
    }
    sums(OrderedSums{Q->data(), 9, 9, nj, cV.data(), 9, V.data(), 9, 1});  // Σ_q (c·v_q)·v_qᵀ
  }
}

/// P ← Φ·P·Φᵀ + Q_d by blocks, from the navigation rows M of Φ and Q of Q_d: P·Mᵀ = (M·P)ᵀ
/// (P symmetric), a product whose inner loop runs down P's columns; the sensor block gains
/// qc[j]·T on its diagonal. P stays exactly symmetric. The two products are the ordered sums of
/// math/ordered_sums.hpp in the machine's vectors; P must be stored densely (a matrix or a Map).
template <int N, class PMat>
void apply_nav_rows_transition(const Eigen::Matrix<double, 9, N>& M, const Eigen::Matrix<double, 9, N>& Q,
                               const double* qc, const std::vector<int>& noisy, double T, PMat& P) {
  static_assert(PMat::InnerStrideAtCompileTime == 1 && PMat::OuterStrideAtCompileTime == N,
                "apply_nav_rows_transition: P must be a dense N×N matrix");
  constexpr int kM = N - 9;
  const SumKernel sums = sum_kernel();
  Eigen::Matrix<double, N, 9> PMt = Eigen::Matrix<double, N, 9>::Zero();
  sums(OrderedSums{PMt.data(), N, 9, N, P.data(), N, M.data(), 9, 1});  // P·Mᵀ: column k of P times M(j, k)
  Eigen::Matrix<double, 9, 9> Pnn = Eigen::Matrix<double, 9, 9>::Zero();
  sums(OrderedSums{Pnn.data(), 9, 9, N, M.data(), 9, PMt.data(), 1, N});  // M·(P·Mᵀ)
  P.template topLeftCorner<9, 9>() = 0.5 * (Pnn + Pnn.transpose()) + Q.template leftCols<9>();
  P.template topRightCorner<9, kM>() = PMt.template bottomRows<kM>().transpose() + Q.template rightCols<kM>();
  P.template bottomLeftCorner<kM, 9>() = P.template topRightCorner<9, kM>().transpose();
  for (const int j : noisy)
    if (j >= 9) P(j, j) += qc[j] * T;
}

}  // namespace rinskit::filter
