#pragma once
/// @file
/// Modulation analysis of a rotation scheme (Fan et al. 2021, sections 2-3.1), in closed form.
///
/// Setting (section 3.1): a static, level base with heading North, so n = b and
/// C_n_p(t) = C_b_p(t); Earth rate ignored, so ω_ip^p = ω_np^p = ω_bp^p.
/// E = ΔS_g + ΔM_g (eq. 4) is written as the 9-vector e = (E11, E12, E13, E21, ..., E33),
/// row-major. Every Δφ here has the paper's sign, Δφ = ∫ C_n_p·E·ω_np^p dt (eq. 5), without the
/// minus of φ̇ = −C_n_p·δω_ip^p (math/conventions.hpp); with it, δv̇_E = +g·φ_N and
/// δv̇_N = −g·φ_E (eq. 10). docs/modulation.md derives every formula used here.
#include <optional>
#include <string>
#include <vector>

#include "rinskit/math/types.hpp"
#include "rinskit/rotation/profile.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::rotation {
class TurntableMotion;
}

namespace rinskit::analysis {

/// Position of E_ij (0-based i, j) in the row-major 9-vector of E.
constexpr int e_index(int i, int j) { return 3 * i + j; }
/// "E11" ... "E33" for index 0..8.
std::string e_name(int index);
/// E as its row-major 9-vector.
Vec9 e_vector(const Mat3& E);

/// ∫_0^α R(u, θ) dθ = sin α·I + (α − sin α)·u·uᵀ + (1 − cos α)·[u×], for a unit axis u.
Mat3 rotation_angle_integral(const Vec3& u, double alpha);

/// The 3×9 map from e to Δφ = ∫ C_n_p E ω_np^p dt for a rotation by the signed angle α about
/// the p-fixed unit axis u_p starting at attitude C_n_p0: Δφ = C_n_p0·J(u, α)·E·u with
/// J = rotation_angle_integral. Exact, and independent of the rate profile (eq. 6).
Mat3x9 delta_phi_map(const Mat3& C_n_p0, const Vec3& u_p, double alpha);

/// Time moments of a rotation angle θ(τ) that follows a trapezoidal profile, over τ ∈ [0, tau]:
/// ∫dτ, ∫θ dτ, ∫cos θ dτ, ∫sin θ dτ. θ has the sign of the profile's angle. 12-point
/// Gauss-Legendre on pieces of at most 0.25 rad of θ within each phase (ramp, cruise, ramp),
/// where θ is a polynomial: exact to rounding.
struct ProfileMoments {
  double time = 0.0;       ///< [s]
  double theta = 0.0;      ///< [rad·s]
  double cos_theta = 0.0;  ///< [s]
  double sin_theta = 0.0;  ///< [s]
};
/// Moments over the first `tau` seconds of the rotation (clamped to its duration).
ProfileMoments profile_moments(const rotation::TrapezoidProfile& p, double tau);
/// Moments over the whole rotation.
ProfileMoments profile_moments(const rotation::TrapezoidProfile& p);

/// ∫ R(u, θ(τ)) dτ from its moments: t·uuᵀ + (I − uuᵀ)·∫cos θ + [u×]·∫sin θ.
Mat3 rotation_time_integral(const Vec3& u, const ProfileMoments& m);
/// ∫ J(u, θ(τ)) dτ from its moments: ∫sin θ·I + (∫θ − ∫sin θ)·uuᵀ + (t − ∫cos θ)·[u×].
Mat3 rotation_angle_integral_time_integral(const Vec3& u, const ProfileMoments& m);

/// One sequence (step) of a scheme, analysed. Times are from the start of the period.
struct SequenceAnalysis {
  int index = 0;                        ///< 1-based sequence number
  Vec3 axis_p = Vec3::Zero();           ///< signed rotation axis in p (angle is about it)
  Vec3 axis_n = Vec3::Zero();           ///< the same axis in n
  double angle = 0.0;                   ///< signed angle [rad]
  double rate = 0.0;                    ///< cruise rate [rad/s]
  double acceleration = 0.0;            ///< [rad/s²]
  double t_start = 0.0, t_dwell = 0.0, t_end = 0.0;  ///< [s]
  Mat3 C_n_p_start = Mat3::Identity();  ///< attitude when the rotation starts
  Mat3 C_n_p_end = Mat3::Identity();    ///< attitude during the dwell that follows
  Mat3x9 delta_phi = Mat3x9::Zero();    ///< Δφ of the rotation, per element of e [rad]
  Mat3 drift_rotation = Mat3::Zero();   ///< ∫ C_n_p dt over the rotation [s]
  Mat3 drift_dwell = Mat3::Zero();      ///< ∫ C_n_p dt over the dwell = dwell·C_n_p_end [s]
  /// ∫ (φ(t) − φ(t_start)) dt over the rotation, per element of e [rad·s]: what the
  /// finite-rate sawtooth adds.
  Mat3x9 phi_time_rotation = Mat3x9::Zero();
};

/// The analysis of one period of a scheme.
/// @throws rotation::SchemeError if the scheme cannot run (see TurntableMotion).
std::vector<SequenceAnalysis> analyze_sequences(const rotation::TurntableMotion& motion);

/// Δφ map of ∫_{t0}^{t1} C_n_p E ω dt over part of a period, 0 ≤ t0 ≤ t1 ≤ T; rotations cut
/// by t0 or t1 are split exactly (closed form at the partial angle).
Mat3x9 delta_phi_between(const rotation::TurntableMotion& motion, double t0, double t1);

/// Options of the modulation report.
struct ModulationOptions {
  /// T_S, the unit dwell of the sawtooth table [s]; default: the scheme's shortest positive
  /// dwell (1 s if it has none).
  std::optional<double> ts;
  /// Add what accumulates while the IMU rotates (default: rotations instantaneous, as Table 3).
  bool finite_rate = false;
  /// Relative tolerance for "is zero" in the principle checks (coefficients of order 1..π).
  double tolerance = 1e-9;
};

/// One of the six design principles of section 2.2, checked.
struct PrincipleCheck {
  std::string id;        ///< "2.2.1" ... "2.2.6"
  std::string title;     ///< the principle's name in the paper
  bool holds = false;
  std::string evidence;  ///< what the check found, in words
};

/// Everything `rinskit scheme analyze` reports.
struct ModulationReport {
  std::string scheme_name;
  double period = 0.0;                       ///< T [s]
  bool closes = true;                        ///< the IMU ends the period where it started
  std::vector<SequenceAnalysis> sequences;
  Mat3x9 delta_phi_half_period = Mat3x9::Zero();         ///< ∫_0^{T/2} [rad per unit of e]
  Mat3x9 delta_phi_second_half_period = Mat3x9::Zero();  ///< ∫_{T/2}^{T}
  Mat3x9 delta_phi_period = Mat3x9::Zero();              ///< ∫_0^{T} (eq. 9)
  Mat3 drift_integral = Mat3::Zero();           ///< ∫_0^T C_n_p dt [s] (principle 2.2.1)
  Mat3 drift_integral_dwell = Mat3::Zero();     ///< its dwell part [s]
  Mat3 drift_integral_rotation = Mat3::Zero();  ///< its rotation part [s]
  double ts = 0.0;                              ///< T_S used [s]
  bool finite_rate = false;
  /// Eastward/northward velocity error after each sequence's dwell, per element of e, in
  /// units of g·T_S (Table 3, eq. 10-11). Item k belongs to sequence k+1.
  std::vector<Vec9> sawtooth_east, sawtooth_north;
  /// The number of sequences the mean divides by: Σ dwell_k / T_S (a dwell of k·T_S counts
  /// as k sequences, as Table 3 counts a 180° row as two).
  double sawtooth_sequences = 0.0;
  Vec9 sawtooth_east_mean = Vec9::Zero();   ///< final value / sawtooth_sequences [g·T_S]
  Vec9 sawtooth_north_mean = Vec9::Zero();
  std::vector<PrincipleCheck> principles;   ///< 2.2.1 ... 2.2.6, in order
};

/// Velocity errors after each dwell in units of g·T_S (rows: one per sequence).
/// δv_E(k) = Σ_{j≤k} [φ_N after rotation j]·dwell_j/T_S (+ the rotation part if finite_rate);
/// δv_N likewise with −φ_E.
void sawtooth(const std::vector<SequenceAnalysis>& seq, double ts, bool finite_rate,
              std::vector<Vec9>* east, std::vector<Vec9>* north);

/// Check the six design principles of section 2.2 (criteria in docs/modulation.md).
std::vector<PrincipleCheck> check_principles(const rotation::TurntableMotion& motion,
                                             const std::vector<SequenceAnalysis>& seq,
                                             double tolerance = 1e-9);

/// The whole report for a scheme.
/// @throws rotation::SchemeError if the scheme cannot run; std::invalid_argument if options.ts ≤ 0.
ModulationReport analyze_modulation(const rotation::Scheme& scheme, const ModulationOptions& options = {});

/// Platform misalignment over a run (Fig. 3): φ(t) = ∫_0^t C_n_p (E·ω_np^p + ε) dτ with the
/// paper's sign, on the exact kinematics of the scheme repeated from t = 0.
struct MisalignmentOptions {
  Mat3 E = Mat3::Zero();        ///< gyro scale-factor + misalignment matrix (ratios)
  Vec3 bias_p = Vec3::Zero();   ///< gyro bias ε in p [rad/s]
  double duration = 3600.0;     ///< [s]
  double interval = 0.1;        ///< output interval [s], > 0
};
struct MisalignmentSample {
  double t = 0.0;               ///< [s]
  Vec3 phi_n = Vec3::Zero();    ///< φ in n (E, N, U) [rad], paper's sign
};
/// φ at the times 0, interval, 2·interval, ... ≤ duration. Closed form within each step
/// (the E part exactly, the ε part by the profile moments), summed step by step.
/// @throws std::invalid_argument if interval ≤ 0 or duration < 0 or either is not finite.
std::vector<MisalignmentSample> misalignment_series(const rotation::TurntableMotion& motion,
                                                    const MisalignmentOptions& options);

}  // namespace rinskit::analysis
