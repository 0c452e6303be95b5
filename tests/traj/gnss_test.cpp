#include "rinskit/traj/gnss.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::traj {
namespace {
using units::deg;

std::shared_ptr<const Trajectory> turning_in_a_sea() {
  TrajectorySpec t;
  t.start.position = {30 * deg, 120 * deg, 0.0};
  t.start.speed = 8.0;
  t.start.heading = 45 * deg;
  Segment turn;
  turn.kind = SegmentKind::kTurn;
  turn.angle = 180 * deg;
  turn.rate = 2 * deg;
  Segment c;
  c.kind = SegmentKind::kCruise;
  c.duration = 5000.0;
  t.segments = {turn, c};
  named_sea_state("moderate", &t.sea);
  return std::make_shared<const Trajectory>(t);
}

// The antenna's velocity is the derivative of its position (lever arm turning with the body).
TEST(Gnss, AntennaVelocityIsTheDerivativeOfItsPosition) {
  const auto tr = turning_in_a_sea();
  const Vec3 l(0.5, 3.0, 15.0);  // a mast: 15 m up, 3 m forward
  const double h = 1e-3;
  for (double t : {10.0, 47.3, 95.0, 300.0}) {
    const GnssFix f = antenna_truth(*tr, l, t), a = antenna_truth(*tr, l, t - h), b = antenna_truth(*tr, l, t + h);
    const double RM = earth::meridian_radius(f.position.lat) + f.position.h;
    const double RN = earth::prime_vertical_radius(f.position.lat) + f.position.h;
    const Vec3 dp((b.position.lon - a.position.lon) / (2 * h) * RN * std::cos(f.position.lat),
                  (b.position.lat - a.position.lat) / (2 * h) * RM, (b.position.h - a.position.h) / (2 * h));
    // Truncation h²/6 times the mast's jerk in a rough roll (15 m·(2π/10 s)³ ≈ 4 m/s³): 1e-6 m/s.
    EXPECT_MAT_NEAR(dp, f.v_n, 5e-6) << t;
    // The offset is C_n_b·l.
    const VehicleState v = tr->at(t);
    EXPECT_MAT_NEAR(nav::position_error_enu(f.position, v.position), v.C_n_b * l, 1e-6) << t;
  }
  // No lever arm: the reference point.
  EXPECT_MAT_NEAR(antenna_truth(*tr, Vec3::Zero(), 20.0).v_n, tr->at(20.0).v_n, 0.0);
}

TEST(Gnss, BodyVelocityOfALevelCruiseIsForward) {
  TrajectorySpec t;
  t.start.position = {10 * deg, 0.0, 0.0};
  t.start.speed = 12.0;
  t.start.heading = 123 * deg;
  Segment c;
  c.kind = SegmentKind::kCruise;
  c.duration = 100.0;
  t.segments = {c};
  const Trajectory tr(t);
  EXPECT_MAT_NEAR(body_velocity(tr, 50.0), Vec3(0.0, 12.0, 0.0), 1e-13);
}

// Noise: zero mean and the stated σ over 20000 fixes (seeded); outages drop fixes but not draws.
TEST(Gnss, NoiseHasTheStatedSigmaAndOutagesKeepTheStream) {
  const auto tr = turning_in_a_sea();
  GnssOptions o;
  o.rate = 4.0;
  o.position_noise = 2.0;
  o.velocity_noise = 0.1;
  o.seed = 7;
  GnssSimulator sim(tr, o);
  const int n = 20000;
  Vec3 sp = Vec3::Zero(), sp2 = Vec3::Zero(), sv2 = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    GnssFix f;
    ASSERT_TRUE(sim.next(&f));
    const GnssFix truth = antenna_truth(*tr, Vec3::Zero(), f.t);
    const Vec3 d = nav::position_error_enu(f.position, truth.position);
    sp += d;
    sp2 += d.cwiseProduct(d);
    sv2 += (f.v_n - truth.v_n).cwiseProduct(f.v_n - truth.v_n);
  }
  for (int i = 0; i < 3; ++i) {
    // σ of the mean 2/√n = 0.014 m; of the σ estimate σ/√(2n) = 1%: 4-sigma bounds.
    EXPECT_NEAR(sp(i) / n, 0.0, 0.06) << i;
    EXPECT_NEAR(std::sqrt(sp2(i) / n), 2.0, 0.08) << i;
    EXPECT_NEAR(std::sqrt(sv2(i) / n), 0.1, 0.004) << i;
  }
  GnssOptions q = o;
  q.outages = {{1.0, 2.0}};
  GnssSimulator a(tr, o), b(tr, q);
  GnssFix fa, fb;
  int kept = 0;
  for (int k = 0; k < 16; ++k) {
    a.next(&fa);
    if (b.next(&fb)) {
      ++kept;
      EXPECT_EQ(fa.t, fb.t);
      EXPECT_EQ(fa.position.lat, fb.position.lat);  // the same draws after the outage
    }
  }
  EXPECT_EQ(kept, 12);  // t = 1, 1.25, 1.5, 1.75 dropped
  GnssOptions bad = o;
  bad.outages = {{5.0, 4.0}};
  EXPECT_THROW(GnssSimulator(tr, bad), std::invalid_argument);
  bad = o;
  bad.rate = 0.0;
  EXPECT_THROW(GnssSimulator(tr, bad), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::traj
