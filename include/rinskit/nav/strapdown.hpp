#pragma once
/// @file
/// Strapdown inertial navigation in the ENU frame, computed in the IMU frame p, fed one IMU
/// sample at a time (streaming, no storage). docs/navigation.md derives every term.
///
/// One update spans N = samples_per_update samples (T = N·dt):
///  - attitude: q_n_p ← q(−ζ) ⊗ q_n_p ⊗ q(φ), φ = ΣΔθ + coning, ζ = ω_in^n·T at mid-interval;
///  - velocity: v ← v + C_n_p·u − ζ×(C_n_p·m) + ⅙ζ×(ζ×C_n_p·u) + (g − (2ω_ie+ω_en)×v)·T, with
///    u = Δv + ½Δθ×Δv + ⅙Δθ×(Δθ×Δv) + sculling (rotation and sculling compensation; for N = 1
///    less the fourth-order (1/24)·|Δθ|²·Δθ×Δv) and m the
///    first moment of the specific force (the n-frame rotation's effect on velocity);
///  - position: latitude, longitude, height by the trapezoid rule on the velocity;
///  - vertical channel: held at a reference height, damped by a second-order loop, or free.
#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "rinskit/imu/sample.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/nav/nav_state.hpp"

namespace rinskit::nav {

/// How the (unstable) vertical channel is treated.
enum class VerticalChannel {
  kHold,    ///< height held at the reference height, vertical velocity held at 0
  kDamped,  ///< second-order damping loop towards the reference height
  kFree,    ///< pure inertial (diverges with a time constant of about 10 min)
};

/// Options of the strapdown integration. Defaults suit a navigation-grade IMU at 100-200 Hz.
struct StrapdownOptions {
  /// Samples per attitude/velocity update, 1 to 4. With 1, the previous sample is used for the
  /// coning and sculling terms (one-plus-previous algorithm).
  int samples_per_update = 2;
  VerticalChannel vertical = VerticalChannel::kHold;
  /// Reference height [m] for kHold and kDamped; NaN means the initial height.
  double reference_height = std::numeric_limits<double>::quiet_NaN();
  /// Damping loop: natural period [s] and damping ratio of δḧ + k1·δḣ + (k2 − 2γ/R)·δh = 0 with
  /// k1 = 2ζω0 and k2 = ω0² + 2γ/R, ω0 = 2π/period (docs/navigation.md).
  double vertical_period = 600.0;
  double vertical_damping = 0.70710678118654752;
  /// Earth-dependent terms (gravity, Earth rate, radii, tan L, sec L) are recomputed only when
  /// the mid-interval latitude moved more than this [rad] from where they were computed, or the
  /// height more than earth_refresh_height [m]. 1e-7 rad (0.6 m) bounds the stale Earth rate by
  /// Ω·1e-7 ≈ 1.5e-6 °/h and gravity by 5e-9 m/s²; 0.1 m bounds gravity by 3e-7 m/s² (vertical).
  double earth_refresh_angle = 1e-7;
  double earth_refresh_height = 0.1;
  /// Added to WGS-84 normal gravity everywhere [m/s²]: a surveyed local gravity g_site is
  /// gravity_offset = g_site − γ(site). 0 = normal gravity.
  double gravity_offset = 0.0;
  /// True if valid; otherwise false with the reason in *why.
  bool is_valid(std::string* why = nullptr) const;
};

/// Σ Δθ plus the multi-sample coning correction Σ_{i<j} k_ij·Δθ_i×Δθ_j for n = 1..4 samples of
/// one update, with the coefficients exact for a polynomial rate of degree n−1 (Miller; Lee et
/// al. 1990; Jiang & Lin 1992: see src/nav/strapdown.cpp). For n = 1, prev (the previous
/// sample's Δθ, or nullptr) gives the 1/12 one-plus-previous term.
/// @throws std::invalid_argument unless 1 ≤ n ≤ 4.
Vec3 coning_rotation_vector(const Vec3* dtheta, int n, const Vec3* prev = nullptr);

/// Sculling correction with the same coefficients: Σ_{i<j} k_ij·(Δθ_i×Δv_j + Δv_i×Δθ_j).
/// @throws std::invalid_argument unless 1 ≤ n ≤ 4.
Vec3 sculling_correction(const Vec3* dtheta, const Vec3* dv, int n, const Vec3* prev_dtheta = nullptr,
                         const Vec3* prev_dv = nullptr);

/// Exact q = exp(rv/2) (math::rv2q) with a Taylor series to the 10th power for |rv| < 0.01 rad,
/// which keeps full precision and avoids sin/cos; w ≥ 0.
Quat rv2q_fast(const Vec3& rv);

/// The strapdown navigator. Feed samples with push(); the state advances every N samples.
class Strapdown {
 public:
  /// @param initial  the state at time t0 (index is taken as the start count)
  /// @param dt       sampling interval [s], > 0
  /// @throws std::invalid_argument if the options are invalid, dt is not positive and finite,
  ///         or the state is not finite, has a zero quaternion or a latitude at a pole.
  Strapdown(const NavState& initial, double dt, const StrapdownOptions& options = {});

  /// Integrate one sample (increments over one dt, frame p). Returns true when this sample
  /// completed an update, i.e. state() is now valid at the end of this sample.
  bool push(const Vec3& dtheta, const Vec3& dv) {
    dtheta_[count_] = dtheta;
    dv_[count_] = dv;
    if (++count_ < n_) return false;
    complete_update();
    return true;
  }
  bool push(const imu::ImuSample& s) { return push(s.dtheta, s.dv); }

  /// The state at the end of the last completed update.
  const NavState& state() const { return state_; }
  /// Replace the state (feedback of an estimator). Pending samples of the current update are
  /// kept; the extrapolation of the mid-interval terms is reset.
  /// @throws std::invalid_argument as the constructor for the state.
  void set_state(const NavState& s);
  /// Samples waiting for the current update to complete (0 right after an update).
  int pending() const { return count_; }

  double dt() const { return dt_; }
  double update_interval() const { return T_; }
  const StrapdownOptions& options() const { return opt_; }
  /// Mean specific force in n over the last update [m/s²] (for error models).
  Vec3 f_n() const { return dv_sf_n_ * inv_T_; }
  /// Earth rate and transport rate in n used by the last update [rad/s].
  const Vec3& w_ie_n() const { return w_ie_n_; }
  const Vec3& w_en_n() const { return w_en_n_; }
  /// Normal gravity magnitude used by the last update [m/s²].
  double gravity() const { return gamma_; }

 private:
  friend class StrapdownBank;  // its lanes start from, and refresh the Earth terms with, Strapdowns
  void complete_update();
  template <int N>
  void update();
  void refresh_earth(double lat, double h);

  StrapdownOptions opt_;
  double dt_ = 0.0;
  double T_ = 0.0;
  double inv_T_ = 0.0;
  int n_ = 2;
  NavState state_;
  double h_ref_ = 0.0;
  double k1_ = 0.0, k2_ = 0.0;

  std::array<Vec3, 4> dtheta_{};
  std::array<Vec3, 4> dv_{};
  int count_ = 0;
  Vec3 prev_dtheta_ = Vec3::Zero();  // last sample of the previous update
  Vec3 prev_dv_ = Vec3::Zero();
  bool have_prev_ = false;

  // Extrapolation of the mid-interval terms from the previous update.
  Vec3 last_dv_n_ = Vec3::Zero();
  double last_dlat_ = 0.0, last_dh_ = 0.0;
  // Compensation terms of the position sums (Kahan).
  double lat_c_lo_ = 0.0, lon_c_lo_ = 0.0, h_c_lo_ = 0.0;

  // Earth-dependent terms at (lat_c_, h_c_).
  double lat_c_ = 1e300, h_c_ = 1e300;
  double tan_lat_ = 0.0, sec_lat_ = 1.0;
  double inv_rm_ = 0.0, inv_rn_ = 0.0;
  double gamma_ = 0.0;
  Vec3 w_ie_n_ = Vec3::Zero();
  Vec3 w_en_n_ = Vec3::Zero();
  Vec3 w_ie2_n_ = Vec3::Zero();  // 2·w_ie_n_ (Coriolis)
  Vec3 dv_sf_n_ = Vec3::Zero();  // specific-force velocity increment of the last update, n
};

}  // namespace rinskit::nav
