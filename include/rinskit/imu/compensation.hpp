#pragma once
/// @file
/// Compensation: removing a calibration's deterministic errors from raw IMU increments, the
/// inverse of the deterministic part of imu::ImuErrorProcess (imu/error_model.hpp). A
/// calibration states the sensor's errors in the error model's sign (measured − true);
/// compensation removes them. Per sample of length h, with ω = Δθ/h:
///   Δθ = (I + E_g)⁻¹·(Δθ̃ − ε·h)
///   y  = Δṽ − ∇·h − K2 ⊙ f̂²·h − ℓ,  ℓ_k = (I + K_a).row(k)·(W·r_k)·h,  W = [α×] + [ω×]²
///   Δv = u − τω×u + ½τ²(ω×(ω×u) + α×u),  u = (I + K_a)⁻¹·y   (f(t − τ) undone to second order)
/// where f̂, the sensed specific force, solves Δṽ/h − ∇ = (I + K_a)·f̂ + K2 ⊙ f̂² (one fixed-point
/// step from (I + K_a)⁻¹(Δṽ/h − ∇)), and α·h = ω(t_k) − ω(t_{k−1}) with the rates at the sample's
/// ends extrapolated causally, ω(t_k) ≈ (3ω̄_k − ω̄_{k−1})/2 (exact for constant α; the sum over a
/// turn telescopes, so the size effect of a whole turn is removed exactly, and the error at a
/// profile breakpoint is undone within two samples instead of at the next breakpoint). From increments alone the variance of
/// ω and f within a sample cannot be known: (α·h)²/12·r in ramps and K2·(ω·g·h)²/12 while
/// turning remain, about 1e-9 m/s per second of turning at 100 Hz. docs/calibration.md.
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::imu {

/// Removes the enabled deterministic terms of a calibration from a stream of increments:
/// bias, scale factor, misalignment, accelerometer nonlinearity, lever arms, time offset.
/// Asymmetry, quantization and the random terms are not compensated. Holds the previous
/// sample's rate (for α), so feed samples in order; reset() before a new record.
class Compensator {
 public:
  /// @param cal the sensor's errors; @param dt sampling interval [s]
  /// @throws std::invalid_argument if dt is not positive and finite, cal is invalid, or
  ///         I + E_g or I + K_a is singular
  Compensator(const ImuErrorModel& cal, double dt);

  /// Compensate one sample in place (increments over one dt, frame p).
  void apply(Vec3* dtheta, Vec3* dv);
  void apply(ImuSample* s) { apply(&s->dtheta, &s->dv); }
  /// Forget the previous samples: the next one gets α = 0.
  void reset() { have_prev_ = false; }

  /// Compensated rate ω = Δθ/dt [rad/s] and angular acceleration α [rad/s²] of the last sample.
  const Vec3& rate() const { return w_; }
  /// α over the last sample from the rates at its ends, each extrapolated from the two mean rates
  /// before it: ω(t_k) ≈ (3ω̄_k − ω̄_{k−1})/2. Exact for a constant α, and its sum over a turn
  /// telescopes to the change of rate, with the error of a breakpoint undone within two samples.
  /// Formed when asked (most compensations do not need it); 0 after the first sample.
  Vec3 angular_acceleration() const { return (1.5 * w_ - 2.0 * w_prev_ + 0.5 * w_prev2_) * inv_dt_; }
  /// Sensed specific force f̂ of the last sample [m/s²] (before lever arm and nonlinearity).
  const Vec3& sensed_force() const { return f_; }
  double dt() const { return dt_; }

 private:
  double dt_, inv_dt_;
  Mat3 E_inv_ = Mat3::Identity(), K_ = Mat3::Identity(), K_inv_ = Mat3::Identity();
  Vec3 eps_ = Vec3::Zero(), nabla_ = Vec3::Zero(), k2_ = Vec3::Zero();
  Mat3 lever_ = Mat3::Zero();
  double tau_ = 0.0;
  bool nonlin_ = false, lever_on_ = false;
  bool have_prev_ = false;
  Vec3 w_ = Vec3::Zero(), w_prev_ = Vec3::Zero(), w_prev2_ = Vec3::Zero(), f_ = Vec3::Zero();
};

}  // namespace rinskit::imu
