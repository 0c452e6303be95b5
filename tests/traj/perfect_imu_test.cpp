// A perfect IMU on each built-in trajectory, through the simulator's exact increments and the
// strapdown, navigates with errors at the static-base level (docs/trajectories.md states the
// bounds and why). One hour at 100 Hz with fan48 running (yuan16 with heading isolation on one).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::traj {
namespace {

struct Errors {
  double horizontal = 0, vertical = 0, attitude = 0, speed = 0;  // m, m, arcsec, horizontal m/s
};

Errors navigate(const std::string& trajectory, const std::string& scheme_name, bool isolation, double seconds) {
  rotation::Scheme scheme = io::load_scheme(scheme_name);
  scheme.turntable.heading_isolation = isolation;
  const imu::RinsScenario sc(io::load_trajectory(trajectory), scheme);
  EXPECT_GE(sc.trajectory()->duration(), seconds) << trajectory;
  imu::SimulatorOptions so;
  so.noise = false;
  imu::ImuSimulator sim(sc, io::load_error_model("perfect"), so);
  const imu::TruthState t0 = sc.at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n;
  s0.pos = t0.position;
  nav::StrapdownOptions opt;
  opt.vertical = nav::VerticalChannel::kFree;
  // Earth terms at every update: the default refresh (every 1e-7 rad ≈ 0.6 m of latitude) is an
  // economy for slow bases; moving, its stale Earth rate (≤ 1.5e-6 °/h) alone gives ≈1e-3″ and
  // ≈1 cm in an hour (docs/trajectories.md).
  opt.earth_refresh_angle = 0.0;
  opt.earth_refresh_height = 0.0;
  nav::Strapdown sd(s0, so.dt, opt);
  Errors e;
  imu::ImuSample s;
  const long n = std::lround(seconds / so.dt);
  for (long k = 1; k <= n; ++k) {
    sim.next(&s);
    if (!sd.push(s) || k % 100 != 0) continue;
    const imu::TruthState t = sim.truth();
    const Vec3 dp = nav::position_error_enu(sd.state().pos, t.position);
    e.horizontal = std::max(e.horizontal, dp.head<2>().norm());
    e.vertical = std::max(e.vertical, std::abs(dp.z()));
    e.attitude = std::max(e.attitude, nav::misalignment(sd.state().q_n_p.toRotationMatrix(), t.C_n_p).norm() /
                                          units::arcsec);
    e.speed = std::max(e.speed, (sd.state().v_n - t.v_n).head<2>().norm());
  }
  std::printf("%s %s%s %.0f s: horizontal %.3e m, vertical %.3e m, attitude %.3e arcsec, horizontal speed %.3e m/s\n",
              trajectory.c_str(), scheme_name.c_str(), isolation ? " (heading isolation)" : "", seconds, e.horizontal,
              e.vertical, e.attitude, e.speed);
  return e;
}

// Bounds (docs/trajectories.md, "A perfect IMU"): horizontal and attitude as the strapdown's
// round trip of a turning IMU on the bench over an hour (tests/nav/strapdown_test.cpp,
// kRotatingPositionTol, kRotatingAttitudeTol); the free vertical channel amplifies a 2e-10 m/s²
// vertical residual by e^(t/τ), τ = √(R/2g) ≈ 9.5 min, to centimetres, and its velocity error
// reaches the horizontal through the Coriolis term 2Ω cos L·δv_U (land/fan48: 1.3 mm).
constexpr double kHorizontalTol = 5e-3;  // [m]
constexpr double kVerticalTol = 5e-2;    // [m]
constexpr double kAttitudeTol = 1e-4;    // [arcsec]
constexpr double kSpeedTol = 1e-5;       // [m/s], horizontal

void expect_static_level(const Errors& e) {
  EXPECT_LT(e.horizontal, kHorizontalTol);
  EXPECT_LT(e.vertical, kVerticalTol);
  EXPECT_LT(e.attitude, kAttitudeTol);
  EXPECT_LT(e.speed, kSpeedTol);
}

TEST(PerfectImu, HarbourOneHourFan48) { expect_static_level(navigate("harbour", "fan48", false, 3600.0)); }
TEST(PerfectImu, LandOneHourFan48) { expect_static_level(navigate("land", "fan48", false, 3600.0)); }
TEST(PerfectImu, OceanFirstHourFan48) { expect_static_level(navigate("ocean-3d", "fan48", false, 3600.0)); }
TEST(PerfectImu, LandOneHourYuan16HeadingIsolation) {
  expect_static_level(navigate("land", "yuan16", true, 3600.0));
}

}  // namespace
}  // namespace rinskit::traj
