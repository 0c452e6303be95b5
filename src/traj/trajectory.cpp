#include "rinskit/traj/trajectory.hpp"

#include "rinskit/math/euler_kinematics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::traj {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Longest integration step of latitude and longitude [s]. The track's fastest time scale is a
// sea-state period (≥ 2 s by validation) or a ramp; over 1 s the quintic Hermite interpolant
// and the 8-point rule are far below 1e-12 m (tests/traj).
constexpr double kMaxStep = 1.0;
constexpr int kMinStepsPerPiece = 16;
// Closest approach to a pole [rad]: beyond it sec L and the longitude rate blow up.
constexpr double kPoleMargin = 0.1 * units::deg;
constexpr double kMaxLat = std::numbers::pi / 2 - kPoleMargin;
// Shortest sea-state period [s]: keeps the motion resolved by the 1 s steps and the 100 Hz IMU.
constexpr double kMinSeaPeriod = 2.0;
// Length of the tabulated continuation past the last segment [s].
constexpr double kTail = 60.0;

// 8-point Gauss–Legendre nodes and weights on [−1, 1] (exact for degree 15).
constexpr std::array<double, 8> kGlX = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                        -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                        0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGlW = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};

// Sum of sinusoids: value, first and second derivative.
struct Osc {
  double x = 0, dx = 0, ddx = 0;
};
Osc oscillate(const std::vector<Sinusoid>& v, double t) {
  Osc o;
  for (const Sinusoid& s : v) {
    const double w = kTwoPi / s.period;
    const double arg = w * t + s.phase;
    const double sn = std::sin(arg), cs = std::cos(arg);
    o.x += s.amplitude * sn;
    o.dx += s.amplitude * w * cs;
    o.ddx -= s.amplitude * w * w * sn;
  }
  return o;
}

// Quintic Hermite on [0, h] from value, slope and curvature at both ends, at u = τ/h.
double hermite5(double u, double h, double y0, double d0, double dd0, double y1, double d1, double dd1) {
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double H1 = u - 6 * u3 + 8 * u4 - 3 * u5;
  const double H2 = 0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5;
  const double H4 = -4 * u3 + 7 * u4 - 3 * u5;
  const double H5 = 0.5 * u3 - u4 + 0.5 * u5;
  // y0 + (y1 − y0)·S(u) keeps the difference, not two large values, in the sum.
  return y0 + (y1 - y0) * (10 * u3 - 15 * u4 + 6 * u5) + h * (d0 * H1 + d1 * H4) +
         h * h * (dd0 * H2 + dd1 * H5);
}

// hi + x with the rounding error carried in *lo (Kahan).
double kahan_add(double hi, double x, double* lo) {
  const double y = x - *lo;
  const double t = hi + y;
  *lo = (t - hi) - y;
  return t;
}

bool finite(double x) { return std::isfinite(x); }
bool set(double x) { return !std::isnan(x); }

}  // namespace

SmoothStep smooth_step(double x) {
  if (x <= 0.0) return {0.0, 0.0, 0.0, 0.0};
  if (x >= 1.0) return {1.0, x - 0.5, 0.0, 0.0};  // ∫ continues linearly
  const double x2 = x * x, x3 = x2 * x;
  const double om = 1.0 - x;
  return {x3 * (10.0 - 15.0 * x + 6.0 * x2), x2 * x2 * (2.5 - 3.0 * x + x2), 30.0 * x2 * om * om,
          60.0 * x * om * (1.0 - 2.0 * x)};
}

const std::vector<std::string>& sea_state_names() {
  static const std::vector<std::string> n = {"none", "calm", "moderate", "rough"};
  return n;
}

bool named_sea_state(const std::string& name, SeaState* out) {
  // Scenario inputs, not measurements (no source maps a sea state to ship angles): periods
  // near a mid-size ship's natural roll (9–12 s) and wave encounter (7–15 s), amplitudes rising
  // with the WMO code's wave heights (3 slight 0.5–1.25 m, 4 moderate, 5 rough 2.5–4 m).
  const double d = units::deg;
  SeaState s;
  s.name = name;
  if (name == "none") {
  } else if (name == "calm") {
    s.roll = {{1.0 * d, 9.0, 0.3}};
    s.pitch = {{0.5 * d, 7.0, 1.1}};
    s.heading = {{0.3 * d, 12.0, 2.0}};
    s.heave = {{0.3, 7.0, 0.7}};
  } else if (name == "moderate") {
    s.roll = {{4.0 * d, 10.0, 0.3}, {1.0 * d, 7.3, 2.1}};
    s.pitch = {{2.0 * d, 7.5, 1.1}, {0.5 * d, 5.1, 0.4}};
    s.heading = {{1.0 * d, 13.0, 2.0}};
    s.heave = {{1.0, 8.0, 0.7}, {0.4, 11.0, 2.5}};
  } else if (name == "rough") {
    s.roll = {{10.0 * d, 11.0, 0.3}, {3.0 * d, 7.7, 2.1}};
    s.pitch = {{5.0 * d, 8.0, 1.1}, {1.5 * d, 5.3, 0.4}};
    s.heading = {{3.0 * d, 14.0, 2.0}, {1.0 * d, 9.0, 4.0}};
    s.heave = {{2.5, 9.0, 0.7}, {1.0, 12.0, 2.5}};
  } else {
    return false;
  }
  *out = s;
  return true;
}

const char* segment_kind_name(SegmentKind k) {
  switch (k) {
    case SegmentKind::kRest: return "rest";
    case SegmentKind::kAccelerate: return "accelerate";
    case SegmentKind::kCruise: return "cruise";
    case SegmentKind::kTurn: return "turn";
    case SegmentKind::kClimb: return "climb";
  }
  return "?";
}

Trajectory::Trajectory(const TrajectorySpec& spec) : spec_(spec) {
  const Start& st = spec_.start;
  if (!finite(st.position.lat) || !finite(st.position.lon) || !finite(st.position.h))
    throw TrajectoryError(-1, "position", "the start position must be finite");
  if (std::abs(st.position.lat) > kMaxLat)
    throw TrajectoryError(-1, "latitude", "the start latitude must be within ±89.9 deg (a pole is singular)");
  if (std::abs(st.position.h) > 1e5) throw TrajectoryError(-1, "height", "the start height must be within ±100 km");
  if (!finite(st.heading)) throw TrajectoryError(-1, "heading", "the start heading must be finite");
  if (!(st.speed >= 0.0) || !finite(st.speed)) throw TrajectoryError(-1, "speed", "the start speed must be >= 0");
  if (!(spec_.ramp > 0.0) || !finite(spec_.ramp)) throw TrajectoryError(-1, "ramp", "the ramp time must be > 0");
  if (!finite(spec_.earth_rate)) throw TrajectoryError(-1, "earth_rate", "the Earth rate must be finite");
  const std::vector<Sinusoid>* sea[] = {&spec_.sea.roll, &spec_.sea.pitch, &spec_.sea.heading, &spec_.sea.heave};
  const char* sea_names[] = {"roll", "pitch", "heading", "heave"};
  for (int k = 0; k < 4; ++k)
    for (const Sinusoid& s : *sea[k]) {
      if (!finite(s.amplitude) || !finite(s.phase) || !finite(s.period))
        throw TrajectoryError(-2, sea_names[k], "sea-state terms must be finite");
      if (!(s.period >= kMinSeaPeriod))
        throw TrajectoryError(-2, sea_names[k], fmt::format("sea-state periods must be >= {} s", kMinSeaPeriod));
      if (k < 3 && std::abs(s.amplitude) > 45 * units::deg)
        throw TrajectoryError(-2, sea_names[k], "sea-state angles must be within 45 deg");
    }
  if (st.speed > spec_.limits.max_speed)
    throw TrajectoryError(-1, "speed",
                          fmt::format("the start speed {} m/s exceeds the vehicle's max_speed {} m/s", st.speed,
                                      spec_.limits.max_speed));
  bank_gravity_ = earth::normal_gravity(st.position.lat, st.position.h);
  build_pieces();
  build_nodes();
}

void Trajectory::add_piece(int segment, double T, double s1, double r1, double w1) {
  Piece p;
  p.segment = segment;
  if (pieces_.empty()) {
    p.s0 = spec_.start.speed;
    p.psi0 = spec_.start.heading;
    p.h0 = spec_.start.position.h;
  } else {
    const Piece& q = pieces_.back();
    const double Tq = q.t1 - q.t0;
    p.t0 = q.t1;
    p.s0 = q.s1, p.r0 = q.r1, p.w0 = q.w1;
    p.psi0 = q.psi0 + q.r0 * Tq + (q.r1 - q.r0) * Tq * 0.5;
    p.d0 = q.d0 + q.s0 * Tq + (q.s1 - q.s0) * Tq * 0.5;
    p.h0 = q.h0 + q.w0 * Tq + (q.w1 - q.w0) * Tq * 0.5;
  }
  p.t1 = p.t0 + T;
  p.s1 = s1, p.r1 = r1, p.w1 = w1;
  pieces_.push_back(p);
}

void Trajectory::build_pieces() {
  const VehicleLimits& lim = spec_.limits;
  double s = spec_.start.speed;
  const auto need = [](int i, const char* field, double v, const char* what) {
    if (!set(v)) throw TrajectoryError(i, field, fmt::format("segment {}: needs {}", i + 1, what));
    if (!finite(v)) throw TrajectoryError(i, field, fmt::format("segment {}: {} must be finite", i + 1, field));
  };
  const auto forbid = [](int i, const Segment& g, std::initializer_list<std::pair<const char*, double>> f) {
    for (const auto& [name, v] : f)
      if (set(v))
        throw TrajectoryError(i, name,
                              fmt::format("segment {}: a {} segment takes no {}", i + 1, segment_kind_name(g.kind), name));
  };
  for (int i = 0; i < static_cast<int>(spec_.segments.size()); ++i) {
    const Segment& g = spec_.segments[i];
    const std::size_t first = pieces_.size();
    const double t_start = pieces_.empty() ? 0.0 : pieces_.back().t1;
    switch (g.kind) {
      case SegmentKind::kRest: {
        forbid(i, g, {{"speed", g.speed}, {"distance", g.distance}, {"angle", g.angle}, {"rate", g.rate},
                      {"radius", g.radius}, {"height", g.height}, {"ramp", g.ramp}});
        need(i, "duration", g.duration, "a duration");
        if (!(g.duration > 0)) throw TrajectoryError(i, "duration", fmt::format("segment {}: the duration must be > 0", i + 1));
        if (s != 0.0)
          throw TrajectoryError(i, "kind",
                                fmt::format("segment {}: rest needs the vehicle stopped, but its speed is {} m/s "
                                            "(decelerate to 0 m/s first)",
                                            i + 1, s));
        add_piece(i, g.duration, 0.0, 0.0, 0.0);
        break;
      }
      case SegmentKind::kAccelerate: {
        forbid(i, g, {{"distance", g.distance}, {"angle", g.angle}, {"rate", g.rate}, {"radius", g.radius},
                      {"height", g.height}, {"ramp", g.ramp}});
        need(i, "speed", g.speed, "a target speed");
        need(i, "duration", g.duration, "a duration");
        if (!(g.duration > 0)) throw TrajectoryError(i, "duration", fmt::format("segment {}: the duration must be > 0", i + 1));
        if (!(g.speed >= 0)) throw TrajectoryError(i, "speed", fmt::format("segment {}: the speed must be >= 0", i + 1));
        if (g.speed > lim.max_speed)
          throw TrajectoryError(i, "speed", fmt::format("segment {}: speed {} m/s exceeds the vehicle's max_speed {} m/s",
                                                        i + 1, g.speed, lim.max_speed));
        // Peak of Δs·S'(x)/T is 1.875·Δs/T (at x = ½).
        const double acc = 1.875 * std::abs(g.speed - s) / g.duration;
        if (acc > lim.max_acceleration)
          throw TrajectoryError(i, "duration",
                                fmt::format("segment {}: reaching {} m/s from {} m/s in {} s needs a peak acceleration of "
                                            "{:.4g} m/s^2, beyond the vehicle's max_acceleration {} m/s^2",
                                            i + 1, g.speed, s, g.duration, acc, lim.max_acceleration));
        add_piece(i, g.duration, g.speed, 0.0, 0.0);
        s = g.speed;
        break;
      }
      case SegmentKind::kCruise: {
        forbid(i, g, {{"speed", g.speed}, {"angle", g.angle}, {"rate", g.rate}, {"radius", g.radius},
                      {"height", g.height}, {"ramp", g.ramp}});
        if (set(g.duration) == set(g.distance))
          throw TrajectoryError(i, set(g.duration) ? "distance" : "duration",
                                fmt::format("segment {}: a cruise needs a duration or a distance (one of them)", i + 1));
        double T = g.duration;
        if (set(g.distance)) {
          need(i, "distance", g.distance, "a distance");
          if (!(g.distance > 0)) throw TrajectoryError(i, "distance", fmt::format("segment {}: the distance must be > 0", i + 1));
          if (!(s > 0))
            throw TrajectoryError(i, "distance", fmt::format("segment {}: a cruise by distance needs a speed > 0", i + 1));
          T = g.distance / s;
        }
        need(i, "duration", T, "a duration");
        if (!(T > 0)) throw TrajectoryError(i, "duration", fmt::format("segment {}: the duration must be > 0", i + 1));
        add_piece(i, T, s, 0.0, 0.0);
        break;
      }
      case SegmentKind::kTurn:
      case SegmentKind::kClimb: {
        const bool turn = g.kind == SegmentKind::kTurn;
        if (turn) {
          forbid(i, g, {{"speed", g.speed}, {"duration", g.duration}, {"distance", g.distance}, {"height", g.height}});
          need(i, "angle", g.angle, "an angle");
          if (g.angle == 0) throw TrajectoryError(i, "angle", fmt::format("segment {}: the angle must not be 0", i + 1));
          if (set(g.rate) == set(g.radius))
            throw TrajectoryError(i, set(g.rate) ? "radius" : "rate",
                                  fmt::format("segment {}: a turn needs a rate or a radius (one of them, not both)", i + 1));
        } else {
          forbid(i, g, {{"speed", g.speed}, {"duration", g.duration}, {"distance", g.distance}, {"angle", g.angle},
                        {"radius", g.radius}});
          need(i, "height", g.height, "a height");
          if (g.height == 0) throw TrajectoryError(i, "height", fmt::format("segment {}: the height must not be 0", i + 1));
          need(i, "rate", g.rate, "a rate (vertical speed)");
        }
        double rate = g.rate;
        if (turn && set(g.radius)) {
          need(i, "radius", g.radius, "a radius");
          if (!(g.radius > 0)) throw TrajectoryError(i, "radius", fmt::format("segment {}: the radius must be > 0", i + 1));
          if (!(s > 0)) throw TrajectoryError(i, "radius", fmt::format("segment {}: a turn on a radius needs a speed > 0", i + 1));
          rate = s / g.radius;
        }
        need(i, "rate", rate, "a rate");
        if (!(rate > 0)) throw TrajectoryError(i, "rate", fmt::format("segment {}: the rate must be > 0", i + 1));
        const char* rate_field = turn && set(g.radius) ? "radius" : "rate";
        if (turn && rate > lim.max_turn_rate)
          throw TrajectoryError(i, rate_field,
                                fmt::format("segment {}: a turn rate of {:.4g} deg/s exceeds the vehicle's max_turn_rate "
                                            "{:.4g} deg/s",
                                            i + 1, rate / units::deg, lim.max_turn_rate / units::deg));
        if (!turn && rate > lim.max_climb_rate)
          throw TrajectoryError(i, "rate",
                                fmt::format("segment {}: a climb rate of {} m/s exceeds the vehicle's max_climb_rate {} m/s",
                                            i + 1, rate, lim.max_climb_rate));
        if (!turn) {
          const double pitch = std::atan2(rate, s);
          if (pitch > lim.max_pitch)
            throw TrajectoryError(i, "rate",
                                  fmt::format("segment {}: climbing at {} m/s at {} m/s needs a pitch of {:.3g} deg, beyond "
                                              "the vehicle's max_pitch {:.3g} deg",
                                              i + 1, rate, s, pitch / units::deg, lim.max_pitch / units::deg));
        }
        double ramp = set(g.ramp) ? g.ramp : spec_.ramp;
        if (!(ramp > 0) || !finite(ramp))
          throw TrajectoryError(i, "ramp", fmt::format("segment {}: the ramp time must be > 0", i + 1));
        const double amount = turn ? g.angle : g.height;
        const double sweep = std::abs(amount) / rate;  // time at full rate, = ramp + hold
        ramp = std::min(ramp, sweep);
        const double hold = sweep - ramp;
        const double r = std::copysign(rate, amount);
        const double r_turn = turn ? r : 0.0, r_climb = turn ? 0.0 : r;
        add_piece(i, ramp, s, r_turn, r_climb);
        if (hold > 1e-9 * sweep) add_piece(i, hold, s, r_turn, r_climb);
        add_piece(i, ramp, s, 0.0, 0.0);
        break;
      }
    }
    SegmentSummary sm;
    sm.kind = g.kind;
    sm.t_start = t_start;
    sm.t_end = pieces_.back().t1;
    for (std::size_t k = first; k < pieces_.size(); ++k) {
      const Piece& p = pieces_[k];
      const double T = p.t1 - p.t0;
      sm.distance += p.s0 * T + (p.s1 - p.s0) * T * 0.5;
      sm.max_speed = std::max({sm.max_speed, p.s0, p.s1});
      sm.max_turn_rate = std::max({sm.max_turn_rate, std::abs(p.r0), std::abs(p.r1)});
      sm.max_climb_rate = std::max({sm.max_climb_rate, std::abs(p.w0), std::abs(p.w1)});
      sm.max_acceleration = std::max(sm.max_acceleration, 1.875 * std::abs(p.s1 - p.s0) / T);
    }
    summaries_.push_back(sm);
  }
  if (pieces_.empty()) throw TrajectoryError(-1, "segment", "a trajectory needs at least one segment");
  duration_ = pieces_.back().t1;
  knots_.clear();
  for (const Piece& p : pieces_) knots_.push_back(p.t1);
}

const Trajectory::Piece& Trajectory::piece_at(double t) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double v, const Piece& p) { return v < p.t1; });
  return it == pieces_.end() ? pieces_.back() : *it;
}

Trajectory::Track Trajectory::track(const Piece& p, double t) const {
  const double T = p.t1 - p.t0, tau = t - p.t0;
  const SmoothStep m = smooth_step(tau / T);
  const double Ds = p.s1 - p.s0, Dr = p.r1 - p.r0, Dw = p.w1 - p.w0;
  Track k;
  k.s = p.s0 + Ds * m.S;
  k.ds = Ds * m.dS / T;
  k.dds = Ds * m.ddS / (T * T);
  k.r = p.r0 + Dr * m.S;
  k.dr = Dr * m.dS / T;
  k.ddr = Dr * m.ddS / (T * T);
  k.psi = p.psi0 + p.r0 * tau + Dr * T * m.S1;
  k.w = p.w0 + Dw * m.S;
  k.dw = Dw * m.dS / T;
  k.ddw = Dw * m.ddS / (T * T);
  k.d = p.d0 + p.s0 * tau + Ds * T * m.S1;
  k.h = p.h0 + p.w0 * tau + Dw * T * m.S1;
  return k;
}

double Trajectory::next_knot(double t) const {
  auto it = std::upper_bound(knots_.begin(), knots_.end(), t);
  return it == knots_.end() ? std::numeric_limits<double>::infinity() : *it;
}

void Trajectory::rates(double t, double lat, double* dlat, double* dlon, double* ddlat, double* ddlon) const {
  const Track k = track(piece_at(t), t);
  const Osc hv = oscillate(spec_.sea.heave, t);
  const double h = k.h + hv.x, dh = k.w + hv.dx;
  const double sp = std::sin(k.psi), cp = std::cos(k.psi);
  const double vE = k.s * sp, vN = k.s * cp;
  const double aE = k.ds * sp + k.s * k.r * cp, aN = k.ds * cp - k.s * k.r * sp;
  const double sL = std::sin(lat), cL = std::cos(lat);
  const double w = 1.0 - earth::kE2 * sL * sL;
  const double RN = earth::kA / std::sqrt(w), RM = RN * (1.0 - earth::kE2) / w;
  const double dRM = RM * 3.0 * earth::kE2 * sL * cL / w, dRN = RN * earth::kE2 * sL * cL / w;
  const double m = RM + h, n = (RN + h) * cL;
  *dlat = vN / m;
  *dlon = vE / n;
  if (ddlat) {
    *ddlat = aN / m - vN * (dRM * *dlat + dh) / (m * m);
    const double dn = (dRN * *dlat + dh) * cL - (RN + h) * sL * *dlat;
    *ddlon = aE / n - vE * dn / (n * n);
  }
}

void Trajectory::build_nodes() {
  nodes_.clear();
  Node a;
  a.t = 0.0;
  a.lat = spec_.start.position.lat;
  a.lon = spec_.start.position.lon;
  rates(0.0, a.lat, &a.dlat, &a.dlon, &a.ddlat, &a.ddlon);
  nodes_.push_back(a);
  min_ = max_ = spec_.start.position;
  const double heave_bound = [&] {
    double b = 0;
    for (const Sinusoid& s : spec_.sea.heave) b += std::abs(s.amplitude);
    return b;
  }();
  double lat_lo = 0, lon_lo = 0;  // Kahan compensations
  // The pieces, then a tail past the end where the vehicle carries on as at the end (an IMU
  // sampled with a time offset, or the last sample's quadrature, may look slightly beyond).
  std::vector<Piece> spans = pieces_;
  Piece tail = pieces_.back();
  tail.t0 = tail.t1;
  tail.t1 = tail.t0 + kTail;
  spans.push_back(tail);
  for (const Piece& span : spans) {
    const bool is_tail = &span == &spans.back();
    const Piece& p = is_tail ? pieces_.back() : span;  // the tail extends the last piece's closed form
    const double T = span.t1 - span.t0;
    // At least 16 steps per piece: a short ramp's blend has large high derivatives (ψ⁽⁵⁾ ~ r·360/T⁴)
    // and the Hermite's error grows as the step's sixth power: for a 2 s ramp to 20°/s at 14 m/s,
    // 2 mm with 1 s steps, 8e-9 m with 1/8 s (tests/traj).
    const int n = std::max(kMinStepsPerPiece, static_cast<int>(std::ceil(T / kMaxStep)));
    for (int j = 1; j <= n; ++j) {
      const Node& s = nodes_.back();
      Node b;
      b.t = j == n ? span.t1 : span.t0 + T * static_cast<double>(j) / n;
      const double h = b.t - s.t;
      // Predictor: Taylor to second order; then the integral of the rates with the latitude at
      // the rule's nodes from the quintic Hermite through both ends, iterated to a fixed point
      // (the rates depend on latitude only through the radii and sec L: it converges at once).
      b.lat = s.lat + h * s.dlat + 0.5 * h * h * s.ddlat;
      b.lon = s.lon + h * s.dlon + 0.5 * h * h * s.ddlon;
      double inc_lat = 0, inc_lon = 0;
      for (int it = 0; it < 3; ++it) {
        rates(b.t, b.lat, &b.dlat, &b.dlon, &b.ddlat, &b.ddlon);
        double sl = 0, sn = 0;
        for (int q = 0; q < 8; ++q) {
          const double u = 0.5 * (1.0 + kGlX[q]);
          const double lat = hermite5(u, h, s.lat, s.dlat, s.ddlat, b.lat, b.dlat, b.ddlat);
          double dl, dn;
          rates(s.t + u * h, lat, &dl, &dn, nullptr, nullptr);
          sl += kGlW[q] * dl;
          sn += kGlW[q] * dn;
        }
        inc_lat = 0.5 * h * sl;
        inc_lon = 0.5 * h * sn;
        b.lat = s.lat + inc_lat;
        b.lon = s.lon + inc_lon;
      }
      // Kahan sums: a near-constant increment added to a large angle rounds the same way at every
      // step (1e-14 rad in an hour otherwise).
      b.lat = kahan_add(s.lat, inc_lat, &lat_lo);
      b.lon = kahan_add(s.lon, inc_lon, &lon_lo);
      rates(b.t, b.lat, &b.dlat, &b.dlon, &b.ddlat, &b.ddlon);
      if (std::abs(b.lat) > kMaxLat)
        throw TrajectoryError(p.segment, "latitude",
                              fmt::format("segment {}: the vehicle comes within 0.1 deg of a pole at t = {:.1f} s "
                                          "(latitude {:.4f} deg); rinskit navigates only away from the poles",
                                          p.segment + 1, b.t, b.lat / units::deg));
      nodes_.push_back(b);
      if (is_tail) continue;
      const double hb = track(p, b.t).h;
      min_.lat = std::min(min_.lat, b.lat), max_.lat = std::max(max_.lat, b.lat);
      min_.lon = std::min(min_.lon, b.lon), max_.lon = std::max(max_.lon, b.lon);
      min_.h = std::min(min_.h, hb - heave_bound), max_.h = std::max(max_.h, hb + heave_bound);
    }
  }
  // Yaw rate and acceleration bounds for heading isolation, rigorous: a blend's rate is monotone
  // between its ends and its derivative peaks at 1.875·Δr/T (x = ½); each sea sinusoid adds at
  // most A·ω and A·ω².
  double sea_rate = 0, sea_acc = 0;
  for (const Sinusoid& q : spec_.sea.heading) {
    const double w = kTwoPi / q.period;
    sea_rate += std::abs(q.amplitude) * w;
    sea_acc += std::abs(q.amplitude) * w * w;
  }
  double r = 0, dr = 0;
  for (const Piece& p : pieces_) {
    r = std::max({r, std::abs(p.r0), std::abs(p.r1)});
    dr = std::max(dr, 1.875 * std::abs(p.r1 - p.r0) / (p.t1 - p.t0));
  }
  max_yaw_rate_ = r + sea_rate;
  max_yaw_acc_ = dr + sea_acc;
}

void Trajectory::yaw(double t, double* yaw, double* rate, double* acc) const {
  const Track k = track(piece_at(t), t);
  const Osc hd = oscillate(spec_.sea.heading, t);
  *yaw = -(k.psi + hd.x);
  *rate = -(k.r + hd.dx);
  *acc = -(k.dr + hd.ddx);
}

earth::Geodetic Trajectory::position(double t) const {
  earth::Geodetic g;
  const Track k = track(piece_at(t), t);
  g.h = k.h + oscillate(spec_.sea.heave, t).x;
  if (t <= 0.0 || t >= nodes_.back().t) {
    // Outside the table: second-order Taylor from its end (used only slightly outside).
    const Node& n = t <= 0.0 ? nodes_.front() : nodes_.back();
    const double h = t - n.t;
    g.lat = n.lat + h * n.dlat + 0.5 * h * h * n.ddlat;
    g.lon = n.lon + h * n.dlon + 0.5 * h * h * n.ddlon;
    return g;
  }
  auto it = std::upper_bound(nodes_.begin(), nodes_.end(), t, [](double v, const Node& n) { return v < n.t; });
  const Node& b = *it;
  const Node& a = *(it - 1);
  const double h = b.t - a.t;
  const double u = (t - a.t) / h;
  g.lat = hermite5(u, h, a.lat, a.dlat, a.ddlat, b.lat, b.dlat, b.ddlat);
  g.lon = hermite5(u, h, a.lon, a.dlon, a.ddlon, b.lon, b.dlon, b.ddlon);
  return g;
}

VehicleState Trajectory::at(double t) const {
  VehicleState v;
  v.t = t;
  const Piece& p = piece_at(t);
  v.segment = t > duration_ ? -1 : p.segment;
  const Track k = track(p, t);
  v.position = position(t);
  v.speed = k.s;
  v.track = k.psi;
  v.distance = k.d;
  const SeaState& sea = spec_.sea;
  const Osc hv = oscillate(sea.heave, t);
  const double sp = std::sin(k.psi), cp = std::cos(k.psi);
  v.v_n = Vec3(k.s * sp, k.s * cp, k.w + hv.dx);
  v.a_n = Vec3(k.ds * sp + k.s * k.r * cp, k.ds * cp - k.s * k.r * sp, k.dw + hv.ddx);

  // Attitude: pitch = atan2(w, s) + sea, roll = sea, yaw = −(ψ + sea heading).
  Osc th = oscillate(sea.pitch, t);
  const double q = k.s * k.s + k.w * k.w;
  // Only while climbing (w ≠ 0, at a speed s > 0 by validation): at the end of a deceleration to
  // rest s may round to −1e-16, where atan2(0, s) would flip the pitch to 180°.
  if (k.w != 0.0 && q > 0.0) {
    const double num = k.s * k.dw - k.w * k.ds;
    th.x += std::atan2(k.w, k.s);
    th.dx += num / q;
    th.ddx += (k.s * k.ddw - k.w * k.dds) / q - num * 2.0 * (k.s * k.ds + k.w * k.dw) / (q * q);
  }
  Osc ga = oscillate(sea.roll, t);
  if (spec_.coordinated_bank && (k.r != 0.0 || k.dr != 0.0)) {
    // φ = atan q, q = s·r/γ0: φ̇ = q̇/(1+q²), φ̈ = q̈/(1+q²) − 2q·q̇²/(1+q²)².
    const double g0 = bank_gravity_;
    const double q = k.s * k.r / g0, dq = (k.ds * k.r + k.s * k.dr) / g0;
    const double ddq = (k.dds * k.r + 2.0 * k.ds * k.dr + k.s * k.ddr) / g0;
    const double u = 1.0 + q * q;
    ga.x += std::atan(q);
    ga.dx += dq / u;
    ga.ddx += ddq / u - 2.0 * q * dq * dq / (u * u);
  }
  const Osc hd = oscillate(sea.heading, t);
  const Osc ps{-(k.psi + hd.x), -(k.r + hd.dx), -(k.dr + hd.ddx)};
  v.att = Vec3(th.x, ga.x, ps.x);
  v.C_n_b = a2m(v.att);
  euler_body_rate(v.att, Vec3(th.dx, ga.dx, ps.dx), Vec3(th.ddx, ga.ddx, ps.ddx), &v.w_nb_b, &v.dw_nb_b);

  // Earth and transport rates and their derivatives (docs/trajectories.md).
  const double L = v.position.lat, h = v.position.h;
  const double sL = std::sin(L), cL = std::cos(L);
  const double W = spec_.earth_rate;
  const double ww = 1.0 - earth::kE2 * sL * sL;
  const double RN = earth::kA / std::sqrt(ww), RM = RN * (1.0 - earth::kE2) / ww;
  const double dRM = RM * 3.0 * earth::kE2 * sL * cL / ww, dRN = RN * earth::kE2 * sL * cL / ww;
  const double m = RM + h, n = RN + h;
  const double vE = v.v_n.x(), vN = v.v_n.y(), vU = v.v_n.z();
  const double dL = vN / m;
  const double tL = sL / cL;
  v.w_ie_n = Vec3(0.0, W * cL, W * sL);
  v.w_en_n = Vec3(-vN / m, vE / n, vE * tL / n);
  const Vec3 dw_ie_n(0.0, -W * sL * dL, W * cL * dL);
  const double dy = v.a_n.x() / n - vE * (dRN * dL + vU) / (n * n);
  const Vec3 dw_en_n(-v.a_n.y() / m + vN * (dRM * dL + vU) / (m * m), dy, dy * tL + v.w_en_n.y() / (cL * cL) * dL);
  const Vec3 w_in_n = v.w_ie_n + v.w_en_n;
  const Mat3 C_b_n = v.C_n_b.transpose();
  const Vec3 w_in_b = C_b_n * w_in_n;
  v.w_ib_b = w_in_b + v.w_nb_b;
  // d/dt(C_b_n x) = −ω_nb^b × (C_b_n x) + C_b_n ẋ.
  v.dw_ib_b = -v.w_nb_b.cross(w_in_b) + C_b_n * (dw_ie_n + dw_en_n) + v.dw_nb_b;
  v.f_n = v.a_n + (2.0 * v.w_ie_n + v.w_en_n).cross(v.v_n) + Vec3(0.0, 0.0, earth::normal_gravity(L, h));
  v.f_b = C_b_n * v.f_n;
  return v;
}

}  // namespace rinskit::traj
