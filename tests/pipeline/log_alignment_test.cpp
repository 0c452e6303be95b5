// pipeline::align_window on a turning IMU's log, on a fixed IMU, and its errors.
#include "rinskit/pipeline/log_alignment.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/psins_imu.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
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

// ---- The rest check (imu/rest_detector.hpp) on the shipped records ---------------------------

const std::string kFan48 = std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/psins-fan48/imu.bin";
const std::string kLaserGyro = std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/lasergyro.imu";
// The fan48 record's site (its README): the .bin has no sidecar.
const earth::Geodetic kFan48Site{34.0 * units::deg, 108.9 * units::deg, 380.0};

TEST(AlignWindow, ADefaultWindowEndsWhereTheFan48RecordStartsToTurn) {
  // 62 s at rest, then the scheme, no encoder angles. Before the rest check, the 5-minute window
  // gave roll +89.99° with a 1σ of 0.00023°.
  auto log = io::open_imu_log(kFan48);
  AlignWindowOptions o;
  o.shorten_to_rest = true;
  const WindowAlignment a = align_window(*log, kFan48Site, o, GimbalAttitude(), "fan48");
  ASSERT_TRUE(a.shortened_at.has_value());
  // PSINS's smoothed rotation reaches 0.1°/s at 61.6 s (the rest detector's test).
  EXPECT_NEAR(*a.shortened_at, 61.7, 0.3);
  EXPECT_NEAR(a.turn_start, *a.shortened_at, 0.01);
  EXPECT_NEAR(a.t_end - log->header().t0, *a.shortened_at, 1e-9);
  EXPECT_EQ(a.samples + static_cast<std::int64_t>(a.unread.size()), 30000);
  EXPECT_THAT(a.note, ::testing::HasSubstr("the IMU turns from t = 61."));
  // The truth is level, yaw 0. The applied accelerometer biases (100, 200 µg) tilt the
  // alignment by ∇/g ≈ 0.006° and 0.012°; the gyro biases move the heading by ε_E/(Ω cos L) ≈ 0.5°.
  EXPECT_LT(std::abs(a.result.att.x()), 0.03 * units::deg);
  EXPECT_LT(std::abs(a.result.att.y()), 0.03 * units::deg);
  EXPECT_LT(std::abs(wrap_pi(a.result.att.z())), 1.0 * units::deg);
}

TEST(AlignWindow, AGivenWindowOverTheTurnsIsAnErrorNamingWhereTheyStart) {
  auto log = io::open_imu_log(kFan48);
  AlignWindowOptions o;
  o.length = 300.0;
  o.shorten_to_rest = false;  // the user gave the length
  EXPECT_THAT([&] { align_window(*log, kFan48Site, o, GimbalAttitude(), "fan48"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::AllOf(
                  ::testing::HasSubstr("field 'length'"), ::testing::HasSubstr("fan48 turns from t = 61."),
                  ::testing::HasSubstr("no encoder angles"))));
  // A window inside the static start passes.
  auto again = io::open_imu_log(kFan48);
  o.length = 61.0;
  EXPECT_FALSE(align_window(*again, kFan48Site, o, GimbalAttitude(), "fan48").shortened_at);
  // A shortened window shorter than the coarse part is an error naming the coarse part.
  auto third = io::open_imu_log(kFan48);
  o = AlignWindowOptions();
  o.shorten_to_rest = true;
  o.coarse = 61.9;
  EXPECT_THAT([&] { align_window(*third, kFan48Site, o, GimbalAttitude(), "fan48"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'coarse'")));
}

TEST(AlignWindow, TheShakingLaserGyroRecordAlignsOverItsWholeDefaultWindow) {
  auto log = io::open_imu_log(kLaserGyro);
  AlignWindowOptions o;
  o.shorten_to_rest = true;
  const WindowAlignment a = align_window(*log, *log->header().site, o, GimbalAttitude(), "lasergyro");
  EXPECT_FALSE(a.shortened_at);
  EXPECT_TRUE(a.note.empty());
  EXPECT_EQ(a.samples, 30000);
  // As tests/apps/navigate_cli_test.cpp finds it over the same window.
  EXPECT_NEAR(yaw_to_heading(a.result.att.z()) / units::deg, 90.6, 0.3);
}

TEST(LogNavigation, NavigatesOnFromAShortenedWindowWithEverySample) {
  auto log = io::open_imu_log(kFan48);
  LogNavigationOptions o;
  o.align.shorten_to_rest = true;
  const LogNavigationResult r = navigate_log(*log, "fan48", kFan48Site, GimbalAttitude(), nullptr, o);
  ASSERT_TRUE(r.alignment && r.alignment->shortened_at);
  // The samples read past the window's end are navigated: the run ends with the record, less a
  // last sample that does not complete an update of 2.
  const std::int64_t after = 97400 - r.alignment->samples;
  EXPECT_EQ(r.final_state.index, r.alignment->samples + after - after % 2);
  EXPECT_NEAR(r.duration, 974.0 - *r.alignment->shortened_at, 0.02);
}

}  // namespace
}  // namespace rinskit::pipeline
