#pragma once
/// @file
/// The pure motion of a vehicle on the WGS-84 ellipsoid of the rotating Earth, as a function
/// of time: position, ENU velocity and acceleration, attitude C_n_b, the body rates ω_nb^b and
/// ω_ib^b with their derivatives, and the specific force. Free of IO (io/trajectory_file.hpp
/// reads the TOML form). docs/trajectories.md derives every term.
///
/// Model: a start (position, heading, speed) and segments (rest, accelerate, cruise, turn,
/// climb). Each segment is cut into pieces on which the horizontal speed s, the track turn rate
/// r = ψ̇ and the vertical speed w each blend from one value to the next by the quintic smooth
/// step S(x) = 10x³ − 15x⁴ + 6x⁵ (S' = S'' = 0 at both ends), so the velocity, the acceleration
/// and the angular rate are continuous and the angular acceleration is continuous too.
/// v_n = (s sinψ, s cosψ, w + ḣ_sea); heading = ψ + sea yaw; pitch = atan2(w, s) + sea pitch;
/// roll = sea roll (+ a coordinated bank if asked). Speed, heading and height are closed forms; latitude and longitude are
/// integrated (dL/dt = v_N/(R_M+h), dλ/dt = v_E/((R_N+h)cos L)) by 8-point Gauss–Legendre
/// with fixed-point iteration over steps of at most 1 s, tabulated at the step nodes with their
/// first and second derivatives; at(t) interpolates by quintic Hermite between two nodes
/// (O(log n) + constant), well below 1e-9 m from the exact integral (tests/traj).
/// Reference point: the turntable's rotation centre (no lever arm between them).
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::traj {

/// One sinusoid A·sin(2πt/T + φ).
struct Sinusoid {
  double amplitude = 0.0;  ///< A [rad] for angles, [m] for heave
  double period = 0.0;     ///< T [s], > 0
  double phase = 0.0;      ///< φ [rad]
};

/// Sea-state motion superposed on the track: roll, pitch, heading (clockwise, so yaw = −it)
/// and heave (up), each a sum of sinusoids.
struct SeaState {
  std::string name;  ///< the named state it came from, or "" (custom)
  std::vector<Sinusoid> roll, pitch, heading, heave;
  bool active() const { return !roll.empty() || !pitch.empty() || !heading.empty() || !heave.empty(); }
};

/// The named sea states ("none", "calm", "moderate", "rough"), docs/trajectories.md.
const std::vector<std::string>& sea_state_names();
/// The named sea state, or false if there is none by that name.
bool named_sea_state(const std::string& name, SeaState* out);

enum class SegmentKind { kRest, kAccelerate, kCruise, kTurn, kClimb };
/// "rest", "accelerate", "cruise", "turn", "climb".
const char* segment_kind_name(SegmentKind k);

/// One segment as written. Unset values are NaN; which ones a kind needs:
///  - rest: duration (speed must be 0);
///  - accelerate (or decelerate): speed (target) and duration;
///  - cruise: duration or distance (not both);
///  - turn: angle and either rate or radius (not both); ramp optional;
///  - climb (dive: negative height): height and rate (vertical speed); ramp optional.
struct Segment {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  SegmentKind kind = SegmentKind::kRest;
  double duration = kUnset;  ///< [s]
  double speed = kUnset;     ///< target horizontal speed [m/s]
  double distance = kUnset;  ///< [m]
  double angle = kUnset;     ///< heading change, + clockwise (to starboard) [rad]
  double rate = kUnset;      ///< turn rate [rad/s] or climb rate [m/s], > 0
  double radius = kUnset;    ///< turn radius [m]
  double height = kUnset;    ///< height change, + up [m]
  double ramp = kUnset;      ///< time to reach the rate [s]; NaN: TrajectorySpec::ramp
};

/// Start of the trajectory.
struct Start {
  earth::Geodetic position;  ///< rad, rad, m
  double heading = 0.0;      ///< track heading, clockwise from North [rad]
  double speed = 0.0;        ///< horizontal speed [m/s], ≥ 0
};

/// What the vehicle can do; a trajectory asking for more is rejected. Infinite = no limit.
struct VehicleLimits {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double max_speed = kNone;         ///< [m/s]
  double max_acceleration = kNone;  ///< along-track [m/s²]
  double max_turn_rate = kNone;     ///< [rad/s]
  double max_climb_rate = kNone;    ///< [m/s]
  double max_pitch = kNone;         ///< track pitch atan(w/s) [rad]
};

/// A trajectory as written (files, built-ins).
struct TrajectorySpec {
  std::string name;
  std::string description;
  Start start;
  std::vector<Segment> segments;
  SeaState sea;
  VehicleLimits limits;
  double ramp = 5.0;                         ///< default ramp time of turns and climbs [s]
  /// Roll into turns as a coordinated turn: roll = atan(s·ψ̇/γ0), γ0 the normal gravity at the
  /// start, so the lateral specific force vanishes but for the Coriolis and transport terms.
  bool coordinated_bank = false;
  double earth_rate = earth::kOmegaIe;       ///< [rad/s]; 0 only for tests
};

/// A trajectory that cannot be flown: which segment (0-based; −1 start/whole, −2 sea state),
/// which field, and why.
class TrajectoryError : public std::runtime_error {
 public:
  TrajectoryError(int segment, std::string field, const std::string& what)
      : std::runtime_error(what), segment_(segment), field_(std::move(field)) {}
  int segment() const { return segment_; }
  const std::string& field() const { return field_; }

 private:
  int segment_;
  std::string field_;
};

/// The vehicle at one instant. Reference point: the turntable's rotation centre.
struct VehicleState {
  double t = 0.0;
  earth::Geodetic position;
  Vec3 v_n = Vec3::Zero();    ///< ENU ground velocity [m/s]
  Vec3 a_n = Vec3::Zero();    ///< d/dt v_n (components in n) [m/s²]
  Vec3 att = Vec3::Zero();    ///< body (pitch, roll, yaw) [rad], C_n_b = a2m(att)
  Mat3 C_n_b = Mat3::Identity();
  Vec3 w_nb_b = Vec3::Zero();   ///< [rad/s]
  Vec3 dw_nb_b = Vec3::Zero();  ///< [rad/s²]
  Vec3 w_ie_n = Vec3::Zero();   ///< [rad/s]
  Vec3 w_en_n = Vec3::Zero();   ///< transport rate [rad/s]
  Vec3 w_ib_b = Vec3::Zero();   ///< C_b_n(ω_ie^n + ω_en^n) + ω_nb^b [rad/s]
  Vec3 dw_ib_b = Vec3::Zero();  ///< d/dt ω_ib^b [rad/s²]
  Vec3 f_n = Vec3::Zero();      ///< specific force a + (2ω_ie + ω_en)×v − g [m/s²]
  Vec3 f_b = Vec3::Zero();      ///< C_b_n f_n
  double speed = 0.0;           ///< horizontal speed [m/s]
  double track = 0.0;           ///< track heading, clockwise, accumulated (not wrapped) [rad]
  double distance = 0.0;        ///< horizontal distance travelled [m]
  int segment = -1;             ///< index of the segment, −1 after the end
};

/// Summary of one segment as resolved (for `trajectory show`).
struct SegmentSummary {
  SegmentKind kind = SegmentKind::kRest;
  double t_start = 0.0, t_end = 0.0;  ///< [s]
  double distance = 0.0;              ///< horizontal [m]
  double max_speed = 0.0;             ///< [m/s]
  double max_turn_rate = 0.0;         ///< |ψ̇| [rad/s]
  double max_acceleration = 0.0;      ///< along-track |ṡ| [m/s²]
  double max_climb_rate = 0.0;        ///< |w| [m/s]
};

/// A resolved trajectory: immutable, a pure function of time. After the last segment the
/// vehicle carries on as at the end (same speed and heading, no turn or climb).
class Trajectory {
 public:
  /// @throws TrajectoryError for an invalid spec, one beyond the vehicle limits, or one that
  ///         comes within 0.1° of a pole.
  explicit Trajectory(const TrajectorySpec& spec);

  /// The vehicle at time t ≥ 0 [s] (t < 0: as at 0, at rest relative to the start).
  VehicleState at(double t) const;
  /// The body yaw (= −heading, accumulated, not wrapped) and its rate and acceleration, cheaper
  /// than at() [rad, rad/s, rad/s²].
  void yaw(double t, double* yaw, double* rate, double* acc) const;
  /// Position only, cheaper than at() [rad, rad, m].
  earth::Geodetic position(double t) const;

  const TrajectorySpec& spec() const { return spec_; }
  /// End of the last segment [s].
  double duration() const { return duration_; }
  /// The times where the motion's third derivative jumps (piece ends), ascending [s].
  const std::vector<double>& knots() const { return knots_; }
  /// The first knot strictly after t, or +∞.
  double next_knot(double t) const;
  const std::vector<SegmentSummary>& summaries() const { return summaries_; }
  /// Bounding box over the nodes: min and max latitude, longitude [rad], height [m].
  earth::Geodetic min_position() const { return min_; }
  earth::Geodetic max_position() const { return max_; }
  /// Bounds on |yaw rate| and |yaw acceleration| of the body over the trajectory (the track's
  /// exact maxima plus Σ A·ω and Σ A·ω² of the sea heading), for heading isolation [rad/s], [rad/s²].
  double max_yaw_rate() const { return max_yaw_rate_; }
  double max_yaw_acceleration() const { return max_yaw_acc_; }

 private:
  // One piece: s, r, w blend from *0 to *1 over [t0, t1].
  struct Piece {
    double t0 = 0, t1 = 0;
    double s0 = 0, s1 = 0, r0 = 0, r1 = 0, w0 = 0, w1 = 0;
    double psi0 = 0, d0 = 0, h0 = 0;  // track heading, distance, track height at t0
    int segment = 0;
  };
  struct Track {  // the closed-form channels at one instant
    double s, ds, dds, psi, r, dr, ddr, w, dw, ddw, d, h;
  };
  struct Node {
    double t;
    double lat, lon, dlat, dlon, ddlat, ddlon;
  };
  Track track(const Piece& p, double t) const;
  const Piece& piece_at(double t) const;
  void build_pieces();
  void build_nodes();
  void add_piece(int segment, double T, double s1, double r1, double w1);
  // Latitude and longitude rates and their derivatives at time t and position (lat, h).
  void rates(double t, double lat, double* dlat, double* dlon, double* ddlat, double* ddlon) const;

  TrajectorySpec spec_;
  std::vector<Piece> pieces_;
  std::vector<Node> nodes_;
  std::vector<double> knots_;
  std::vector<SegmentSummary> summaries_;
  double duration_ = 0.0;
  earth::Geodetic min_, max_;
  double max_yaw_rate_ = 0.0, max_yaw_acc_ = 0.0;
  double bank_gravity_ = 0.0;  // γ0 of the coordinated bank
};

/// The quintic smooth step S(x) on [0, 1] and its integral and derivatives, clamped outside.
struct SmoothStep {
  double S, S1, dS, ddS;  ///< S, ∫₀ˣ S, S', S''
};
SmoothStep smooth_step(double x);

}  // namespace rinskit::traj
