#pragma once
/// @file
/// Observability of the 30-state calibration model along a rotation scheme (Fan 2021 section
/// 3.2): the piece-wise constant system of Goshen-Meskin and Bar-Itzhack (1992), the stripped
/// observability matrix (SOM) and its ranks after each position (Table 4), its singular value
/// spectrum (Table 5, which is a sorted spectrum, not a per-parameter table), and a
/// per-parameter degree of observability from a covariance analysis. docs/observability.md.
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rinskit/filter/error_dynamics.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::analysis {

/// Where and how the scheme is run. The base is static, level, heading North (C_n_b = I).
struct SiteOptions {
  double latitude = 28.2 * units::deg;  ///< [rad]; Changsha, the paper's site (NOTES.md)
  double height = 0.0;                  ///< [m]
  std::optional<double> gravity;        ///< [m/s²]; default WGS-84 normal gravity at the site
  /// The IMU's start attitude C_n_p0; default the scheme's own (C_b_p at zero gimbal angles).
  /// The scheme then drives the same IMU-frame motion from this start:
  /// C_n_p(t) = C_n_p0 · C_b_p0ᵀ · C_b_p(t).
  std::optional<Mat3> C_n_p0;
  int sequences = 0;  ///< run the scheme on (repeating it) to this many sequences; 0 = one period
};

/// One piece of the piece-wise constant system: the IMU attitude and rate held over [t0, t0+dt].
struct Segment {
  Mat3 C_n_p = Mat3::Identity();
  Vec3 w_ip_p = Vec3::Zero();  ///< gyro input [rad/s] (Earth rate + turntable rate)
  double t0 = 0.0;             ///< [s]
  double dt = 0.0;             ///< [s]
  int position = 0;            ///< the dwell this segment is, or the dwell it leads to if rotating
  int sequence = 0;            ///< 0 for the start, k for the dwell after the k-th rotation
  bool rotating = false;
};

/// The timeline of a scheme as segments: position 0 (the start attitude, held for the first
/// step's dwell), then one dwell segment per rotation that has a dwell, and, if
/// `rotation_step` > 0, each rotation sampled every rotation_step seconds (attitude and rate
/// at the middle of each sample, from TurntableMotion::at).
/// @throws std::invalid_argument if the scheme has no dwell after any rotation, or the site
///         is outside ±90° latitude.
std::vector<Segment> scheme_segments(const rotation::Scheme& scheme, const SiteOptions& site,
                                     double rotation_step = 0.0);

/// Gravity used for a site: the override or normal gravity [m/s²].
double site_gravity(const SiteOptions& site);

/// The linearisation point of a segment at a site (static base, f^p = C_p_n·(0, 0, g)).
filter::LinearizationPoint segment_point(const Segment& seg, const SiteOptions& site);

/// Options of the stripped observability matrix analysis.
struct SomOptions {
  filter::Measurement measure = filter::Measurement::kBoth;
  /// Rank rule: σ_k counts if σ_k > rank_rel_tol · σ_1 (σ_1 the largest singular value).
  /// For fan48, cal18, yuan16 the counted values are ≥ 2.7e-10·σ_1 and the others ≤ 4e-16·σ_1
  /// (round-off), so 1e-12 sits in the middle of the window (docs/observability.md).
  double rank_rel_tol = 1e-12;
  /// Include the rotations as segments sampled every rotation_step [s]; 0 = dwells only (paper).
  double rotation_step = 0.0;
};

/// A direction of the state space that the SOM cannot see, named by its dominant states.
struct UnobservableDirection {
  filter::StateVec vector = filter::StateVec::Zero();  ///< unit right singular vector
  double singular_value = 0.0;
  std::vector<std::pair<int, double>> dominant;  ///< (state index, component), |c| ≥ 0.1·max
};

/// Results of the SOM analysis.
struct SomResult {
  std::vector<int> sequence;        ///< for each position, its sequence number (0 = start)
  std::vector<int> rank;            ///< SOM rank after each position (Table 4)
  std::vector<bool> new_attitude;   ///< whether each position is at an attitude not visited before
  std::vector<int> rank_new_attitudes;  ///< ranks at the new-attitude positions only (NOTES.md rule)
  std::vector<filter::StateVec> spectrum;  ///< singular values after each position, largest first
  filter::StateVec singular_values = filter::StateVec::Zero();  ///< after the last position
  double tolerance = 0.0;           ///< absolute rank threshold after the last position
  /// σ_r / σ_{r+1} after the last position at its rank r (∞ at full rank): how clear the rank is.
  double gap = 0.0;
  /// The tolerance window over all positions: the smallest counted σ_r/σ_1 and the largest
  /// uncounted σ_{r+1}/σ_1 (0 if all were full rank). Any rank_rel_tol between them gives the
  /// same ranks.
  double window_low = 1.0;
  double window_high = 0.0;
  std::vector<UnobservableDirection> unobservable;  ///< after the last position
  int rows = 0;                     ///< rows of the final SOM
  /// R of the QR factorisation of the final SOM (RᵀR = SOMᵀ·SOM, so ‖SOM·x‖ = ‖R·x‖).
  filter::StateMat r_factor = filter::StateMat::Zero();
};

/// Stack [H; H·A_j; …; H·A_j^29] of every segment j in order and report the ranks after each
/// position, the spectrum and the unobservable directions. The SOM is unscaled (SI units).
SomResult analyze_som(const std::vector<Segment>& segments, const SiteOptions& site, const SomOptions& opt);

/// Initial σ per state, the magnitudes of Fan 2021 Tables 6-7 with margin (docs/observability.md):
/// φ 1', 1', 10'; δv 0.1 m/s; δL, δλ, δh 1 m; ε 0.05°/h; ∇ 200 µg; scale factors 100 ppm;
/// misalignments 60".
filter::StateVec default_initial_sigma(double latitude);
/// Table 6 noise (imu/default_noise.hpp): ARW 0.002°/√h, VRW 5 µg/√Hz, no bias random walk.
filter::ProcessNoise default_process_noise();

/// Options of the covariance analysis (the Kalman filter's covariance along the scheme).
struct CovarianceOptions {
  filter::Measurement measure = filter::Measurement::kBoth;
  /// Initial σ per state (SI); empty = default_initial_sigma(site latitude).
  std::optional<filter::StateVec> sigma0;
  double sigma_velocity = 0.01;   ///< measurement noise of δv [m/s] (zero-velocity update)
  double sigma_position = 0.1;    ///< measurement noise of position [m], each axis
  filter::ProcessNoise noise = default_process_noise();
  double update_interval = 1.0;   ///< [s] between measurement updates
  double rotation_step = 0.2;     ///< rotations sampled every [s]; 0 = dwells only, like the SOM
  double settle_band = 0.1;       ///< settled once σ stays within (1 + band)·σ_final
  /// Asked at every update (may be empty); false stops the analysis: it throws AnalysisStopped.
  std::function<bool()> keep_going;
};

/// An analysis stopped by its keep_going callback.
class AnalysisStopped : public std::runtime_error {
 public:
  AnalysisStopped() : std::runtime_error("stopped") {}
};

/// Results of the covariance analysis.
struct CovarianceResult {
  filter::StateVec sigma0 = filter::StateVec::Zero();
  filter::StateVec sigma_final = filter::StateVec::Zero();
  filter::StateVec sigma_ratio = filter::StateVec::Zero();  ///< σ_final / σ_0
  /// First time [s] from which σ stays within (1 + band)·σ_final (0 if it never leaves it).
  filter::StateVec settle_time = filter::StateVec::Zero();
  double duration = 0.0;            ///< [s]
  std::vector<double> times;        ///< sample times [s]: 0 and after every update
  std::vector<filter::StateVec> sigma;  ///< σ at each sample time
};

/// Propagate P through the segments with Φ = exp(A·τ) and Van Loan Q_d, and update it with
/// H every update_interval. The segments should come from scheme_segments with the same
/// rotation_step as opt (or 0 for dwells only).
/// @throws std::invalid_argument for non-positive σ or intervals; AnalysisStopped.
CovarianceResult analyze_covariance(const std::vector<Segment>& segments, const SiteOptions& site,
                                    const CovarianceOptions& opt);

}  // namespace rinskit::analysis
