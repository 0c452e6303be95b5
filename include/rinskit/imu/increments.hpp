#pragma once
/// @file
/// Exact integrals of the truth motion over a sampling interval: Δθ = ∫ω_ip^p dt,
/// Δv = ∫f_ip^p dt, and what the error model's nonlinearity and size effect need.
/// Each interval is split at the profile's breakpoints (start and end of each ramp, cruise and
/// dwell), where the motion is not smooth; on each smooth piece the integrals are exact to
/// round-off:
///  - dwell on a static base: ω and f are constant (closed form);
///  - cruise on a static base: C_p^n(t) = R(a, θ(t))ᵀ·C_p^n(t_s) with θ linear in t, so every
///    integrand is α + β cos θ + γ sin θ (or the same in 2θ), integrated in closed form;
///  - ramps on a static base: the same with θ quadratic, by Gauss–Legendre quadrature on the
///    scalar moments ∫cos θ, ∫sin θ (error ~ (ω·dt)^(2n) relative, below 1e-20 at 100 Hz);
///  - a swaying base, or any piece when lever arms act: Gauss–Legendre on the full state;
///  - a moving base (a trajectory): the same, each piece also split at the trajectory's knots.
/// IntegratorOptions::closed_form = false uses Gauss–Legendre on the full state everywhere:
/// the reference the fast paths are tested and benchmarked against. docs/simulation.md.
#include <array>
#include <string>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/scenario.hpp"

namespace rinskit::imu {

inline constexpr int kMaxGaussPoints = 12;

/// Gauss–Legendre nodes x and weights w on [−1, 1]; exact for polynomials of degree ≤ 2n−1.
struct GaussLegendre {
  int n = 0;
  std::array<double, kMaxGaussPoints> x{};
  std::array<double, kMaxGaussPoints> w{};
};
/// The n-point rule, 1 ≤ n ≤ kMaxGaussPoints (computed by Newton iteration in long double).
/// @throws std::invalid_argument outside that range.
const GaussLegendre& gauss_legendre(int n);

/// How the integrals are computed.
struct IntegratorOptions {
  int quadrature_points = 4;  ///< Gauss–Legendre nodes per smooth piece, 1..kMaxGaussPoints
  bool closed_form = true;    ///< false: Gauss–Legendre on the full state everywhere (reference)
  /// Returns false and the reason in *why if invalid.
  bool is_valid(std::string* why) const;
};

/// Integrates a scenario over consecutive intervals. Holds a cursor (the current period and
/// step), so intervals taken in increasing time cost O(1); any order is allowed.
class IncrementIntegrator {
 public:
  /// lever_arm: column k is accelerometer k's position r_k from the rotation centre in p [m]
  /// (zero for no size effect).
  /// @throws std::invalid_argument if the options are invalid.
  IncrementIntegrator(const RinsScenario& scenario, const Mat3& lever_arm, const IntegratorOptions& options = {});

  /// Latest time the integrator accepts [s] (about 3 million years; keeps period counts exact).
  static constexpr double kMaxTime = 1e14;
  /// The exact integrals over [t0, t1], −kMaxTime ≤ t0 ≤ t1 ≤ kMaxTime [s]. Before the scheme's
  /// start_after (and for t < 0, e.g. an accelerometer sampled earlier than the gyros) the
  /// turntable rests. @throws std::invalid_argument for bounds outside that (or NaN).
  IntervalIntegrals integrate(double t0, double t1);
  /// Gimbal angles at the end of the last interval [rad], accumulated (as the truth gives them).
  double inner() const { return inner_; }
  double outer() const { return outer_; }

  const RinsScenario& scenario() const { return scenario_; }

 private:
  struct StepCache {
    double b0 = 0, b1 = 0, b2 = 0, b3 = 0, b4 = 0;  // period-relative: ramp, cruise, ramp, dwell, end
    rotation::TrapezoidProfile profile;
    double sign = 1, half_acc = 0, cruise0 = 0, t_rot = 0, abs_angle = 0;  // profile constants
    bool inner_gimbal = true;
    double inner_start = 0, outer_start = 0;
    Vec3 a = Vec3::UnitX();  // rotation axis in p, fixed during the step
    Mat3 C_b_p_start = Mat3::Identity();
    // Static base: ω_ie in p and f in p as α + β cos θ + γ sin θ (θ from the step start).
    Vec3 wa = Vec3::Zero(), wb = Vec3::Zero(), wc = Vec3::Zero();
    Vec3 fa = Vec3::Zero(), fb = Vec3::Zero(), fc = Vec3::Zero();
    // Static base, dwell: constant rate, force, squared force and size effect.
    Vec3 w_dwell = Vec3::Zero(), f_dwell = Vec3::Zero(), f2_dwell = Vec3::Zero();
    Mat3 lever_dwell = Mat3::Zero();
  };
  enum class Piece { kRampUp, kCruise, kRampDown, kDwell };

  static double theta(const StepCache& s, Piece kind, double tau);
  static double theta(const StepCache& s, double tau);
  void prepare_period(long period);
  void fill_static_cache(StepCache* c, double delta = 0.0) const;
  void locate(double t);
  // The running scheme over [t0, t1] (times from the end of the static start).
  void integrate_running(double t0, double t1, IntervalIntegrals* acc, bool first);
  // Integrals over one smooth piece: stored into *acc if first, else added to it. The base's
  // time at step-local time τ is base_t0 + τ.
  void piece(const StepCache& s, Piece kind, double pa, double pb, double base_t0, IntervalIntegrals* acc,
             bool first) const;
  // These two store their result into *out (dv_lever left untouched by piece_moments).
  void piece_quadrature(const StepCache& s, double pa, double pb, double base_t0, IntervalIntegrals* out) const;
  // A moving base (a trajectory): Gauss–Legendre on the full state, split at its knots.
  void piece_moving(const StepCache& s, double pa, double pb, double base_t0, IntervalIntegrals* out) const;
  void piece_moments(const StepCache& s, Piece kind, double pa, double pb, IntervalIntegrals* out) const;

  RinsScenario scenario_;
  Mat3 lever_arm_;
  IntegratorOptions options_;
  const GaussLegendre* gl_;
  bool lever_ = false;
  bool static_base_ = true;
  bool rotating_ = false;  // the scheme has steps and a period > 0
  bool closes_ = true;     // net gimbal angles are zero: the caches repeat every period
  double period_ = 0.0;
  Mat3 C_n_b0_ = Mat3::Identity();
  std::vector<StepCache> steps_;
  StepCache rest_;          // the static start: at rest at zero gimbal angles, from t = 0
  double start_after_ = 0.0;
  long cache_period_ = -1;
  long cur_period_ = 0;
  int cur_step_ = 0;
  double T0_ = 0.0;  // start of the current period [s]
  double inner_ = 0.0, outer_ = 0.0;
};

}  // namespace rinskit::imu
