#include "rinskit/calib/calibration_filter.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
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
  Phi_win_.setIdentity();
  Q_win_.setZero();
}

void CalibrationFilter::accumulate_terms(const Mat3& C, const Vec3& dth, const Vec3& dv, const Vec3& alpha, double h,
                                         double tau) {
  // G = ∫ A_ns ds over the sample: the sensor columns of filter::system_matrix times h, with
  // ω·h = Δθ and f·h = Δv. Only the blocks a sample touches are summed: the gyro columns have
  // φ rows only, the accelerometer columns δv rows only; every other entry of G is zero, and
  // adding it would leave the sums as they are.
  const double tau2 = tau * tau;
  const auto add = [&](int row, int col, const Vec3& g) {
    S0_.block<3, 1>(row, col) += g;
    S1_.block<3, 1>(row, col) += tau * g;
    S2_.block<3, 1>(row, col) += tau2 * g;
  };
  const Mat3 Ch = C * h;
  const Mat3 minus_Ch = -Ch;
  for (int k = 0; k < 3; ++k) {
    add(0, gyro_bias_col_ + k, minus_Ch.col(k));
    add(3, accel_bias_col_ + k, Ch.col(k));
  }
  for (int e = 0; e < n_gyro_entries_; ++e) {
    const MatrixEntry& m = gyro_entries_[static_cast<size_t>(e)];
    add(0, m.col, Vec3(-C.col(m.row) * dth(m.input)));
  }
  for (int e = 0; e < n_accel_entries_; ++e) {
    const MatrixEntry& m = accel_entries_[static_cast<size_t>(e)];
    add(3, m.col, Vec3(C.col(m.row) * dv(m.input)));
  }
  if (nonlinearity_col_ >= 0)
    for (int k = 0; k < 3; ++k) add(3, nonlinearity_col_ + k, Vec3(C.col(k) * (dv(k) * dv(k) / h)));
  if (layout_.options().lever_arms) {
    const Vec3 w = dth / h;
    const Mat3 wx = skew(w);
    const Mat3 W = skew(alpha) + wx * wx;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        if (const int i = layout_.lever_index(k, j); i >= 0) add(3, i - n_, Vec3(C.col(k) * (W(k, j) * h)));
  }
  if (time_offset_col_ >= 0) add(3, time_offset_col_, Vec3(C * dth.cross(dv) / h - w_in_n_.cross(C * dv)));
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
  if (prop_ == Propagation::kFast)
    predict_fast();
  else
    predict_exact();
  if (!x_.allFinite() || !P_.allFinite())
    throw FilterError("the calibration filter's state became NaN or infinite in a time update");
}

void CalibrationFilter::predict_fast() {
  const int n = n_, m = m_;
  Phi_ns_.setZero();
  Phi_ns_.topRows(6) = S0_;
  Phi_ns_.noalias() += A_nn_.leftCols(6) * S1_;
  Phi_ns_.noalias() += A2_half_.leftCols(6) * S2_;
  S0_.setZero();
  S1_.setZero();
  S2_.setZero();

  x_.head(n) = Phi_nn_ * x_.head(n) + Phi_ns_ * x_.tail(m);
  // P' = Φ P Φᵀ + Q with Φ = [[Φnn, Φns], [0, I]]:
  //   Pns' = Φnn Pns + Φns Pss,  Pnn' = (Φnn Pnn + Φns Psn) Φnnᵀ + Pns' Φnsᵀ + Qnn,  Pss' = Pss + Qss.
  const CrossMat B = Phi_nn_ * P_.topRightCorner(n, m) + Phi_ns_ * P_.bottomRightCorner(m, m);
  const NavMat D = Phi_nn_ * P_.topLeftCorner(n, n) + Phi_ns_ * P_.bottomLeftCorner(m, n);
  NavMat Pnn = D * Phi_nn_.transpose();
  Pnn.noalias() += B * Phi_ns_.transpose();
  Pnn += Qd_nn_;
  P_.topLeftCorner(n, n) = 0.5 * (Pnn + Pnn.transpose());
  P_.topRightCorner(n, m) = B;
  P_.bottomLeftCorner(m, n) = B.transpose();
  for (int i = n; i < dim_; ++i) P_(i, i) += Qc_(i, i) * T_;
}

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
  using RowsMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using GainMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, filter::kMaxStates, 6>;
  if (rows < 1 || rows > 6) throw std::invalid_argument("calibration filter: 1 to 6 measurement rows");
  GainMat PHt(dim_, rows);
  for (int j = 0; j < rows; ++j) PHt.col(j) = P_.col(idx[static_cast<size_t>(j)]);
  RowsMat S(rows, rows);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y(rows);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < rows; ++j) S(i, j) = PHt(idx[static_cast<size_t>(i)], j);
    S(i, i) += r(i);
    y(i) = z(i) - x_(idx[static_cast<size_t>(i)]);
  }
  const Eigen::LLT<RowsMat> llt(S);
  if (llt.info() != Eigen::Success || !y.allFinite())
    throw FilterError("the innovation covariance of a measurement is not positive definite (or the measurement is NaN)");
  const GainMat K = llt.solve(PHt.transpose()).transpose();
  UpdateStats st;
  st.rows = rows;
  st.nis = y.dot(llt.solve(y));
  st.innovation.head(rows) = y;
  x_.noalias() += K * y;
  // Joseph form as products: A = (I − KH)·P, then P' = A·(I − KH)ᵀ + K·R·Kᵀ.
  LayoutMat A = P_;
  A.noalias() -= K * PHt.transpose();  // H·P = (P·Hᵀ)ᵀ, P symmetric
  GainMat AHt(dim_, rows);
  for (int j = 0; j < rows; ++j) AHt.col(j) = A.col(idx[static_cast<size_t>(j)]);
  P_ = A;
  P_.noalias() -= AHt * K.transpose();
  P_.noalias() += K * r.head(rows).asDiagonal() * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  if (!x_.allFinite() || !P_.allFinite()) throw FilterError("the calibration filter's state became NaN in an update");
  if (P_.diagonal().minCoeff() < 0.0)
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
