#include "rinskit/filter/error_dynamics.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"

namespace rinskit::filter {
namespace {

// Taylor terms of exp(M) after scaling ‖M‖₁ to ≤ 0.5: 0.5^19/19! < 1e-22.
constexpr int kTaylorTerms = 18;
constexpr double kScaledNorm = 0.5;

// exp(M) by scaling and squaring of the Taylor series. Works for fixed and dynamic sizes.
template <typename Matrix>
Matrix expm(const Matrix& M) {
  // A NaN or infinite entry would make the squaring count below an out-of-range conversion
  // (maxCoeff() may skip a NaN, so test every entry).
  if (!M.allFinite()) throw std::invalid_argument("matrix exponential: the matrix (A·dt) is not finite");
  const double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm > kScaledNorm) s = static_cast<int>(std::ceil(std::log2(norm / kScaledNorm)));
  const Matrix X = M / std::ldexp(1.0, s);
  Matrix term = Matrix::Identity(M.rows(), M.cols());
  Matrix sum = term;
  for (int k = 1; k <= kTaylorTerms; ++k) {
    term = (term * X) / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}

}  // namespace

GravityGradient normal_gravity_gradient(double lat, double h) {
  // γ = γ0(s²)·H(s², h) with s = sin L (earth::normal_gravity, TR8350.2 eqs. 4-1 and 4-3).
  using namespace earth;
  const double s2 = std::sin(lat) * std::sin(lat);
  const double w = 1.0 - kE2 * s2;
  const double g0 = kGammaE * (1.0 + kSomiglianaK * s2) / std::sqrt(w);
  const double dg0_ds2 = kGammaE * (kSomiglianaK / std::sqrt(w) + (1.0 + kSomiglianaK * s2) * 0.5 * kE2 / (w * std::sqrt(w)));
  const double hf = 1.0 - 2.0 / kA * (1.0 + kF + kM - 2.0 * kF * s2) * h + 3.0 / (kA * kA) * h * h;
  const double dhf_ds2 = 4.0 * kF / kA * h;
  const double dhf_dh = -2.0 / kA * (1.0 + kF + kM - 2.0 * kF * s2) + 6.0 / (kA * kA) * h;
  GravityGradient g;
  g.d_lat = (dg0_ds2 * hf + g0 * dhf_ds2) * std::sin(2.0 * lat);  // ds²/dL = sin 2L
  g.d_h = g0 * dhf_dh;
  return g;
}

LinearizationPoint static_point(const Mat3& C_n_p, double lat, double h, double gravity) {
  LinearizationPoint p;
  p.C_n_p = C_n_p;
  p.lat = lat;
  p.h = h;
  p.w_ip_p = C_n_p.transpose() * earth::w_ie_n(lat);
  p.f_ip_p = C_n_p.transpose() * Vec3(0.0, 0.0, gravity);
  const GravityGradient gg = normal_gravity_gradient(lat, h);
  p.dgU_dlat = -gg.d_lat;  // g_U = −γ
  p.dgU_dh = -gg.d_h;
  return p;
}

namespace {

// A of eq. (12) at p into A (zeroed, size layout.size()), at the layout's offsets.
template <typename Matrix>
void fill_system_matrix(const LinearizationPoint& p, const StateLayout& L, Matrix& A) {
  const double sl = std::sin(p.lat), cl = std::cos(p.lat), tl = sl / cl, secl = 1.0 / cl;
  const double rmh = earth::meridian_radius(p.lat) + p.h;
  const double rnh = earth::prime_vertical_radius(p.lat) + p.h;
  const double ve = p.v_n.x(), vn = p.v_n.y();
  const double W = earth::kOmegaIe;
  const Mat3& C = p.C_n_p;
  const Vec3 w_ie_n = earth::w_ie_n(p.lat);
  const Vec3 w_en_n = earth::w_en_n(earth::Geodetic{p.lat, 0.0, p.h}, p.v_n);
  const Vec3 w_in_n = w_ie_n + w_en_n;
  const Vec3 f_n = C * p.f_ip_p;
  const int att = L.att(), vel = L.vel(), pos = L.pos();

  // δω_ie^n = J_wie_p·δp, δω_en^n = J_wen_v·δv + J_wen_p·δp, δp = (δL, δλ, δh).
  Mat3 J_wie_p = Mat3::Zero();
  J_wie_p(1, 0) = -W * sl;
  J_wie_p(2, 0) = W * cl;
  Mat3 J_wen_v = Mat3::Zero();
  J_wen_v(0, 1) = -1.0 / rmh;
  J_wen_v(1, 0) = 1.0 / rnh;
  J_wen_v(2, 0) = tl / rnh;
  Mat3 J_wen_p = Mat3::Zero();
  J_wen_p(0, 2) = vn / (rmh * rmh);
  J_wen_p(1, 2) = -ve / (rnh * rnh);
  J_wen_p(2, 0) = ve * secl * secl / rnh;
  J_wen_p(2, 2) = -ve * tl / (rnh * rnh);

  // Attitude: φ̇ = −ω_in×φ + δω_in − C·(E_g·ω + ε).
  A.template block<3, 3>(att, att) = -skew(w_in_n);
  A.template block<3, 3>(att, vel) = J_wen_v;
  // Velocity: δv̇ = f^n×φ + C·(K_a·f + ∇) − (2ω_ie + ω_en)×δv + v×(2δω_ie + δω_en) + δg.
  const Mat3 v_x = skew(p.v_n);
  A.template block<3, 3>(vel, att) = skew(f_n);
  A.template block<3, 3>(vel, vel) = -skew(2.0 * w_ie_n + w_en_n) + v_x * J_wen_v;
  if (pos >= 0) {
    A.template block<3, 3>(att, pos) = J_wie_p + J_wen_p;
    A.template block<3, 3>(vel, pos) = v_x * (2.0 * J_wie_p + J_wen_p);
    A(vel + 2, pos + 0) += p.dgU_dlat;
    A(vel + 2, pos + 2) += p.dgU_dh;
    // Position.
    A(pos + 0, vel + 1) = 1.0 / rmh;
    A(pos + 0, pos + 2) = -vn / (rmh * rmh);
    A(pos + 1, vel + 0) = secl / rnh;
    A(pos + 1, pos + 0) = ve * secl * tl / rnh;
    A(pos + 1, pos + 2) = -ve * secl / (rnh * rnh);
    A(pos + 2, vel + 2) = 1.0;
  }
  if (L.gyro_bias() >= 0) A.template block<3, 3>(att, L.gyro_bias()) = -C;
  if (L.accel_bias() >= 0) A.template block<3, 3>(vel, L.accel_bias()) = C;
  // Sensor matrices: ∂(E_g·ω)/∂E_g(r, c) = ω_c·e_r, likewise for K_a and f.
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      if (const int i = L.gyro_matrix_index(r, c); i >= 0) A.template block<3, 1>(att, i) = -C.col(r) * p.w_ip_p(c);
      if (const int i = L.accel_matrix_index(r, c); i >= 0) A.template block<3, 1>(vel, i) = C.col(r) * p.f_ip_p(c);
    }
  }
  if (L.nonlinearity() >= 0)
    for (int k = 0; k < 3; ++k) A.template block<3, 1>(vel, L.nonlinearity() + k) = C.col(k) * (p.f_ip_p(k) * p.f_ip_p(k));
  if (L.options().lever_arms) {
    const Mat3 wx = skew(p.w_ip_p);
    const Mat3 Wl = skew(p.dw_ip_p) + wx * wx;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        if (const int i = L.lever_index(k, j); i >= 0) A.template block<3, 1>(vel, i) = C.col(k) * Wl(k, j);
  }
  // f^p turns at ω_np^p = ω_ip^p − C_p_n·ω_in^n when f^n is constant: ∂f(t − τ)/∂τ = ω_np × f.
  if (L.time_offset() >= 0)
    A.template block<3, 1>(vel, L.time_offset()) = C * p.w_ip_p.cross(p.f_ip_p) - w_in_n.cross(f_n);
}

}  // namespace

StateMat system_matrix(const LinearizationPoint& p) {
  static const StateLayout kPaper = StateLayout::paper();
  StateMat A = StateMat::Zero();
  fill_system_matrix(p, kPaper, A);
  return A;
}

LayoutMat system_matrix(const LinearizationPoint& p, const StateLayout& layout) {
  LayoutMat A = LayoutMat::Zero(layout.size(), layout.size());
  fill_system_matrix(p, layout, A);
  return A;
}

int measurement_size(Measurement m) { return m == Measurement::kBoth ? 6 : 3; }

MeasurementMat measurement_matrix(Measurement m) {
  MeasurementMat H = MeasurementMat::Zero(measurement_size(m), kNumStates);
  int row = 0;
  if (m != Measurement::kPosition) {
    H.block<3, 3>(row, kVel).setIdentity();
    row += 3;
  }
  if (m != Measurement::kVelocity) H.block<3, 3>(row, kPos).setIdentity();
  return H;
}

StateMat transition_matrix(const StateMat& A, double dt) { return expm<StateMat>(A * dt); }

LayoutMat transition_matrix(const LayoutMat& A, double dt) { return expm<LayoutMat>(A * dt); }

StateMat process_noise_density(const Mat3& C_n_p, const ProcessNoise& q) {
  StateMat Q = StateMat::Zero();
  // Isotropic white noise stays isotropic under C_n_p, but write it out for clarity.
  Q.block<3, 3>(kAtt, kAtt) = q.gyro_arw * q.gyro_arw * C_n_p * C_n_p.transpose();
  Q.block<3, 3>(kVel, kVel) = q.accel_vrw * q.accel_vrw * C_n_p * C_n_p.transpose();
  Q.block<3, 3>(kGyroBias, kGyroBias) = q.gyro_bias_rw * q.gyro_bias_rw * Mat3::Identity();
  Q.block<3, 3>(kAccelBias, kAccelBias) = q.accel_bias_rw * q.accel_bias_rw * Mat3::Identity();
  return Q;
}

namespace {
template <typename Matrix>
Matrix van_loan(const Matrix& A, const Matrix& Q_c, double dt) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.block(0, 0, n, n) = -A * dt;
  M.block(0, n, n, n) = Q_c * dt;
  M.block(n, n, n, n) = A.transpose() * dt;
  const Eigen::MatrixXd B = expm<Eigen::MatrixXd>(M);
  const Matrix Phi = B.block(n, n, n, n).transpose();
  const Matrix Qd = Phi * B.block(0, n, n, n);
  return 0.5 * (Qd + Qd.transpose());
}
}  // namespace

StateMat discrete_process_noise(const StateMat& A, const StateMat& Q_c, double dt) { return van_loan(A, Q_c, dt); }

LayoutMat discrete_process_noise(const LayoutMat& A, const LayoutMat& Q_c, double dt) {
  return van_loan(A, Q_c, dt);
}

}  // namespace rinskit::filter
