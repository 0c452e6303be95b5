#include "rinskit/traj/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::traj {
namespace {
using units::deg;

Segment seg(SegmentKind k) {
  Segment s;
  s.kind = k;
  return s;
}
Segment accelerate(double speed, double T) {
  Segment s = seg(SegmentKind::kAccelerate);
  s.speed = speed, s.duration = T;
  return s;
}
Segment cruise(double T) {
  Segment s = seg(SegmentKind::kCruise);
  s.duration = T;
  return s;
}
Segment turn(double angle, double rate) {
  Segment s = seg(SegmentKind::kTurn);
  s.angle = angle, s.rate = rate;
  return s;
}
Segment climb(double height, double rate) {
  Segment s = seg(SegmentKind::kClimb);
  s.height = height, s.rate = rate;
  return s;
}

// A busy trajectory: every kind of segment and a rough sea, at 40° N.
TrajectorySpec busy() {
  TrajectorySpec t;
  t.start.position = {40 * deg, 120 * deg, 10.0};
  t.start.heading = 30 * deg;
  t.segments = {accelerate(12.0, 60.0), cruise(100.0), turn(90 * deg, 3 * deg), climb(50.0, 2.0), turn(-200 * deg, 1 * deg),
                accelerate(0.0, 40.0)};
  Segment r = seg(SegmentKind::kRest);
  r.duration = 30.0;
  t.segments.push_back(r);
  named_sea_state("rough", &t.sea);
  t.coordinated_bank = true;
  return t;
}

TEST(SmoothStep, ValuesAndDerivativesAtTheEnds) {
  EXPECT_EQ(smooth_step(0.0).S, 0.0);
  EXPECT_EQ(smooth_step(1.0).S, 1.0);
  EXPECT_DOUBLE_EQ(smooth_step(0.5).S, 0.5);
  EXPECT_NEAR(smooth_step(1.0 - 1e-12).S1, 0.5 - 1e-12, 1e-15);  // S ≈ 1 there
  EXPECT_DOUBLE_EQ(smooth_step(2.0).S1, 1.5);  // linear beyond the end
  EXPECT_DOUBLE_EQ(smooth_step(0.5).dS, 1.875);
  EXPECT_NEAR(smooth_step(1e-9).dS, 0.0, 1e-15);
  EXPECT_NEAR(smooth_step(1.0 - 1e-9).ddS, 0.0, 1e-6);
  // Derivatives by central differences.
  for (double x : {0.1, 0.37, 0.5, 0.8}) {
    const double h = 1e-6;
    EXPECT_NEAR(smooth_step(x).dS, (smooth_step(x + h).S - smooth_step(x - h).S) / (2 * h), 1e-8);
    EXPECT_NEAR(smooth_step(x).S, (smooth_step(x + h).S1 - smooth_step(x - h).S1) / (2 * h), 1e-8);
    EXPECT_NEAR(smooth_step(x).ddS, (smooth_step(x + h).dS - smooth_step(x - h).dS) / (2 * h), 1e-6);
  }
}

// Known answer: due East on the equator at constant speed, R_N = a, so λ = λ0 + v·t/(a + h).
TEST(Trajectory, EastCruiseOnTheEquatorIsClosedForm) {
  TrajectorySpec t;
  t.start.position = {0.0, 10 * deg, 100.0};
  t.start.heading = 90 * deg;
  t.start.speed = 15.0;
  t.segments = {cruise(3600.0)};
  const Trajectory tr(t);
  for (double s : {0.0, 0.3, 1.7, 1000.0, 3599.99}) {
    const VehicleState v = tr.at(s);
    EXPECT_NEAR(v.position.lat, 0.0, 1e-18) << s;
    // 1e-16 rad is 0.6 nm: the rounding of λ itself.
    EXPECT_NEAR(v.position.lon, 10 * deg + 15.0 * s / (earth::kA + 100.0), 2e-16) << s;
    EXPECT_NEAR(v.position.h, 100.0, 1e-12);
    EXPECT_MAT_NEAR(v.v_n, Vec3(15.0, 0.0, 0.0), 1e-14);
    EXPECT_MAT_NEAR(v.a_n, Vec3::Zero(), 1e-14);
    EXPECT_NEAR(v.distance, 15.0 * s, 1e-9);
  }
}

// Known answer: due North at constant speed, the arc ∫R_M dL equals v·t (integrated here by
// 12-point Gauss–Legendre on 64 panels in latitude, an independent route).
TEST(Trajectory, NorthCruiseFollowsTheMeridianArc) {
  TrajectorySpec t;
  t.start.position = {20 * deg, 0.0, 0.0};
  t.start.speed = 20.0;
  t.segments = {cruise(7200.0)};
  const Trajectory tr(t);
  const double L1 = tr.at(7200.0).position.lat;
  // Simpson on 2000 panels of R_M(L): error ~ (ΔL)^4·R_M'''' ~ 1e-22 relative.
  const int n = 2000;
  const double a = 20 * deg, dL = (L1 - a) / n;
  double arc = 0;
  for (int k = 0; k <= n; ++k) {
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    arc += w * earth::meridian_radius(a + k * dL);
  }
  arc *= dL / 3;
  EXPECT_NEAR(arc, 20.0 * 7200.0, 1e-7);  // 0.1 µm over 144 km
  EXPECT_NEAR(tr.at(7200.0).position.lon, 0.0, 1e-18);
}

// Known answer: a constant-rate turn holds the rate between its ramps and turns by the angle;
// on a radius the rate is v/R.
TEST(Trajectory, TurnHoldsTheRateAndTurnsByTheAngle) {
  TrajectorySpec t;
  t.start.position = {30 * deg, 0.0, 0.0};
  t.start.speed = 10.0;
  Segment on_radius = seg(SegmentKind::kTurn);
  on_radius.angle = -45 * deg;
  on_radius.radius = 500.0;
  t.segments = {turn(90 * deg, 2 * deg), on_radius};
  t.ramp = 5.0;
  const Trajectory tr(t);
  // 90° at 2°/s: 45 s at full rate; ramps of 5 s; total 50 s.
  ASSERT_EQ(tr.summaries().size(), 2u);
  EXPECT_NEAR(tr.summaries()[0].t_end, 50.0, 1e-12);
  EXPECT_NEAR(tr.at(25.0).w_nb_b.z(), -2 * deg, 1e-15);  // clockwise heading = negative yaw rate about U
  EXPECT_NEAR(tr.at(50.0).track, 90 * deg, 1e-14);
  EXPECT_NEAR(tr.summaries()[1].max_turn_rate, 10.0 / 500.0, 1e-15);
  EXPECT_NEAR(tr.at(tr.duration()).track, 45 * deg, 1e-13);
  EXPECT_NEAR(tr.at(tr.duration()).speed, 10.0, 1e-14);
  // A coordinated bank: roll = atan(v·ψ̇/γ0) in the steady turn, and the lateral specific force
  // is left only with the Coriolis and transport terms (2Ω·v ≈ 1.5e-3 m/s² here).
  TrajectorySpec banked = t;
  banked.coordinated_bank = true;
  const Trajectory tb(banked);
  const VehicleState vb = tb.at(25.0);
  const double g0 = earth::normal_gravity(t.start.position.lat, 0.0);
  EXPECT_NEAR(vb.att.y(), std::atan(10.0 * 2 * deg / g0), 1e-15);
  EXPECT_LT(std::abs(vb.f_b.x()), 2e-3);
  EXPECT_GT(std::abs(tr.at(25.0).f_b.x()), 0.3);  // unbanked: the centripetal v·ψ̇ = 0.35 m/s²
  EXPECT_EQ(tb.at(tb.duration()).att.y(), 0.0);    // level again after the turns
  // Heading isolation's bounds: exact without a sea.
  EXPECT_NEAR(tr.max_yaw_rate(), 2 * deg, 1e-17);
  EXPECT_NEAR(tr.max_yaw_acceleration(), 1.875 * 2 * deg / 5.0, 1e-17);
  // v_n along the track heading.
  const VehicleState v = tr.at(20.0);
  EXPECT_MAT_NEAR(v.v_n, Vec3(10 * std::sin(v.track), 10 * std::cos(v.track), 0.0), 1e-14);
}

// Finite differences: position vs velocity, velocity vs acceleration, attitude vs ω_nb^b,
// ω vs ω̇, and the inertial attitude C_i_b = C_i_e·C_e_n·C_n_b vs ω_ib^b.
TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  const Trajectory tr(busy());
  const double W = tr.spec().earth_rate;
  // Positions at h = 1e-3 s (round-off 1e-16 rad·R/h); attitudes at 1e-4 s, where the
  // truncation h²/6·ω̈ of a rough sea (ω̈ ≈ 0.05 rad/s³) is 1e-10 and round-off 1e-12.
  const double h = 1e-3, ha = 1e-4;
  auto C_i_b = [&](double t) {
    const VehicleState v = tr.at(t);
    return Mat3(rotation_matrix(Vec3::UnitZ(), W * t) * earth::C_e_n(v.position.lat, v.position.lon) * v.C_n_b);
  };
  // Off the knots, where the third derivative of the turn rate (and so ω̈ through the bank) jumps.
  for (double t : {2.0, 31.0, 100.0, 163.0, 170.0, 190.7, 230.6, 300.0, 420.0, 500.0, 555.0}) {
    const VehicleState v = tr.at(t), a = tr.at(t - h), b = tr.at(t + h);
    const double RM = earth::meridian_radius(v.position.lat) + v.position.h;
    const double RN = earth::prime_vertical_radius(v.position.lat) + v.position.h;
    // Position: truncation h²/6·v⃛ < 1e-9 m/s, round-off 1e-16 rad·R/h ≈ 6e-7 m/s.
    const Vec3 dp((b.position.lon - a.position.lon) / (2 * h) * RN * std::cos(v.position.lat),
                  (b.position.lat - a.position.lat) / (2 * h) * RM, (b.position.h - a.position.h) / (2 * h));
    EXPECT_MAT_NEAR(dp, v.v_n, 2e-6) << t;
    EXPECT_MAT_NEAR((b.v_n - a.v_n) / (2 * h), v.a_n, 1e-6) << t;
    const VehicleState aa = tr.at(t - ha), bb = tr.at(t + ha);
    EXPECT_MAT_NEAR(v.w_nb_b, m2rv(aa.C_n_b.transpose() * bb.C_n_b) / (2 * ha), 1e-9) << t;
    EXPECT_MAT_NEAR((bb.w_nb_b - aa.w_nb_b) / (2 * ha), v.dw_nb_b, 1e-8) << t;
    EXPECT_MAT_NEAR(v.w_ib_b, m2rv(C_i_b(t - ha).transpose() * C_i_b(t + ha)) / (2 * ha), 1e-9) << t;
    EXPECT_MAT_NEAR((bb.w_ib_b - aa.w_ib_b) / (2 * ha), v.dw_ib_b, 1e-8) << t;
  }
}

// The specific force against the inertial acceleration: r_i = C_i_e·r_e, a_i by differences
// of the analytic inertial velocity, f = a_i − G with gravitation G = g + Ω×(Ω×r).
TEST(Trajectory, SpecificForceIsInertialAccelerationLessGravitation) {
  const Trajectory tr(busy());
  const double W = tr.spec().earth_rate;
  const Vec3 Om(0, 0, W);
  auto v_i = [&](double t) {
    const VehicleState v = tr.at(t);
    const Vec3 r_e = earth::geodetic_to_ecef(v.position);
    const Mat3 C_e_n = earth::C_e_n(v.position.lat, v.position.lon);
    return Vec3(rotation_matrix(Vec3::UnitZ(), W * t) * (C_e_n * v.v_n + Om.cross(r_e)));
  };
  const double h = 1e-3;
  for (double t : {31.0, 170.0, 230.0, 420.0, 555.0}) {
    const VehicleState v = tr.at(t);
    const Mat3 C_i_e = rotation_matrix(Vec3::UnitZ(), W * t);
    const Vec3 r_e = earth::geodetic_to_ecef(v.position);
    const Mat3 C_e_n = earth::C_e_n(v.position.lat, v.position.lon);
    const Vec3 a_i = (v_i(t + h) - v_i(t - h)) / (2 * h);
    const Vec3 G_e = C_e_n * earth::gravity_n(v.position.lat, v.position.h) + Om.cross(Om.cross(r_e));
    // Round-off: 465 m/s·1e-16/1e-3 ≈ 5e-11; truncation h²/6·jerk ≈ 1e-7·(Aω³ ≈ 1) m/s².
    EXPECT_MAT_NEAR(C_i_e * C_e_n * v.f_n, a_i - C_i_e * G_e, 5e-7) << t;
    EXPECT_MAT_NEAR(v.f_b, v.C_n_b.transpose() * v.f_n, 1e-14);
  }
}

// Continuity at the piece ends: rate and acceleration agree on both sides of each knot.
TEST(Trajectory, MotionIsContinuousAtTheKnots) {
  const Trajectory tr(busy());
  for (double k : tr.knots()) {
    if (k >= tr.duration()) continue;
    // ±1e-11 s: the smooth change over the gap is ~1e-12.
    const VehicleState a = tr.at(k - 1e-11), b = tr.at(k + 1e-11);
    EXPECT_MAT_NEAR(a.a_n, b.a_n, 1e-8) << k;
    EXPECT_MAT_NEAR(a.w_ib_b, b.w_ib_b, 1e-10) << k;
    EXPECT_MAT_NEAR(a.dw_ib_b, b.dw_ib_b, 1e-7) << k;
  }
}

// The interpolated position between table nodes against a step-halved reference: integrating
// the same trajectory from a node in two halves must agree to well below a nanometre.
TEST(Trajectory, InterpolatedPositionIsTheIntegralOfVelocity) {
  // A land vehicle's sharp turn: 20°/s reached in 2 s at 14 m/s (0.5 g), where the blends'
  // high derivatives are largest. The latitude and longitude changes from t = 20 s against
  // ∫v_N/(R_M+h) and ∫v_E/((R_N+h)cos L) by 12-point Gauss–Legendre on 0.02 s panels (exact to
  // round-off here), at times between the table's nodes.
  TrajectorySpec sharp = busy();
  sharp.ramp = 2.0;
  sharp.segments = {accelerate(14.0, 20.0), turn(90 * deg, 20 * deg), cruise(100.0)};
  const Trajectory tr(sharp);
  const double ta = 20.0;
  const earth::Geodetic pa = tr.position(ta);
  double dlat = 0, dlon = 0, t = ta;
  const double panel = 0.02;
  static const double x[6] = {0.1252334085114689, 0.3678314989981802, 0.5873179542866175,
                              0.7699026741943047, 0.9041172563704749, 0.9815606342467192};
  static const double w[6] = {0.2491470458134028, 0.2334925365383548, 0.2031674267230659,
                              0.1600783285433462, 0.1069393259953184, 0.0471753363865118};
  for (int k = 1; k <= 500; ++k) {
    const double b = ta + k * panel, mid = t + 0.5 * panel;
    for (int q = 0; q < 12; ++q) {
      const double tau = mid + (q < 6 ? -1 : 1) * x[q % 6] * 0.5 * panel;
      const VehicleState v = tr.at(tau);
      const double RM = earth::meridian_radius(v.position.lat) + v.position.h;
      const double RN = earth::prime_vertical_radius(v.position.lat) + v.position.h;
      dlat += 0.5 * panel * w[q % 6] * v.v_n.y() / RM;
      dlon += 0.5 * panel * w[q % 6] * v.v_n.x() / (RN * std::cos(v.position.lat));
    }
    t = b;
    if (k % 7 == 0) {  // 0.14 s: most of these are between nodes
      const earth::Geodetic p = tr.position(b);
      // 2e-15 rad = 1.3e-8 m: the quintic Hermite's h⁶ term at 1/8 s steps in the ramps (measured
      // 1.2e-15; 3.8e-14 with 1/4 s steps, 5e-11 with 1 s).
      EXPECT_NEAR(p.lat - pa.lat, dlat, 2e-15) << b;
      EXPECT_NEAR(p.lon - pa.lon, dlon, 2e-15) << b;
    }
  }
}

TEST(Trajectory, BadSegmentsNameTheField) {
  auto throws = [](TrajectorySpec t, int segment, const std::string& field, const std::string& text) {
    try {
      Trajectory tr(t);
      ADD_FAILURE() << "no error for " << field;
    } catch (const TrajectoryError& e) {
      EXPECT_EQ(e.segment(), segment) << e.what();
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  TrajectorySpec t;
  t.start.position = {30 * deg, 0.0, 0.0};
  t.start.speed = 5.0;
  t.limits.max_speed = 10.0;
  t.limits.max_acceleration = 0.5;
  t.limits.max_turn_rate = 3 * deg;
  TrajectorySpec s = t;
  s.segments = {cruise(-1.0)};
  throws(s, 0, "duration", "must be > 0");
  s.segments = {accelerate(12.0, 100.0)};
  throws(s, 0, "speed", "max_speed");
  s.segments = {accelerate(10.0, 5.0)};
  throws(s, 0, "duration", "max_acceleration");
  s.segments = {cruise(10.0), turn(90 * deg, 5 * deg)};
  throws(s, 1, "rate", "max_turn_rate");
  Segment both = turn(90 * deg, 1 * deg);
  both.radius = 100.0;
  s.segments = {both};
  throws(s, 0, "radius", "not both");
  Segment rest = seg(SegmentKind::kRest);
  rest.duration = 10.0;
  s.segments = {rest};
  throws(s, 0, "kind", "decelerate");
  Segment c2 = cruise(10.0);
  c2.distance = 5.0;
  s.segments = {c2};
  throws(s, 0, "distance", "one of them");
  s.segments = {};
  throws(s, -1, "segment", "at least one");
  s = t;
  s.sea.roll = {{1 * deg, 0.5, 0.0}};
  s.segments = {cruise(10.0)};
  throws(s, -2, "roll", "periods");
}

TEST(Trajectory, CrossingAPoleIsRejectedBeforeTheRun) {
  TrajectorySpec t;
  t.start.position = {89.5 * deg, 0.0, 0.0};
  t.start.speed = 20.0;
  t.segments = {cruise(100.0), cruise(86400.0)};
  try {
    Trajectory tr(t);
    ADD_FAILURE();
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(e.segment(), 1);
    EXPECT_EQ(e.field(), "latitude");
    EXPECT_NE(std::string(e.what()).find("pole"), std::string::npos);
  }
  t.start.position.lat = 89.95 * deg;
  EXPECT_THROW(Trajectory{t}, TrajectoryError);
}

TEST(Trajectory, SummariesAndBoundingBox) {
  const Trajectory tr(busy());
  // The yaw bounds hold everywhere (sampled at 20 Hz).
  for (double t = 0; t < tr.duration(); t += 0.05) {
    double y, r, a;
    tr.yaw(t, &y, &r, &a);
    EXPECT_LE(std::abs(r), tr.max_yaw_rate()) << t;
    EXPECT_LE(std::abs(a), tr.max_yaw_acceleration()) << t;
    EXPECT_NEAR(y, tr.at(t).att.z(), 1e-15) << t;
  }
  const auto& s = tr.summaries();
  ASSERT_EQ(s.size(), 7u);
  EXPECT_EQ(s[0].t_start, 0.0);
  EXPECT_NEAR(s[0].distance, 12.0 * 60.0 / 2, 1e-9);
  EXPECT_NEAR(s[1].distance, 12.0 * 100.0, 1e-9);
  EXPECT_NEAR(s[0].max_acceleration, 1.875 * 12.0 / 60.0, 1e-15);
  EXPECT_NEAR(s[3].max_climb_rate, 2.0, 1e-15);
  EXPECT_EQ(s[6].t_end, tr.duration());
  EXPECT_GT(tr.max_position().lat, tr.min_position().lat);
  TrajectorySpec calm = busy();
  calm.sea = {};
  EXPECT_NEAR(Trajectory(calm).at(tr.duration()).position.h, 60.0, 1e-9);
}

}  // namespace
}  // namespace rinskit::traj
