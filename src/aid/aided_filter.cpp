#include "rinskit/aid/aided_filter.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"

namespace rinskit::aid {

namespace {
filter::LayoutOptions base_options(const AidedStates& s) {
  filter::LayoutOptions o;
  o.position = true;
  o.biases = true;
  o.matrices = s.sensor_matrices;
  return o;
}
}  // namespace

AidedLayout::AidedLayout(const AidedStates& states) : states_(states), base_(base_options(states)) {
  size_ = base_.size();
  names_ = base_.names();
  if (states.velocity_log) {
    dvl_ = size_;
    size_ += 4;
    for (const char* n : {"dvl_scale", "dvl_mu_x", "dvl_mu_y", "dvl_mu_z"}) names_.emplace_back(n);
  }
}

int AidedLayout::index(const std::string& name) const {
  for (int i = 0; i < size_; ++i)
    if (names_[static_cast<size_t>(i)] == name) return i;
  return -1;
}

void set_gravity_gradient(filter::LinearizationPoint* p) {
  const filter::GravityGradient g = filter::normal_gravity_gradient(p->lat, p->h);
  p->dgU_dlat = -g.d_lat;  // g_U = −γ
  p->dgU_dh = -g.d_h;
}

AidedFilter::AidedFilter(const AidedLayout& layout, const AidedNoise& noise, const LayoutMat& P0)
    : layout_(layout), noise_(noise) {
  const int n = layout_.size();
  if (P0.rows() != n || P0.cols() != n)
    throw std::invalid_argument(fmt::format("aided filter: P0 must be {0}×{0}", n));
  if (!P0.allFinite() || P0.diagonal().minCoeff() < 0.0 ||
      (P0 - P0.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1e-300, P0.cwiseAbs().maxCoeff()))
    throw std::invalid_argument("aided filter: P0 must be finite and symmetric with a non-negative diagonal");
  for (double q : {noise.gyro_arw, noise.accel_vrw, noise.gyro_bias_rw, noise.accel_bias_rw, noise.gyro_matrix_rw,
                   noise.accel_matrix_rw})
    if (!(q >= 0.0) || !std::isfinite(q)) throw std::invalid_argument("aided filter: noise densities must be >= 0 and finite");
  const filter::StateLayout& L = layout_.base();
  Qc_ = LayoutMat::Zero(n, n);
  for (int i = 0; i < 3; ++i) {
    // −C·w_g and C·w_a with isotropic white noise: C·Cᵀ = I, so the attitude does not enter.
    Qc_(L.att() + i, L.att() + i) = noise.gyro_arw * noise.gyro_arw;
    Qc_(L.vel() + i, L.vel() + i) = noise.accel_vrw * noise.accel_vrw;
    Qc_(L.gyro_bias() + i, L.gyro_bias() + i) = noise.gyro_bias_rw * noise.gyro_bias_rw;
    Qc_(L.accel_bias() + i, L.accel_bias() + i) = noise.accel_bias_rw * noise.accel_bias_rw;
  }
  calib::set_matrix_random_walks(L, noise, &Qc_);  // the sensor matrices' random walks (re-calibration)
  x_ = LayoutVec::Zero(n);
  P_ = P0;
  Phi_ = LayoutMat::Identity(n, n);
  Qd_ = LayoutMat::Zero(n, n);
}

void AidedFilter::predict(const filter::LinearizationPoint& p, double T) {
  if (!(T > 0.0) || !std::isfinite(T)) throw std::invalid_argument("aided filter: the window must be > 0 and finite");
  const filter::StateLayout& L = layout_.base();
  const int n = layout_.size();
  const int nn = L.num_nav();  // 9: φ, δv, δp
  // The model's rows for the sensor states are zero (constants driven by white noise only), so
  // A = [[A_nn, A_ns], [0, 0]] and Φ(s) = [[Φ_nn(s), Ψ(s)·A_ns], [0, I]] with the series of
  // exp(A_nn·s) and Ψ(s) = ∫₀ˢ exp(A_nn·u) du.
  LayoutMat A = LayoutMat::Zero(n, n);
  A.topLeftCorner(L.size(), L.size()) = filter::system_matrix(p, L);
  using NavMat = Eigen::Matrix<double, 9, 9>;
  using NavRows = Eigen::Matrix<double, 9, Eigen::Dynamic, 0, 9, filter::kMaxStates>;
  const NavMat Ann = A.topLeftCorner(nn, nn);
  const int m = n - nn;
  // (Products of these small matrices are written lazy: coefficient loops the compiler unrolls,
  // several times faster than the packed general product at these sizes; bench/aided_bench.)
  // The navigation rows [Φ_nn(s), Φ_ns(s)] of Φ(s), by the series to the sixth power:
  // Φ_nn = Σ A^k s^k/k!, Ψ = Σ A^k s^(k+1)/(k+1)!. The powers of A_nn are formed once and
  // weighted for each s (the window's end and the three quadrature nodes below).
  std::array<NavMat, 7> Ak;
  Ak[0].setIdentity();
  Ak[1] = Ann;
  for (int k = 2; k <= 6; ++k) Ak[static_cast<size_t>(k)].noalias() = Ak[static_cast<size_t>(k - 1)].lazyProduct(Ann);
  const Eigen::Matrix<double, 9, Eigen::Dynamic, 0, 9, filter::kMaxStates> Ans = A.topRightCorner(nn, m);
  auto nav_rows = [&](double s) {
    NavMat phi = Ak[0], psi = Ak[0] * s;
    double c = 1.0;  // s^k/k!
    for (int k = 1; k <= 6; ++k) {
      c *= s / k;
      phi += c * Ak[static_cast<size_t>(k)];
      psi += (c * s / (k + 1)) * Ak[static_cast<size_t>(k)];
    }
    NavRows M(nn, n);
    M.leftCols(nn) = phi;
    M.rightCols(m).noalias() = psi.lazyProduct(Ans);
    return M;
  };
  const NavRows M = nav_rows(T);
  Phi_.setIdentity(n, n);
  Phi_.topRows(nn) = M;

  // Q = ∫₀ᵀ Φ(s)·Q_c·Φ(s)ᵀ ds by three-point Gauss–Legendre (exact to the fifth power of s,
  // which covers the leading term of every element: the s⁴ of a bias random walk reaching the
  // position). Q_c is diagonal, and the sensor rows of Φ(s) are the identity, so the sensor
  // block is Q_c·T exactly and the cross block is ∫ Φ_ns(s) ds·Q_c,ss.
  const auto qc = Qc_.diagonal();
  Qd_ = Qc_ * T;
  Qd_.topLeftCorner(nn, nn).setZero();
  const double a = 0.5 * std::sqrt(0.6);
  for (const auto& [node, weight] : {std::pair{0.5 - a, 5.0 / 18.0}, std::pair{0.5, 8.0 / 18.0},
                                     std::pair{0.5 + a, 5.0 / 18.0}}) {
    const NavRows Mi = nav_rows(node * T);
    const NavRows MQ = Mi * qc.asDiagonal();
    Qd_.topLeftCorner(nn, nn).noalias() += (weight * T) * MQ.lazyProduct(Mi.transpose());
    Qd_.topRightCorner(nn, m) += (weight * T) * MQ.rightCols(m);
  }
  Qd_.bottomLeftCorner(m, nn) = Qd_.topRightCorner(nn, m).transpose();

  // P ← Φ·P·Φᵀ + Q by blocks: only the navigation rows of Φ differ from I.
  const NavRows MP = M.lazyProduct(P_);
  P_.topLeftCorner(nn, nn).noalias() = MP.lazyProduct(M.transpose());
  P_.topRightCorner(nn, m) = MP.rightCols(m);
  P_.bottomLeftCorner(m, nn) = P_.topRightCorner(nn, m).transpose();
  P_ += Qd_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  x_.head(nn) = M.lazyProduct(x_).eval();
  if (!x_.allFinite() || !P_.allFinite())
    throw std::runtime_error("the aided filter's state became NaN or infinite in a time update");
}

AidedUpdateStats AidedFilter::update(const AidedMeasurement& m, double gate) {
  const int n = layout_.size();
  const int r = m.rows;
  if (r < 1 || r > 6 || m.H.rows() != r || m.H.cols() != n || m.z.size() != r || m.r.size() != r)
    throw std::invalid_argument("aided filter: a measurement needs 1 to 6 rows and the layout's columns");
  AidedUpdateStats st;
  st.rows = r;
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using Gain = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, filter::kMaxStates, 6>;
  const Gain PHt = P_ * m.H.transpose();
  RowMat S = m.H * PHt;
  S.diagonal() += m.r;
  const Eigen::LLT<RowMat> llt(S);
  if (llt.info() != Eigen::Success || !m.z.allFinite())
    throw std::runtime_error("the innovation covariance of a measurement is not positive definite (or it is NaN)");
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y = m.z - m.H * x_;
  st.nis = y.dot(llt.solve(y));
  if (gate > 0.0 && st.nis > gate) {
    st.rejected = true;
    return st;
  }
  // K = P·Hᵀ·S⁻¹. Joseph form (I − KH)·P·(I − KH)ᵀ + K·R·Kᵀ, expanded to
  // P − K·(PHᵀ)ᵀ − PHᵀ·Kᵀ + K·S·Kᵀ: the same matrix for any K, in O(n²·rows).
  const Gain K = llt.solve(PHt.transpose()).transpose();
  x_ += K * y;
  const Gain KS = K * S;
  P_ += -K * PHt.transpose() - PHt * K.transpose() + KS * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  if (!x_.allFinite() || !P_.allFinite()) throw std::runtime_error("the aided filter's state became NaN in an update");
  if (P_.diagonal().minCoeff() < 0.0) throw std::runtime_error("the aided filter's covariance lost positive definiteness");
  return st;
}

namespace {
AidedMeasurement empty(const AidedLayout& L, int rows) {
  AidedMeasurement m;
  m.rows = rows;
  m.z.setZero(rows);
  m.H.setZero(rows, L.size());
  m.r.setZero(rows);
  return m;
}
}  // namespace

AidedMeasurement gnss_position(const AidedLayout& L, double lat, double h, const Vec3& lever_n, const Vec3& dpos_enu,
                               double sigma) {
  AidedMeasurement m = empty(L, 3);
  const int att = L.base().att(), pos = L.base().pos();
  m.z = dpos_enu;
  // δ(C_n_b·l) = −φ×(C_n_b·l) = (C_n_b·l)×φ.
  m.H.block<3, 3>(0, att) = skew(lever_n);
  m.H(0, pos + 1) = (earth::prime_vertical_radius(lat) + h) * std::cos(lat);  // E: δλ
  m.H(1, pos + 0) = earth::meridian_radius(lat) + h;                         // N: δL
  m.H(2, pos + 2) = 1.0;                                                     // U: δh
  m.r.setConstant(sigma * sigma);
  return m;
}

AidedMeasurement gnss_velocity(const AidedLayout& L, const Vec3& lever_velocity_n, const Vec3& dv, double sigma) {
  AidedMeasurement m = empty(L, 3);
  m.z = dv;
  m.H.block<3, 3>(0, L.base().att()) = skew(lever_velocity_n);
  m.H.block<3, 3>(0, L.base().vel()).setIdentity();
  m.r.setConstant(sigma * sigma);
  return m;
}

AidedMeasurement velocity_log(const AidedLayout& L, const Mat3& C_n_b, const Vec3& v_n, const Vec3& v_b_measured,
                              const Vec3& residual_b, double sigma) {
  AidedMeasurement m = empty(L, 3);
  const Mat3 C_b_n = C_n_b.transpose();
  m.z = residual_b;
  m.H.block<3, 3>(0, L.base().att()) = -C_b_n * skew(v_n);
  m.H.block<3, 3>(0, L.base().vel()) = C_b_n;
  if (const int d = L.velocity_log(); d >= 0) {
    m.H.block<3, 1>(0, d) = -v_b_measured;
    m.H.block<3, 3>(0, d + 1) = -skew(v_b_measured);
  }
  m.r.setConstant(sigma * sigma);
  return m;
}

AidedMeasurement zero_velocity(const AidedLayout& L, const Vec3& v_n, double sigma) {
  AidedMeasurement m = empty(L, 3);
  m.z = v_n;
  m.H.block<3, 3>(0, L.base().vel()).setIdentity();
  m.r.setConstant(sigma * sigma);
  return m;
}

AidedMeasurement vertical_reference(const AidedLayout& L, double dh, double v_up, double sigma_h, double sigma_vu) {
  AidedMeasurement m = empty(L, 2);
  m.z << dh, v_up;
  m.H(0, L.base().pos() + 2) = 1.0;
  m.H(1, L.base().vel() + 2) = 1.0;
  m.r << sigma_h * sigma_h, sigma_vu * sigma_vu;
  return m;
}

}  // namespace rinskit::aid
