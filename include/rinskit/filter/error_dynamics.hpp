#pragma once
/// @file
/// The continuous-time 30-state error model of Fan 2021 eq. (12)-(13): Ẋ = A·X + W, built from
/// the phi-angle error equations (eq. 1) and the sensor error model (eq. 2), in the state
/// order of filter/state_layout.hpp. One implementation, shared by the observability analysis
/// and the calibration filter. The derivation is in docs/observability.md.
///
/// Conventions (math/conventions.hpp): n = ENU; C_n'_p = (I − [φ×])·C_n_p;
/// φ̇ = −ω_in×φ + δω_in − C_n_p·δω_ip^p;
/// δv̇ = f^n×φ + C_n_p·δf^p − (2ω_ie + ω_en)×δv − (2δω_ie + δω_en)×v + δg;
/// δL̇ = δv_N/(R_M+h) − v_N·δh/(R_M+h)², δλ̇ = δv_E·secL/(R_N+h) + v_E·secL·tanL·δL/(R_N+h)
///      − v_E·secL·δh/(R_N+h)², δḣ = δv_U. Errors are computed minus true. The model neglects
/// ∂R_M/∂L and ∂R_N/∂L (relative order e² ≈ 0.007 of terms that are already of order v/R²).
#include <Eigen/Core>

#include "rinskit/filter/state_layout.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::filter {

/// The true motion at the instant where the model is linearised.
struct LinearizationPoint {
  Mat3 C_n_p = Mat3::Identity();  ///< IMU attitude
  Vec3 w_ip_p = Vec3::Zero();     ///< gyro input ω_ip^p [rad/s]
  Vec3 f_ip_p = Vec3::Zero();     ///< accelerometer input f^p [m/s²]
  double lat = 0.0;               ///< latitude L [rad]
  double h = 0.0;                 ///< height [m]
  Vec3 v_n = Vec3::Zero();        ///< ground velocity in n [m/s]
  double dgU_dlat = 0.0;          ///< ∂g_U/∂L of the Up component of the gravity vector [m/s²/rad]
  double dgU_dh = 0.0;            ///< ∂g_U/∂h [1/s²] (≈ +2g/R: the vertical channel's instability)
  Vec3 dw_ip_p = Vec3::Zero();    ///< α = dω_ip^p/dt [rad/s²] (only the lever-arm states use it)
};

/// ∂γ/∂L [m/s²/rad] and ∂γ/∂h [1/s²] of WGS-84 normal gravity γ (earth::normal_gravity).
struct GravityGradient {
  double d_lat = 0.0;
  double d_h = 0.0;
};
GravityGradient normal_gravity_gradient(double lat, double h);

/// An IMU at rest on a level base at (lat, h) with attitude C_n_p: ω_ip^p = C_p_n·ω_ie^n,
/// f^p = C_p_n·(0, 0, gravity), v = 0, and the normal-gravity gradient of the site.
/// @param gravity magnitude of gravity at the site [m/s²] (e.g. earth::normal_gravity(lat, h)).
LinearizationPoint static_point(const Mat3& C_n_p, double lat, double h, double gravity);

/// The system matrix A (30×30) of eq. (12) at point p, with all the terms of eq. (1).
StateMat system_matrix(const LinearizationPoint& p);

/// A square matrix of a run-time layout (at most kMaxStates, no heap allocation).
using LayoutMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates, kMaxStates>;
using LayoutVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;

/// The same model in any layout (filter/state_layout.hpp): A is the 30-state matrix restricted
/// to the layout's states, plus the option columns, all in the δv rows (δf^p enters as C_n_p·δf^p):
///  - nonlinearity K2_k (δf_k = K2_k·f_k²): C_n_p.col(k)·f_k²;
///  - lever arm of accelerometer k (δf_k = e_k·(α×r_k + ω×(ω×r_k)) = (W·r_k)_k with
///    W = [α×] + [ω×]², ω = ω_ip^p, α its derivative): ∂/∂r_k(j) = C_n_p.col(k)·W(k, j);
///  - time offset τ (f̃(t) = f^p(t − τ) ≈ f + τ·ω_np×f while f^n is constant, as on a static
///    base; ω_np^p = ω − C_p_n·ω_in^n): C_n_p·(ω×f) − ω_in^n×f^n.
/// With the accelerometer triad as reference, E_g is full and K_a lower triangular.
LayoutMat system_matrix(const LinearizationPoint& p, const StateLayout& layout);

/// Which navigation errors are measured.
enum class Measurement {
  kVelocity,  ///< δv (3), e.g. zero-velocity updates [m/s]
  kPosition,  ///< δL, δλ [rad], δh [m] (3), e.g. a known position
  kBoth,      ///< δv then δp (6): what reproduces Fan 2021 Table 4
};

/// Number of measurement rows for m (3 or 6).
int measurement_size(Measurement m);

/// Measurement matrix with up to 6 rows and 30 columns, no heap allocation.
using MeasurementMat = Eigen::Matrix<double, Eigen::Dynamic, kNumStates, 0, 6, kNumStates>;
/// H for measurement m: the rows select δv, δp, or δv then δp (z = H·X, SI units as the states).
MeasurementMat measurement_matrix(Measurement m);

/// Φ = exp(A·dt) for a constant A over a segment of length dt [s], by scaling and squaring of
/// the Taylor series (terms up to the 18th power of A·dt/2^s with ‖A·dt/2^s‖₁ ≤ 0.5, so the
/// truncation error is below 1e-20 relative). @throws std::invalid_argument if A·dt is not finite.
StateMat transition_matrix(const StateMat& A, double dt);
/// The same for a matrix of a run-time layout (any size up to kMaxStates).
LayoutMat transition_matrix(const LayoutMat& A, double dt);

/// White noise driving the error model (W of eq. 12), as spectral densities.
struct ProcessNoise {
  double gyro_arw = 0.0;       ///< gyro angle random walk [rad/√s], enters φ̇ as −C_n_p·w_g
  double accel_vrw = 0.0;      ///< accelerometer velocity random walk [(m/s)/√s], enters δv̇ as C_n_p·w_a
  double gyro_bias_rw = 0.0;   ///< random walk of ε [(rad/s)/√s]
  double accel_bias_rw = 0.0;  ///< random walk of ∇ [(m/s²)/√s]
};

/// Spectral density matrix Q_c of W for attitude C_n_p (so E[W(t)W(τ)ᵀ] = Q_c·δ(t − τ)).
StateMat process_noise_density(const Mat3& C_n_p, const ProcessNoise& q);

/// Discrete process noise Q_d = ∫₀^dt Φ(s)·Q_c·Φ(s)ᵀ ds over a segment with constant A, by Van
/// Loan's method (exponential of the 60×60 block matrix [[−A, Q_c], [0, Aᵀ]]·dt).
/// @throws std::invalid_argument if a matrix or dt is not finite.
StateMat discrete_process_noise(const StateMat& A, const StateMat& Q_c, double dt);
/// The same for matrices of a run-time layout.
LayoutMat discrete_process_noise(const LayoutMat& A, const LayoutMat& Q_c, double dt);

}  // namespace rinskit::filter
