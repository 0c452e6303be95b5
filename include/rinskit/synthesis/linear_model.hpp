#pragma once
/// @file
/// Fast linear error propagation on the 30-state model of filter/error_dynamics (the same A,
/// not a second model) for an IMU on a turntable on a static base, level and heading North
/// (n = b), as in analysis/observability.
///
/// The sensor states are constant (their rows of A are zero) and the navigation block F of A
/// (9×9: φ, δv, δp) does not depend on the IMU's attitude or rate on a static base, so over any
/// piece of motion of length τ
///   X(t0 + τ) = [[exp(F·τ), Γ], [0, I]]·X(t0),   Γ = ∫₀^τ exp(F·(τ − s))·G(s) ds,
/// with G(s) the 9×21 sensor block of A, which turns with the IMU. Over a dwell A is constant and
/// both blocks come exactly from filter::transition_matrix; over a rotation Γ is integrated by
/// Gauss–Legendre quadrature on pieces of at most 0.25 rad of turn within each phase of the rate
/// profile, where the integrand is smooth (docs/synthesis.md).
#include <map>
#include <vector>

#include "rinskit/analysis/observability.hpp"
#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/rotation/profile.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::synthesis {

inline constexpr int kNumSensorStates = filter::kNumStates - filter::kNumNavStates;  ///< 21
inline constexpr int kSensor = filter::kNumNavStates;  ///< index of the first sensor state (ε_x)
static_assert(kSensor == filter::kGyroBias);

using NavVec = Vec<filter::kNumNavStates>;                       ///< φ, δv, δp
using NavMat = Mat<filter::kNumNavStates, filter::kNumNavStates>;
using NavSensorMat = Mat<filter::kNumNavStates, kNumSensorStates>;
using SensorVec = Vec<kNumSensorStates>;

/// The 30-state transition over a piece of motion, X(t1) = [[nav, gamma], [0, I]]·X(t0).
struct BlockTransition {
  NavMat nav = NavMat::Identity();            ///< ∂nav(t1)/∂nav(t0) = exp(F·τ)
  NavSensorMat gamma = NavSensorMat::Zero();  ///< ∂nav(t1)/∂sensor
  /// This piece followed by `next`.
  BlockTransition then(const BlockTransition& next) const;
  /// The full 30×30 transition matrix.
  filter::StateMat full() const;
};

/// Options of the propagation.
struct LinearModelOptions {
  /// Hold the vertical channel, δv_U = δh = 0 (their rows of A zeroed), as rinskit's navigator
  /// does by default (nav::VerticalChannel::kHold). False: the free channel of the observability
  /// and covariance analyses.
  bool hold_vertical = false;
  double max_piece_angle = 0.25;  ///< largest turn on one quadrature piece [rad], > 0
  int gauss_points = 6;           ///< Gauss–Legendre nodes per piece, 1..12
};

/// filter::system_matrix(p), with the rows of δv_U and δh zeroed if hold_vertical.
filter::StateMat model_matrix(const filter::LinearizationPoint& p, bool hold_vertical);

/// exp(F·x) for the navigation block F of A, which is the same at every attitude and rate on a
/// static base (filter::transition_matrix of A, top-left block), kept for every x asked.
/// Not thread-safe: one per thread or per precomputation.
class NavExponential {
 public:
  NavExponential(const analysis::SiteOptions& site, bool hold_vertical);
  const NavMat& operator()(double x);

 private:
  filter::StateMat A_;
  std::map<double, NavMat> cache_;
};

/// Exact transition over a dwell of `duration` [s] at attitude C_n_p on the site.
BlockTransition dwell_transition(const Mat3& C_n_p, double duration, const analysis::SiteOptions& site,
                                 bool hold_vertical);

/// Transitions over a rotation with the trapezoidal profile p, written in the rotation's own
/// sense (θ has the sign of the angle), about the p-fixed unit axis u_p from attitude C_n_p0:
/// C_n_p(τ) = C_n_p0·R(u_p, θ(τ)), ω_ip^p = θ̇·u_p + C_p_n·ω_ie^n. One transition from the start
/// to each time in `times` (ascending, within [0, p.duration()]).
/// @throws std::invalid_argument if times are out of order or range, or the options are invalid.
/// `exp_f`, if given, must be for the same site and hold_vertical (it is shared to save work).
std::vector<BlockTransition> rotation_transitions(const Mat3& C_n_p0, const Vec3& u_p, const rotation::TrapezoidProfile& p,
                                                  const std::vector<double>& times, const analysis::SiteOptions& site,
                                                  const LinearModelOptions& opt, NavExponential* exp_f = nullptr);

/// The 30-state error at the start of a run from the true attitude C_n_p0 (rinskit run --init
/// truth) with the deterministic sensor errors of `model` that the 30-state model holds.
/// The model's gyro matrix is lower triangular; a full E_g (Table 6 sets all six misalignments)
/// is split into the lower-triangular L = E_g − S and the skew part S = [σ×] of its upper
/// triangle. S is a rotation of the gyro triad against the IMU frame; the change of variable
/// φ' = φ − C_n_p·σ turns it, exactly, into an accelerometer matrix K_a − S and an initial
/// attitude error φ'(0) = −C_n_p0·σ, with δv and δp unchanged (docs/synthesis.md).
struct InitialErrors {
  filter::StateVec x0 = filter::StateVec::Zero();
  imu::ErrorMask modelled = 0;      ///< active terms the model holds (biases, scale factors, misalignments)
  imu::ErrorMask not_modelled = 0;  ///< active terms it leaves out (random terms, asymmetry, nonlinearity, ...)
};
InitialErrors initial_errors(const imu::ImuErrorModel& model, const Mat3& C_n_p0);

/// Maxima of the navigation errors over a run, from the linear model.
struct NavigationErrors {
  Vec3 max_abs_dv = Vec3::Zero();   ///< max |δv_E|, |δv_N|, |δv_U| [m/s]
  double max_horizontal = 0.0;      ///< max horizontal position error [m]
  double final_horizontal = 0.0;    ///< at the end [m]
  long samples = 0;                 ///< epochs compared
};

/// Horizontal position error [m] of a navigation error vector (δL, δλ) at the site, as
/// nav::position_error_enu measures it.
double horizontal_error(const NavVec& x, const analysis::SiteOptions& site);

/// The maxima of δv and of the horizontal position error over `duration` [s] for the scheme run
/// repeatedly from t = 0 with the initial error x0, by the linear model. Errors are sampled at
/// the start, at the end of every dwell and within dwells every `dwell_sample` seconds at most
/// (at the end of a rotation only if no dwell follows), and at the end of the run. rinskit run
/// compares every second; within a dwell the errors move slowly, and a rotation is short.
/// @throws rotation::SchemeError if the scheme cannot run; std::invalid_argument if it does not
///         return to its start attitude (its periods would differ), or duration ≤ 0.
NavigationErrors propagate_navigation(const rotation::Scheme& scheme, const analysis::SiteOptions& site,
                                      const filter::StateVec& x0, double duration, double dwell_sample = 60.0,
                                      const LinearModelOptions& opt = {.hold_vertical = true});

}  // namespace rinskit::synthesis
