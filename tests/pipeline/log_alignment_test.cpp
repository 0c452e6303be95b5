// pipeline::align_window on a turning IMU's log, on a fixed IMU, and its errors.
#include "rinskit/pipeline/log_alignment.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "sim_log.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::pipeline {
namespace {

TEST(AlignWindow, TurningImuAlignsToTheBodyAttitude) {
  test::TempDir d("study");
  io::RunConfig c;
  c.errors = "perfect";
  c.noise = false;
  c.duration = 400.0;
  c.base.heading = -40.0 * units::deg;
  c.base.roll = 2.0 * units::deg;
  const io::ResolvedRun run = test::write_sim_log(c, d / "sim.csv", d / "truth.csv");
  auto log = io::open_imu_log(d / "sim.csv");
  AlignWindowOptions o;
  o.start = 60.0;
  o.length = 240.0;
  const WindowAlignment a = align_window(*log, *log->header().site, o, GimbalAttitude::of_log(log->header(), ""), "sim");
  EXPECT_EQ(a.samples, 30000);
  EXPECT_NEAR(a.t_end, 300.0, 1e-9);
  const imu::TruthState t = imu::RinsScenario(c.base, run.scheme).at(300.0);
  EXPECT_LT((a.C_b_p_end - t.C_b_p).norm(), 1e-9);
  const Vec3 err = alignment_error(a.result, t.C_n_b);
  // Exact data: far inside the 1σ.
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(err(i)), 0.05 * a.result.sigma_att(i)) << i;
  EXPECT_NEAR(wrap_pi(yaw_to_heading(a.result.att.z())), -40.0 * units::deg, 1e-3 * units::deg);
}

TEST(AlignWindow, FixedImuWithoutAnglesAndErrors) {
  test::TempDir d("study");
  io::RunConfig c;
  c.scheme = "none";
  c.errors = "perfect";
  c.noise = false;
  c.duration = 100.0;
  c.base.heading = 10.0 * units::deg;
  test::write_sim_log(c, d / "sim.csv", d / "truth.csv");
  auto log = io::open_imu_log(d / "sim.csv");
  AlignWindowOptions o;
  o.length = 90.0;
  o.coarse = 30.0;
  const WindowAlignment a = align_window(*log, *log->header().site, o, GimbalAttitude(), "sim");
  EXPECT_NEAR(yaw_to_heading(a.result.att.z()), 10.0 * units::deg, 0.01 * units::deg);
  // The log ends inside a second window.
  auto again = io::open_imu_log(d / "sim.csv");
  o.length = 200.0;
  EXPECT_THAT([&] { align_window(*again, *log->header().site, o, GimbalAttitude(), "sim"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("sim: the log ends inside the alignment window")));
  o.coarse = 300.0;
  EXPECT_THAT([&] { o.validate(); }, ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'length'")));
  o = AlignWindowOptions();
  o.samples_per_update = 5;
  EXPECT_THROW(o.validate(), io::InputError);
  o.samples_per_update = 2;
  o.start = -1.0;
  EXPECT_THROW(o.validate(), io::InputError);
}

}  // namespace
}  // namespace rinskit::pipeline
