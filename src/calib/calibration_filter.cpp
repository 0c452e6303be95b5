#include "rinskit/calib/calibration_filter.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "rinskit/math/so3.hpp"

namespace rinskit::calib {

void set_matrix_random_walks(const filter::StateLayout& L, const FilterNoise& noise, filter::LayoutMat* Qc) {
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) {
      if (const int g = L.gyro_matrix_index(row, col); g >= 0) (*Qc)(g, g) = noise.gyro_matrix_rw * noise.gyro_matrix_rw;
      if (const int a = L.accel_matrix_index(row, col); a >= 0) (*Qc)(a, a) = noise.accel_matrix_rw * noise.accel_matrix_rw;
    }
}

CalibrationFilter::CalibrationFilter(const StateLayout& layout, const FilterSite& site, const FilterNoise& noise,
                                     double window, Propagation propagation)
    : layout_(layout), site_(site), noise_(noise), T_(window), prop_(propagation) {
  if (layout_.gyro_bias() < 0) throw std::invalid_argument("calibration filter: the layout needs the bias states");
  if (!(window > 0.0) || !std::isfinite(window))
    throw std::invalid_argument("calibration filter: the propagation window must be positive and finite");
  if (!std::isfinite(site.lat) || std::abs(site.lat) >= 0.5 * M_PI - 1e-6 || !std::isfinite(site.h) ||
      !(site.gravity > 0.0) || !std::isfinite(site.gravity))
    throw std::invalid_argument("calibration filter: the site needs a latitude off the poles, a height and gravity > 0");
  for (double q : {noise.gyro_arw, noise.accel_vrw, noise.gyro_bias_rw, noise.accel_bias_rw, noise.gyro_matrix_rw,
                   noise.accel_matrix_rw})
    if (!(q >= 0.0) || !std::isfinite(q))
      throw std::invalid_argument("calibration filter: noise densities must be >= 0 and finite");
  n_ = layout_.num_nav();
  dim_ = layout_.size();
  m_ = dim_ - n_;
  point_ = filter::static_point(Mat3::Identity(), site.lat, site.h, site.gravity);
  w_in_n_ = earth::w_ie_n(site.lat);  // static base: ω_en = 0
  // The navigation block does not depend on the IMU's attitude on a static base.
  const LayoutMat A = filter::system_matrix(point_, layout_);
  A_nn_ = A.topLeftCorner(n_, n_);
  LayoutMat Ann = A_nn_;
  Phi_nn_ = filter::transition_matrix(Ann, T_);
  Qc_ = LayoutMat::Zero(dim_, dim_);
  const int att = layout_.att(), vel = layout_.vel();
  for (int i = 0; i < 3; ++i) {
    Qc_(att + i, att + i) = noise.gyro_arw * noise.gyro_arw;  // −C·w_g with isotropic w_g: C·Cᵀ = I
    Qc_(vel + i, vel + i) = noise.accel_vrw * noise.accel_vrw;
    Qc_(layout_.gyro_bias() + i, layout_.gyro_bias() + i) = noise.gyro_bias_rw * noise.gyro_bias_rw;
    Qc_(layout_.accel_bias() + i, layout_.accel_bias() + i) = noise.accel_bias_rw * noise.accel_bias_rw;
  }
  set_matrix_random_walks(layout_, noise, &Qc_);
  LayoutMat Qnn = Qc_.topLeftCorner(n_, n_);
  Qd_nn_ = filter::discrete_process_noise(Ann, Qnn, T_);
  A2_half_ = 0.5 * A_nn_ * A_nn_;
  S0_ = S1_ = S2_ = TermMat::Zero(6, m_);
  // The sensor columns a sample's terms fill (accumulate_terms).
  gyro_bias_col_ = layout_.gyro_bias() - n_;
  accel_bias_col_ = layout_.accel_bias() - n_;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      if (const int i = layout_.gyro_matrix_index(r, c); i >= 0)
        gyro_entries_[static_cast<size_t>(n_gyro_entries_++)] = {i - n_, r, c};
      if (const int i = layout_.accel_matrix_index(r, c); i >= 0)
        accel_entries_[static_cast<size_t>(n_accel_entries_++)] = {i - n_, r, c};
    }
  nonlinearity_col_ = layout_.nonlinearity() >= 0 ? layout_.nonlinearity() - n_ : -1;
  time_offset_col_ = layout_.time_offset() >= 0 ? layout_.time_offset() - n_ : -1;
  // The scalars of a sample after (h, Δθ, Δv): Δv²/h, the lever arms' h·W(k, j), Δθ×Δv/h.
  n_scalars_ = 7;
  if (nonlinearity_col_ >= 0) {
    nonlinearity_scalar_ = n_scalars_;
    n_scalars_ += 3;
  }
  if (layout_.options().lever_arms) {
    lever_scalar_ = n_scalars_;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        if (const int i = layout_.lever_index(k, j); i >= 0)
          lever_pairs_[static_cast<size_t>(n_lever_pairs_++)] = {k, j, i - n_};
    n_scalars_ += n_lever_pairs_;
  }
  if (time_offset_col_ >= 0) {
    time_offset_scalar_ = n_scalars_;
    n_scalars_ += 3;
  }
  Phi_ns_ = CrossMat::Zero(n_, m_);
  Phi_win_ = LayoutMat::Identity(dim_, dim_);
  Q_win_ = LayoutMat::Zero(dim_, dim_);
  x_ = LayoutVec::Zero(dim_);
  P_ = LayoutMat::Zero(dim_, dim_);
}

void CalibrationFilter::reset(const LayoutVec& x0, const LayoutMat& P0) {
  if (x0.size() != dim_ || P0.rows() != dim_ || P0.cols() != dim_)
    throw std::invalid_argument(fmt::format("calibration filter: x0 and P0 must have {} states", dim_));
  if (!x0.allFinite() || !P0.allFinite()) throw std::invalid_argument("calibration filter: x0 and P0 must be finite");
  if ((P0 - P0.transpose()).cwiseAbs().maxCoeff() > 1e-12 * P0.cwiseAbs().maxCoeff() || P0.diagonal().minCoeff() < 0)
    throw std::invalid_argument("calibration filter: P0 must be symmetric with a non-negative diagonal");
  x_ = x0;
  P_ = P0;
  S0_.setZero();
  S1_.setZero();
  S2_.setZero();
  term_sums_.fill(0.0);
  batch_count_ = 0;
  Phi_win_.setIdentity();
  Q_win_.setZero();
}

void CalibrationFilter::accumulate_terms(const Mat3& C, const Vec3& dth, const Vec3& dv, const Vec3& alpha, double h,
                                         double tau) {
  // G = ∫ A_ns ds over the sample: the sensor columns of filter::system_matrix times h, with
  // ω·h = Δθ and f·h = Δv. The gyro columns have φ rows only, the accelerometer columns δv rows
  // only, and every one is a column of C times a scalar: −C(:, k)·h (ε), −C(:, r)·Δθ(c) (E_g),
  // C(:, k)·h (∇), C(:, r)·Δv(c) (K_a), C(:, k)·Δv(k)²/h (K2), C(:, k)·W(k, j)·h (lever arms),
  // C·(Δθ×Δv)/h − ω_ie×(C·Δv) (time offset). The batch holds vec(C) and the scalars with their
  // moments; fold_terms() sorts the sums into the columns.
  double* c = batch_c_.data() + batch_count_ * kTermRows;
  for (int i = 0; i < 9; ++i) c[i] = C.data()[i];  // rows 9-11 stay zero
  double* sc = batch_s_.data() + batch_count_ * kTermCols;
  sc[0] = h;
  for (int i = 0; i < 3; ++i) {
    sc[1 + i] = dth(i);
    sc[4 + i] = dv(i);
  }
  if (nonlinearity_scalar_ >= 0)
    for (int k = 0; k < 3; ++k) sc[nonlinearity_scalar_ + k] = dv(k) * dv(k) / h;
  if (lever_scalar_ >= 0) {
    const Vec3 w = dth / h;
    const Mat3 wx = skew(w);
    const Mat3 W = skew(alpha) + wx * wx;
    for (int p = 0; p < n_lever_pairs_; ++p) {
      const LeverPair& l = lever_pairs_[static_cast<size_t>(p)];
      sc[lever_scalar_ + p] = W(l.accel, l.comp) * h;
    }
  }
  if (time_offset_scalar_ >= 0) {
    const Vec3 u = dth.cross(dv) / h;
    for (int r = 0; r < 3; ++r) sc[time_offset_scalar_ + r] = u(r);
  }
  const int ns = n_scalars_;
  const double tau2 = tau * tau;
  for (int q = 0; q < ns; ++q) {
    sc[ns + q] = tau * sc[q];
    sc[2 * ns + q] = tau2 * sc[q];
  }
  if (++batch_count_ == kTermBatch) flush_terms();
}

void CalibrationFilter::flush_terms() {
  if (batch_count_ == 0) return;
  for (int k = batch_count_; k < kTermBatch; ++k) {  // an empty sample adds zeros: the sums stay
    std::fill_n(batch_c_.data() + k * kTermRows, kTermRows, 0.0);
    std::fill_n(batch_s_.data() + k * kTermCols, kTermCols, 0.0);
  }
  sum_kernel()(OrderedSums{term_sums_.data(), kTermRows, 3 * n_scalars_, kTermBatch, batch_c_.data(), kTermRows,
                           batch_s_.data(), kTermCols, 1});
  batch_count_ = 0;
}

void CalibrationFilter::fold_terms() {
  flush_terms();
  TermMat* const S[3] = {&S0_, &S1_, &S2_};
  const int ns = n_scalars_;
  for (int j = 0; j < 3; ++j) {
    // The sum of C(:, r) times scalar q, of moment j.
    const auto T = [&](int r, int q) {
      return Eigen::Map<const Vec3>(term_sums_.data() + (j * ns + q) * kTermRows + 3 * r);
    };
    TermMat& Sj = *S[j];
    for (int k = 0; k < 3; ++k) {
      Sj.block<3, 1>(0, gyro_bias_col_ + k) = -T(k, 0);
      Sj.block<3, 1>(3, accel_bias_col_ + k) = T(k, 0);
    }
    for (int e = 0; e < n_gyro_entries_; ++e) {
      const MatrixEntry& m = gyro_entries_[static_cast<size_t>(e)];
      Sj.block<3, 1>(0, m.col) = -T(m.row, 1 + m.input);
    }
    for (int e = 0; e < n_accel_entries_; ++e) {
      const MatrixEntry& m = accel_entries_[static_cast<size_t>(e)];
      Sj.block<3, 1>(3, m.col) = T(m.row, 4 + m.input);
    }
    if (nonlinearity_scalar_ >= 0)
      for (int k = 0; k < 3; ++k) Sj.block<3, 1>(3, nonlinearity_col_ + k) = T(k, nonlinearity_scalar_ + k);
    for (int p = 0; p < n_lever_pairs_; ++p) {
      const LeverPair& l = lever_pairs_[static_cast<size_t>(p)];
      Sj.block<3, 1>(3, l.col) = T(l.accel, lever_scalar_ + p);
    }
    if (time_offset_scalar_ >= 0) {
      const Vec3 Cu = T(0, time_offset_scalar_) + T(1, time_offset_scalar_ + 1) + T(2, time_offset_scalar_ + 2);
      const Vec3 Cdv = T(0, 4) + T(1, 5) + T(2, 6);
      Sj.block<3, 1>(3, time_offset_col_) = Cu - w_in_n_.cross(Cdv);
    }
  }
  std::fill_n(term_sums_.data(), 3 * ns * kTermRows, 0.0);
}

void CalibrationFilter::add_sample(const Mat3& C_n_p, const Vec3& dtheta, const Vec3& dv, const Vec3& alpha,
                                   double h, double to_window_end) {
  if (prop_ == Propagation::kFast) {
    accumulate_terms(C_n_p, dtheta, dv, alpha, h, to_window_end);
    return;
  }
  // Exact: the full A at this sample, with the static navigation block of the fast path.
  filter::LinearizationPoint p = point_;
  p.C_n_p = C_n_p;
  p.w_ip_p = dtheta / h;
  p.f_ip_p = dv / h;
  p.dw_ip_p = alpha;
  LayoutMat A = filter::system_matrix(p, layout_);
  A.topLeftCorner(n_, n_) = A_nn_;
  const LayoutMat Phi = filter::transition_matrix(A, h);
  const LayoutMat Qd = filter::discrete_process_noise(A, Qc_, h);
  Q_win_ = Phi * Q_win_ * Phi.transpose() + Qd;
  Phi_win_ = Phi * Phi_win_;
}

void CalibrationFilter::predict() {
  if (prop_ == Propagation::kFast) {
    predict_fast();  // checks what it changed
    return;
  }
  predict_exact();
  if (!x_.allFinite() || !P_.allFinite())
    throw FilterError("the calibration filter's state became NaN or infinite in a time update");
}

void CalibrationFilter::predict_fast() {
  const int n = n_, m = m_, d = dim_;
  fold_terms();
  const SumKernel kernel = sum_kernel();
  const auto sums = [&](double* T, int rows, int cols, int count, const double* c, int c_stride, const double* s,
                        int s_k, int s_j) { kernel(OrderedSums{T, rows, cols, count, c, c_stride, s, s_k, s_j}); };
  // Φ_top = [Φnn Φns], Φns = S0 + A_nn·S1 + A_nn²·S2/2 (the terms' rows are φ and δv: A's first
  // six columns).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 9, filter::kMaxStates> top(n, d);
  top.leftCols(n) = Phi_nn_;
  top.rightCols(m).setZero();
  top.block(0, n, 6, m) = S0_;
  sums(top.data() + n * n, n, m, 6, A_nn_.data(), n, S1_.data(), 1, 6);
  sums(top.data() + n * n, n, m, 6, A2_half_.data(), n, S2_.data(), 1, 6);
  Phi_ns_ = top.rightCols(m);
  // x_n' = Φ_top·x.
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1> xn = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1>::Zero(n);
  sums(xn.data(), n, 1, d, top.data(), n, x_.data(), 1, 0);
  x_.head(n) = xn;
  // P' = Φ P Φᵀ + Q with Φ = [[Φnn, Φns], [0, I]]: with E = Φ_top·P,
  //   Pns' = E_s = Φnn Pns + Φns Pss,  Pnn' = E·Φ_topᵀ + Qnn,  Pss' = Pss + Qss.
  // Eᵀ = P·Φ_topᵀ (P symmetric) runs down P's columns, the long side; Pnn' = Φ_top·Eᵀ.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, filter::kMaxStates, 9> Et =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, filter::kMaxStates, 9>::Zero(d, n);
  sums(Et.data(), d, n, d, P_.data(), d, top.data(), n, 1);
  NavMat Pnn = NavMat::Zero(n, n);
  sums(Pnn.data(), n, n, d, top.data(), n, Et.data(), 1, d);
  Pnn += Qd_nn_;
  P_.topLeftCorner(n, n) = 0.5 * (Pnn + Pnn.transpose());
  P_.bottomLeftCorner(m, n) = Et.bottomRows(m);
  P_.topRightCorner(n, m) = Et.bottomRows(m).transpose();
  for (int i = n; i < d; ++i) P_(i, i) += Qc_(i, i) * T_;
  // What changed: the navigation states, P's navigation rows and columns, its diagonal.
  if (!xn.allFinite() || !Et.allFinite() || !Pnn.allFinite() || !P_.diagonal().allFinite())
    throw FilterError("the calibration filter's state became NaN or infinite in a time update");
}

namespace {
constexpr int max_of(int size, int max) { return size == Eigen::Dynamic ? max : size; }
}  // namespace

void CalibrationFilter::predict_exact() {
  x_ = Phi_win_ * x_;
  P_ = Phi_win_ * P_ * Phi_win_.transpose() + Q_win_;
  P_ = 0.5 * (P_ + P_.transpose());
  Phi_ns_ = Phi_win_.topRightCorner(n_, m_);
  Phi_win_.setIdentity();
  Q_win_.setZero();
}

LayoutMat CalibrationFilter::last_transition() const {
  LayoutMat Phi = LayoutMat::Identity(dim_, dim_);
  Phi.topLeftCorner(n_, n_) = Phi_nn_;
  Phi.topRightCorner(n_, m_) = Phi_ns_;
  return Phi;
}

UpdateStats CalibrationFilter::update(const Vec<6>& z, const std::array<int, 6>& idx, int rows, const Vec<6>& r) {
  if (rows < 1 || rows > 6) throw std::invalid_argument("calibration filter: 1 to 6 measurement rows");
  // Zero velocity (3 rows) and with the known position (6) on the 30- and 40-state layouts at
  // compile time, the rest at run time.
  if (dim_ == 30 && rows == 3) return update_fixed<30, 3>(z, idx, rows, r);
  if (dim_ == 30 && rows == 6) return update_fixed<30, 6>(z, idx, rows, r);
  if (dim_ == 40 && rows == 3) return update_fixed<40, 3>(z, idx, rows, r);
  if (dim_ == 40 && rows == 6) return update_fixed<40, 6>(z, idx, rows, r);
  return update_fixed<Eigen::Dynamic, Eigen::Dynamic>(z, idx, rows, r);
}

template <int D, int R>
UpdateStats CalibrationFilter::update_fixed(const Vec<6>& z, const std::array<int, 6>& idx, int rows,
                                            const Vec<6>& r) {
  constexpr int kD = max_of(D, filter::kMaxStates), kR = max_of(R, 6);
  using RowsMat = Eigen::Matrix<double, R, R, 0, kR, kR>;
  using RowVec = Eigen::Matrix<double, R, 1, 0, kR, 1>;
  using Gain = Eigen::Matrix<double, D, R, 0, kD, kR>;
  const int n = dim_;
  Eigen::Map<Eigen::Matrix<double, D, D>> P(P_.data(), n, n);
  Eigen::Map<Eigen::Matrix<double, D, 1>> x(x_.data(), n);
  Gain G(n, rows);  // P·Hᵀ: H selects the states idx
  for (int j = 0; j < rows; ++j) G.col(j) = P.col(idx[static_cast<size_t>(j)]);
  RowsMat HPHt(rows, rows);
  RowVec y(rows);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < rows; ++j) HPHt(i, j) = G(idx[static_cast<size_t>(i)], j);
    y(i) = z(i) - x(idx[static_cast<size_t>(i)]);
  }
  RowsMat S = HPHt;
  S.diagonal() += r.head(rows);
  const Eigen::LLT<RowsMat> llt(S);
  if (llt.info() != Eigen::Success || !y.allFinite())
    throw FilterError("the innovation covariance of a measurement is not positive definite (or the measurement is NaN)");
  const Gain K = llt.solve(G.transpose()).transpose();
  UpdateStats st;
  st.rows = rows;
  st.nis = y.dot(llt.solve(y));
  st.innovation.head(rows) = y;
  x.noalias() += K.lazyProduct(y);
  // Joseph form, P' = (I − KH)·P·(I − KH)ᵀ + K·R·Kᵀ, for any K: with A = (I − KH)·P = P − K·Gᵀ,
  // A·Hᵀ = G − K·H·P·Hᵀ and P' = A − A·Hᵀ·Kᵀ + K·R·Kᵀ = P + K·Uᵀ − (A·Hᵀ)·Kᵀ with U = K·R − G.
  // Formed on the lower triangle and mirrored: exactly symmetric, half the products.
  Gain AHt = G;
  AHt.noalias() -= K.lazyProduct(HPHt);
  const Gain U = K * r.head(rows).asDiagonal() - G;
  for (int j = 0; j < n; ++j) {
    const int len = n - j;
    P.col(j).tail(len).noalias() += K.bottomRows(len).lazyProduct(U.row(j).transpose());
    P.col(j).tail(len).noalias() -= AHt.bottomRows(len).lazyProduct(K.row(j).transpose());
    P.row(j).tail(len - 1) = P.col(j).tail(len - 1).transpose();
  }
  if (!x.allFinite() || !P.allFinite()) throw FilterError("the calibration filter's state became NaN in an update");
  if (P.diagonal().minCoeff() < 0.0)
    throw FilterError("the calibration filter's covariance lost positive definiteness");
  last_idx_ = idx;
  last_rows_ = rows;
  last_K_ = K;
  last_S_factor_ = llt.matrixL();
  return st;
}

void CalibrationFilter::add_sample_of(const Mat3& C, const Vec3& dth, const Vec3& dv, const Vec3& alpha, double h,
                                      double tau, const LayoutVec& x, StateMoments* mo) const {
  if (prop_ != Propagation::kFast)
    throw std::logic_error("calibration filter: another state's moments need the fast propagation");
  // accumulate_terms' G times x_s: the φ rows −C·(ε·h + δE·Δθ), the δv rows C·(∇·h + δK·Δv +
  // the optional terms). x_s is constant over the window: its matrices are formed once.
  if (!mo->formed) {
    const auto xs = [&](int col) { return x(n_ + col); };
    mo->eps = Vec3(xs(gyro_bias_col_), xs(gyro_bias_col_ + 1), xs(gyro_bias_col_ + 2));
    mo->nabla = Vec3(xs(accel_bias_col_), xs(accel_bias_col_ + 1), xs(accel_bias_col_ + 2));
    mo->E.setZero();
    mo->K.setZero();
    for (int e = 0; e < n_gyro_entries_; ++e) {
      const MatrixEntry& m = gyro_entries_[static_cast<size_t>(e)];
      mo->E(m.row, m.input) = xs(m.col);
    }
    for (int e = 0; e < n_accel_entries_; ++e) {
      const MatrixEntry& m = accel_entries_[static_cast<size_t>(e)];
      mo->K(m.row, m.input) = xs(m.col);
    }
    if (nonlinearity_col_ >= 0)
      mo->nonlinearity = Vec3(xs(nonlinearity_col_), xs(nonlinearity_col_ + 1), xs(nonlinearity_col_ + 2));
    mo->lever.setZero();
    if (layout_.options().lever_arms)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
          if (const int i = layout_.lever_index(k, j); i >= 0) mo->lever(k, j) = x(i);
    mo->time_offset = time_offset_col_ >= 0 ? xs(time_offset_col_) : 0.0;
    mo->formed = true;
  }
  const Vec3 vg = h * mo->eps + mo->E * dth;
  Vec3 va = h * mo->nabla + mo->K * dv;
  if (nonlinearity_col_ >= 0) va += mo->nonlinearity.cwiseProduct(dv.cwiseProduct(dv)) / h;
  if (layout_.options().lever_arms) {
    const Vec3 w = dth / h;
    const Mat3 wx = skew(w);
    const Mat3 W = skew(alpha) + wx * wx;
    va += h * W.cwiseProduct(mo->lever).rowwise().sum();
  }
  Vec<6> g;
  g.head<3>() = -(C * vg);
  g.tail<3>() = C * va;
  if (time_offset_col_ >= 0) g.tail<3>() += (C * dth.cross(dv) / h - w_in_n_.cross(C * dv)) * mo->time_offset;
  mo->s0 += g;
  mo->s1 += tau * g;
  mo->s2 += (tau * tau) * g;
}

void CalibrationFilter::propagate(LayoutVec* x, StateMoments* mo) const {
  if (prop_ != Propagation::kFast)
    throw std::logic_error("calibration filter: only the fast propagation keeps the window's transition");
  const int n = n_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1> xn = Phi_nn_ * x->head(n);
  xn.head<6>() += mo->s0;
  xn.noalias() += A_nn_.leftCols(6) * mo->s1;
  xn.noalias() += A2_half_.leftCols(6) * mo->s2;
  x->head(n) = xn;
  *mo = StateMoments{};
}

UpdateStats CalibrationFilter::update_other(const Vec<6>& z, LayoutVec* x) const {
  if (last_rows_ == 0) throw std::logic_error("calibration filter: no update to share yet");
  const int rows = last_rows_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y(rows);
  for (int i = 0; i < rows; ++i) y(i) = z(i) - (*x)(last_idx_[static_cast<size_t>(i)]);
  if (!y.allFinite()) throw FilterError("a measurement is NaN");
  UpdateStats st;
  st.rows = rows;
  st.nis = last_S_factor_.triangularView<Eigen::Lower>().solve(y).squaredNorm();
  st.innovation.head(rows) = y;
  x->noalias() += last_K_ * y;
  if (!x->allFinite()) throw FilterError("the calibration filter's state became NaN in an update");
  return st;
}

}  // namespace rinskit::calib
