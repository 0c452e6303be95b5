#pragma once
/// @file
/// Coarse alignment on the move by GNSS velocity matching (the optimisation-based alignment of
/// Wu & Pan 2013): with n(0) and p(0) the navigation and IMU frames at the first fix frozen in
/// inertial space,
///   β(t) = C_n0_n(t)·v(t) + ∫₀ᵗ C_n0_n·(ω_ie×v − g^n) dτ = C_n0_p0·α(t) + v(0),
///   α(t) = ∫₀ᵗ C_p0_p·f^p dτ,
/// since d/dt(C_n0_n·v) = C_n0_p·f − C_n0_n·(ω_ie×v − g^n). v(0) is not taken from the first fix
/// (its noise would bias every pair alike, ~0.05 m/s over the ~10 m/s of a manoeuvre: 0.3° of
/// heading) but eliminated by centring the pairs on their means. α comes from the IMU alone (gyros
/// for C_p0_p, accelerometers for f), β from the fixes alone (C_n0_n integrates ω_in^n of the
/// fixes' positions and velocities; the integral by the trapezoid rule between fixes). The
/// attitude C_n0_p0 is the rotation that best maps the centred α(t_k) onto the centred β(t_k)
/// (Wahba's problem, solved by SVD); the IMU's attitude now is C_n0_n(t)ᵀ·C_n0_p0·C_p0_p(t). Gravity alone gives
/// the tilt; the heading needs the vehicle to accelerate or turn (or the Earth to turn the
/// gravity vector over a long window). docs/aiding.md.
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::aid {

class InMotionAligner {
 public:
  /// @param dt sampling interval [s]. @throws std::invalid_argument unless dt > 0 and finite.
  explicit InMotionAligner(double dt);
  /// One IMU sample (increments, frame p) in order; samples before the first fix are ignored.
  void push(const Vec3& dtheta, const Vec3& dv);
  /// A fix's velocity (ENU [m/s]) and position at the end of the last sample pushed. The first
  /// fix starts the alignment (n(0), p(0)); each fix adds a pair (α, β).
  /// @throws std::invalid_argument for a non-finite fix or a position at a pole.
  void add_fix(const Vec3& v_n, const earth::Geodetic& position);
  /// Pairs (α, β) accumulated so far.
  int pairs() const { return pairs_; }
  /// The attitude of p in n at the last sample pushed. @throws std::logic_error before 3 pairs.
  Mat3 C_n_p() const;
  /// Singular values of the attitude profile matrix B = Σ β_c·α_cᵀ (centred), largest first: the second
  /// against the first says how well the heading is determined (0: the vectors are parallel).
  Vec3 singular_values() const;
  /// RMS of |β_k − C·α_k| over the pairs [m/s]: how well the best rotation fits.
  double residual() const;
  /// 1σ of the attitude error about the E, N, U axes of n(0) [rad], from the fit: the misfit
  /// per component, residual()/√3, through the information Σ(|β|²·I − β·βᵀ) of the pairs
  /// (a rotation about an axis is seen only by the vectors' components across it). Infinite
  /// about an axis the pairs do not determine.
  Vec3 sigma() const;

 private:
  double dt_;
  bool started_ = false;
  int pairs_ = 0;
  Quat q_p0_p_ = Quat::Identity();  // IMU now relative to p(0), by the gyros
  Vec3 alpha_ = Vec3::Zero();
  Quat q_n0_n_ = Quat::Identity();  // n now relative to n(0)
  Vec3 integral_ = Vec3::Zero();    // ∫ C_n0_n·(ω_ie×v − g) dτ
  Vec3 last_term_ = Vec3::Zero();   // the integrand at the last fix
  Vec3 last_w_in_ = Vec3::Zero();
  double samples_since_fix_ = 0.0;
  // Sums over the pairs, for the centred products.
  Mat3 sum_ba_ = Mat3::Zero(), sum_bbt_ = Mat3::Zero();
  Vec3 sum_b_ = Vec3::Zero(), sum_a_ = Vec3::Zero();
  double sum_aa_ = 0.0;
  Mat3 B() const;  // Σ β_c·α_cᵀ
  Mat3 F() const;  // Σ(|β_c|²·I − β_c·β_cᵀ)
};

}  // namespace rinskit::aid
