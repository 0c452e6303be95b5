// Coarse alignment on the move by GNSS velocity matching, on the land vehicle's first manoeuvres
// (an acceleration to 50 km/h, a cruise and a 90° turn) with the turntable running fan48: exact
// fixes give the IMU's attitude to arcseconds (the relation β = C·α holds exactly at the fixes;
// only the trapezoid of a slowly varying integrand is approximate); noisy fixes (0.05 m/s) to a
// small fraction of a degree within the fit's 1σ; at rest only the Earth's turn gives the heading,
// and the singular values and the 1σ say so.
#include "rinskit/aid/motion_alignment.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "rinskit/imu/noise.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"

namespace rinskit::aid {
namespace {
using units::arcsec;
using units::deg;

struct Outcome {
  Vec3 phi = Vec3::Zero();  // attitude error in n [rad]
  Vec3 sv = Vec3::Zero();
  double residual = 0.0;
  Vec3 sigma = Vec3::Zero();
};

Outcome align(double from, double to, double velocity_noise) {
  const auto tr = io::load_trajectory("land");
  const imu::RinsScenario sc(tr, io::load_scheme("fan48"));
  imu::SimulatorOptions so;
  so.noise = false;
  imu::ImuSimulator sim(sc, io::load_error_model("perfect"), so);
  InMotionAligner a(so.dt);
  imu::Rng rng(5);
  imu::ImuSample s;
  const long n = std::lround(to / so.dt), first = std::lround(from / so.dt);
  for (long k = 1; k <= n; ++k) {
    sim.next(&s);
    a.push(s.dtheta, s.dv);
    if (k >= first && k % 100 == 0) {
      const traj::VehicleState v = tr->at(sim.time());
      Vec3 noise;
      for (int i = 0; i < 3; ++i) noise(i) = velocity_noise * rng.normal();
      a.add_fix(v.v_n + noise, v.position);
    }
  }
  Outcome o;
  o.phi = nav::misalignment(a.C_n_p(), sim.truth().C_n_p);
  o.sv = a.singular_values();
  o.residual = a.residual();
  o.sigma = a.sigma();
  std::printf("%.0f-%.0f s, noise %.2f m/s: attitude error E %.2f N %.2f U %.2f arcsec, singular values %.3g %.3g %.3g, "
              "residual %.2e m/s, 1σ %.2f %.2f %.2f arcsec\n", from, to, velocity_noise, o.phi.x() / arcsec,
              o.phi.y() / arcsec, o.phi.z() / arcsec, o.sv(0), o.sv(1), o.sv(2), o.residual, o.sigma.x() / arcsec,
              o.sigma.y() / arcsec, o.sigma.z() / arcsec);
  return o;
}

TEST(InMotionAligner, ExactFixesGiveTheAttitudeToArcseconds) {
  const Outcome o = align(300.0, 440.0, 0.0);
  EXPECT_LT(o.phi.head<2>().norm(), 2.0 * arcsec);
  EXPECT_LT(std::abs(o.phi.z()), 10.0 * arcsec);
  EXPECT_LT(o.residual, 1e-3);
}

TEST(InMotionAligner, NoisyFixesGiveTheHeadingToAFractionOfADegree) {
  const Outcome o = align(300.0, 440.0, 0.05);
  EXPECT_LT(o.phi.head<2>().norm(), 0.05 * deg);
  EXPECT_LT(std::abs(o.phi.z()), 0.5 * deg);
  EXPECT_GT(o.residual, 0.02);  // the noise shows in the fit
  EXPECT_LT(o.residual, 0.5);
  // The fit's 1σ covers the heading's error.
  EXPECT_LT(std::abs(o.phi.z()), 3.0 * o.sigma.z());
  EXPECT_LT(o.sigma.z(), 1.0 * deg);
}

TEST(InMotionAligner, AtRestOnlyTheEarthsTurnDeterminesTheHeading) {
  // Two minutes at rest: only gravity, turned 0.5° by the Earth, spans the vectors, so the
  // second singular value is 5e-7 of the first (exact fixes still find the heading; noisy ones
  // would not): what the pipeline checks before it trusts an alignment.
  const Outcome o = align(60.0, 180.0, 0.0);
  EXPECT_LT(o.sv(1), 1e-2 * o.sv(0));
  // With noise the fit says so: its heading 1σ is 9 times the manoeuvre's (0.8° against 0.09°).
  const Outcome noisy = align(60.0, 180.0, 0.05), moving = align(300.0, 440.0, 0.05);
  EXPECT_GT(noisy.sigma.z(), 5.0 * moving.sigma.z());
  EXPECT_LT(std::abs(noisy.phi.z()), 3.0 * noisy.sigma.z());
}

TEST(InMotionAligner, BadInput) {
  EXPECT_THROW(InMotionAligner(0.0), std::invalid_argument);
  InMotionAligner a(0.01);
  EXPECT_THROW(a.C_n_p(), std::logic_error);
  EXPECT_THROW(a.add_fix(Vec3(NAN, 0, 0), earth::Geodetic{0.5, 0.1, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::aid
