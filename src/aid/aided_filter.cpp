#include "rinskit/aid/aided_filter.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/filter/nav_rows_transition.hpp"
#include "rinskit/math/ordered_sums.hpp"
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
  if (n != 15 && n != 19 && n != 30 && n != 34)
    throw std::invalid_argument(fmt::format("aided filter: no layout has {} states", n));
  if (!P0.allFinite() || P0.diagonal().minCoeff() < 0.0 ||
      (P0 - P0.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1e-300, P0.cwiseAbs().maxCoeff()))
    throw std::invalid_argument("aided filter: P0 must be finite and symmetric with a non-negative diagonal");
  for (double q : {noise.gyro_arw, noise.accel_vrw, noise.gyro_bias_rw, noise.accel_bias_rw, noise.gyro_matrix_rw,
                   noise.accel_matrix_rw})
    if (!(q >= 0.0) || !std::isfinite(q)) throw std::invalid_argument("aided filter: noise densities must be >= 0 and finite");
  const filter::StateLayout& L = layout_.base();
  qc_ = LayoutVec::Zero(n);
  for (int i = 0; i < 3; ++i) {
    // −C·w_g and C·w_a with isotropic white noise: C·Cᵀ = I, so the attitude does not enter.
    qc_(L.att() + i) = noise.gyro_arw * noise.gyro_arw;
    qc_(L.vel() + i) = noise.accel_vrw * noise.accel_vrw;
    qc_(L.gyro_bias() + i) = noise.gyro_bias_rw * noise.gyro_bias_rw;
    qc_(L.accel_bias() + i) = noise.accel_bias_rw * noise.accel_bias_rw;
  }
  // The sensor matrices' random walks (continuous re-calibration), on the diagonal of Q_c.
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) {
      if (const int g = L.gyro_matrix_index(row, col); g >= 0) qc_(g) = noise.gyro_matrix_rw * noise.gyro_matrix_rw;
      if (const int a = L.accel_matrix_index(row, col); a >= 0) qc_(a) = noise.accel_matrix_rw * noise.accel_matrix_rw;
    }
  for (int i = 0; i < n; ++i)
    if (qc_(i) > 0.0) noisy_.push_back(i);
  x_ = LayoutVec::Zero(n);
  P_ = P0;
  phi_rows_ = NavRows::Zero(9, n);
  phi_rows_.leftCols(9).setIdentity();
  q_rows_ = NavRows::Zero(9, n);
}

void AidedFilter::predict(const filter::LinearizationPoint& p, double T) {
  if (!(T > 0.0) || !std::isfinite(T)) throw std::invalid_argument("aided filter: the window must be > 0 and finite");
  switch (layout_.size()) {
    case 15: return predict_fixed<15>(p, T);
    case 19: return predict_fixed<19>(p, T);
    case 30: return predict_fixed<30>(p, T);
    default: return predict_fixed<34>(p, T);  // the constructor allows these four
  }
}

template <int N>
void AidedFilter::predict_fixed(const filter::LinearizationPoint& p, double T) {
  constexpr int kM = N - 9;  // the sensor states
  using NavMat = Mat<9, 9>;
  using Rows = Eigen::Matrix<double, 9, N>;
  using PMat = Eigen::Matrix<double, N, N>;
  const filter::StateLayout& L = layout_.base();
  // The model's rows for the sensor states are zero (constants driven by white noise only), so
  // A = [[A_nn, A_ns], [0, 0]] and Φ(s) = [[Φ_nn(s), Ψ(s)·A_ns], [0, I]] with the series of
  // exp(A_nn·s) and Ψ(s) = ∫₀ˢ exp(A_nn·u) du. (The velocity log's columns of A are zero.)
  const LayoutMat A = filter::system_matrix(p, L);
  const NavMat Ann = A.topLeftCorner<9, 9>();
  Eigen::Matrix<double, 9, kM> Ans = Eigen::Matrix<double, 9, kM>::Zero();
  Ans.leftCols(L.size() - 9) = A.block(0, 9, 9, L.size() - 9);
  Rows M, Q;
  filter::nav_rows_transition<N>(Ann, Ans, qc_.data(), noisy_, T, &M, &Q);
  Eigen::Map<PMat> P(P_.data());
  Eigen::Map<Eigen::Matrix<double, N, 1>> x(x_.data());
  filter::apply_nav_rows_transition<N>(M, Q, qc_.data(), noisy_, T, P);
  const Vec<9> xn = M.lazyProduct(x);
  x.template head<9>() = xn;
  phi_rows_ = M;
  q_rows_ = Q;
  T_ = T;
  ++predictions_;
  if (!std::isfinite(xn.sum()) || !std::isfinite(P.template topRows<9>().sum()))  // NaN or ∞ anywhere: a non-finite sum
    throw std::runtime_error("the aided filter's state became NaN or infinite in a time update");
}

LayoutMat AidedFilter::last_transition() const {
  const int n = layout_.size();
  LayoutMat Phi = LayoutMat::Identity(n, n);
  Phi.topRows(9) = phi_rows_;
  return Phi;
}

LayoutMat AidedFilter::last_process_noise() const {
  const int n = layout_.size();
  LayoutMat Q = LayoutMat::Zero(n, n);
  Q.topRows(9) = q_rows_;
  Q.bottomLeftCorner(n - 9, 9) = q_rows_.rightCols(n - 9).transpose();
  for (int j = 9; j < n; ++j) Q(j, j) = qc_(j) * T_;
  return Q;
}

AidedUpdateStats AidedFilter::update(const AidedMeasurement& m, double gate) {
  const int n = layout_.size();
  const int r = m.rows;
  if (r < 1 || r > 6 || m.H.rows() != r || m.H.cols() != n || m.z.size() != r || m.r.size() != r)
    throw std::invalid_argument("aided filter: a measurement needs 1 to 6 rows and the layout's columns");
  // The rows at compile time too: GNSS position and velocity (3 rows each, or 6 together) and the
  // velocity log (3) are fixed-size products, not the dynamic kernels' packing (bench/aided_bench).
  const auto rows = [&](auto fixed) {
    constexpr int N = decltype(fixed)::value;
    return r == 3 ? update_fixed<N, 3>(m, gate) : r == 6 ? update_fixed<N, 6>(m, gate)
                                                         : update_fixed<N, Eigen::Dynamic>(m, gate);
  };
  switch (n) {
    case 15: return rows(std::integral_constant<int, 15>{});
    case 19: return rows(std::integral_constant<int, 19>{});
    case 30: return rows(std::integral_constant<int, 30>{});
    default: return rows(std::integral_constant<int, 34>{});  // the constructor allows these four
  }
}

template <int N, int R>
AidedUpdateStats AidedFilter::update_fixed(const AidedMeasurement& m, double gate) {
  const int r = m.rows;
  AidedUpdateStats st;
  st.rows = r;
  constexpr int kMax = R == Eigen::Dynamic ? 6 : R;
  using RowMat = Eigen::Matrix<double, R, R, 0, kMax, kMax>;
  using RowVec = Eigen::Matrix<double, R, 1, 0, kMax, 1>;
  using Gain = Eigen::Matrix<double, N, R, 0, N, kMax>;
  Eigen::Map<Eigen::Matrix<double, N, N>> P(P_.data());
  Eigen::Map<Eigen::Matrix<double, N, 1>> x(x_.data());
  // The measurements touch a few states (the navigation errors, a velocity log's own): P·Hᵀ,
  // H·P·Hᵀ and H·x over H's non-zero columns only.
  std::array<int, N> cols{};
  int nc = 0;
  for (int c = 0; c < N; ++c)
    if (!m.H.col(c).isZero(0.0)) cols[static_cast<size_t>(nc++)] = c;
  Gain PHt = Gain::Zero(N, r);
  RowVec Hx = RowVec::Zero(r);
  // P·Hᵀ = Σ_c P(:, c)·H(:, c)ᵀ in the order of c, as ordered sums over each run of adjacent
  // columns (a GNSS fix's nine navigation columns are one run).
  const SumKernel sums = sum_kernel();
  for (int k = 0; k < nc;) {
    int e = k + 1;
    while (e < nc && cols[static_cast<size_t>(e)] == cols[static_cast<size_t>(e - 1)] + 1) ++e;
    const int c0 = cols[static_cast<size_t>(k)];
    sums(OrderedSums{PHt.data(), N, r, e - k, P.data() + c0 * N, N, m.H.data() + c0 * r, r, 1});
    for (int c = c0; c < c0 + e - k; ++c) Hx += m.H.col(c) * x(c);
    k = e;
  }
  RowMat S = RowMat::Zero(r, r);
  for (int k = 0; k < nc; ++k) {
    const int c = cols[static_cast<size_t>(k)];
    S.noalias() += m.H.col(c) * PHt.row(c);
  }
  S = 0.5 * (S + S.transpose()).eval();
  S.diagonal() += m.r;
  const Eigen::LLT<RowMat> llt(S);
  if (llt.info() != Eigen::Success || !m.z.allFinite())
    throw std::runtime_error("the innovation covariance of a measurement is not positive definite (or it is NaN)");
  // S = L·Lᵀ, u = L⁻¹·y, W = P·Hᵀ·L⁻ᵀ: the gain K = W·L⁻¹, K·y = W·u, yᵀS⁻¹y = |u|², and the
  // Joseph form's P for this gain, (I − KH)P(I − KH)ᵀ + KRKᵀ = P − K·S·Kᵀ = P − W·Wᵀ.
  const RowVec u = llt.matrixL().solve(RowVec(m.z - Hx));
  st.nis = u.squaredNorm();
  if (gate > 0.0 && st.nis > gate) {
    st.rejected = true;
    return st;
  }
  // W = P·Hᵀ·L⁻ᵀ, column i from the columns before it (forward substitution down whole columns:
  // Eigen's triangular solve of the transposed system was a tenth of the update).
  const auto& Lm = llt.matrixLLT();
  Gain W(N, r);
  for (int i = 0; i < r; ++i) {
    Eigen::Matrix<double, N, 1> w = PHt.col(i);
    for (int k = 0; k < i; ++k) w -= Lm(i, k) * W.col(k);
    W.col(i) = w / Lm(i, i);
  }
  x.noalias() += W * u;
  // P − W·Wᵀ as ordered sums (math/ordered_sums.hpp), P + Σ_k (−w_k)·w_kᵀ in place: elements
  // (i, j) and (j, i) are the same products in the same order, so P stays exactly symmetric.
  const Gain minus_W = -W;
  sums(OrderedSums{P.data(), N, N, r, minus_W.data(), N, W.data(), N, 1});
  // A NaN or an infinity anywhere makes the sums NaN or infinite (so does an overflow, which a
  // covariance near 1e308 has earned): one vectorised pass instead of a test per element.
  if (!std::isfinite(x.sum()) || !std::isfinite(P.sum()))
    throw std::runtime_error("the aided filter's state became NaN in an update");
  if (P.diagonal().minCoeff() < 0.0) throw std::runtime_error("the aided filter's covariance lost positive definiteness");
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

// The rows of a GNSS position (velocity) fix, written into m from row r0 (m already zero there).
void put_gnss_position(const AidedLayout& L, double lat, double h, const Vec3& lever_n, const Vec3& dpos_enu,
                       double sigma, AidedMeasurement* m, int r0) {
  const int att = L.base().att(), pos = L.base().pos();
  m->z.segment<3>(r0) = dpos_enu;
  // δ(C_n_b·l) = −φ×(C_n_b·l) = (C_n_b·l)×φ.
  m->H.block<3, 3>(r0, att) = skew(lever_n);
  m->H(r0 + 0, pos + 1) = (earth::prime_vertical_radius(lat) + h) * std::cos(lat);  // E: δλ
  m->H(r0 + 1, pos + 0) = earth::meridian_radius(lat) + h;                         // N: δL
  m->H(r0 + 2, pos + 2) = 1.0;                                                     // U: δh
  m->r.segment<3>(r0).setConstant(sigma * sigma);
}
void put_gnss_velocity(const AidedLayout& L, const Vec3& lever_velocity_n, const Vec3& dv, double sigma,
                       AidedMeasurement* m, int r0) {
  m->z.segment<3>(r0) = dv;
  m->H.block<3, 3>(r0, L.base().att()) = skew(lever_velocity_n);
  m->H.block<3, 3>(r0, L.base().vel()).setIdentity();
  m->r.segment<3>(r0).setConstant(sigma * sigma);
}
}  // namespace

AidedMeasurement gnss_position(const AidedLayout& L, double lat, double h, const Vec3& lever_n, const Vec3& dpos_enu,
                               double sigma) {
  AidedMeasurement m = empty(L, 3);
  put_gnss_position(L, lat, h, lever_n, dpos_enu, sigma, &m, 0);
  return m;
}

AidedMeasurement gnss_velocity(const AidedLayout& L, const Vec3& lever_velocity_n, const Vec3& dv, double sigma) {
  AidedMeasurement m = empty(L, 3);
  put_gnss_velocity(L, lever_velocity_n, dv, sigma, &m, 0);
  return m;
}

AidedMeasurement gnss_position_velocity(const AidedLayout& L, double lat, double h, const Vec3& lever_n,
                                        const Vec3& dpos_enu, double position_sigma, const Vec3& lever_velocity_n,
                                        const Vec3& dv, double velocity_sigma) {
  AidedMeasurement m = empty(L, 6);
  put_gnss_position(L, lat, h, lever_n, dpos_enu, position_sigma, &m, 0);
  put_gnss_velocity(L, lever_velocity_n, dv, velocity_sigma, &m, 3);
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
