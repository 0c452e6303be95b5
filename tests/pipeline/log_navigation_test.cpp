// pipeline::navigate_log: the reference and the first epoch on a turning IMU, the truth
// comparison, option errors.
#include "rinskit/pipeline/log_navigation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "sim_log.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::pipeline {
namespace {

io::RunConfig perfect_fan48(double minutes) {
  io::RunConfig c;
  c.scheme = "fan48";
  c.errors = "perfect";
  c.noise = false;
  c.duration = minutes * 60.0;
  c.base.heading = 30.0 * units::deg;
  c.base.pitch = 1.0 * units::deg;
  return c;
}

TEST(NavigateLog, WithoutTruthTheReferenceIsTheBodyAttitudeAtTheStart) {
  test::TempDir d("study");
  const io::ResolvedRun run = test::write_sim_log(perfect_fan48(8), d / "sim.csv", d / "truth.csv");
  auto log = io::open_imu_log(d / "sim.csv");
  const GimbalAttitude gimbal = GimbalAttitude::of_log(log->header(), "");
  ASSERT_TRUE(gimbal.turning());
  std::vector<NavEpoch> epochs;
  LogNavigationOptions o;
  o.output_interval = 10.0;
  const LogNavigationResult r = navigate_log(*log, "sim.csv", *log->header().site, gimbal, nullptr, o,
                                             [&](const NavEpoch& e) { epochs.push_back(e); });
  ASSERT_TRUE(r.alignment);
  EXPECT_FALSE(r.against_truth);
  EXPECT_NEAR(r.duration, 180.0, 1e-9);
  ASSERT_FALSE(epochs.empty());
  // The first epoch: the end of the alignment, with the gimbal attitude of that time, so its
  // body attitude is the truth's (pitch 1°, roll 0, heading 30°).
  const imu::RinsScenario scenario(run.config.base, run.scheme);
  const imu::TruthState t_end = scenario.at(300.0);
  EXPECT_NEAR(epochs.front().t, 300.0, 1e-9);
  EXPECT_LT((epochs.front().C_b_p - t_end.C_b_p).norm(), 1e-9);
  EXPECT_LT(nav::misalignment(epochs.front().C_n_b(), t_end.C_n_b).norm(), 1.0 * units::arcsec);
  // The gimbal has turned far since the start of the run: the IMU attitude is no body attitude.
  EXPECT_GT(nav::misalignment(q2m(epochs.front().state.q_n_p), t_end.C_n_b).norm(), 10.0 * units::deg);
  // Against a static start the body stays put: the error is the alignment's residue only.
  EXPECT_LT(r.stats.max_att, 1e-3 * units::arcsec);
  EXPECT_LT(r.stats.max_horizontal, 1e-3);
  EXPECT_EQ(r.stats.compared, 181);  // at 1 Hz from the first update after the alignment
}

TEST(NavigateLog, AgainstItsTruthFromTheTruth) {
  test::TempDir d("study");
  test::write_sim_log(perfect_fan48(10), d / "sim.csv", d / "truth.csv");
  auto log = io::open_imu_log(d / "sim.csv");
  io::TruthCsvReader truth(d / "truth.csv");
  LogNavigationOptions o;
  o.init = "truth";
  const LogNavigationResult r =
      navigate_log(*log, "sim.csv", *log->header().site, GimbalAttitude::of_log(log->header(), ""), &truth, o);
  EXPECT_TRUE(r.against_truth);
  EXPECT_EQ(r.stats.compared, 600);  // the truth's 1 Hz rows after t = 0
  EXPECT_LT(r.stats.max_horizontal, 1e-3);
  EXPECT_LT(r.stats.max_att, 2e-5 * units::arcsec);
}

TEST(NavigateLog, BadOptionsNameTheOption) {
  LogNavigationOptions o;
  o.init = "guess";
  EXPECT_THAT([&] { o.validate(); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'init': expected 'align', 'truth' or 'gnss'")));
  o.init = "align";
  o.output_interval = 0.0;
  EXPECT_THROW(o.validate(), io::InputError);
  EXPECT_THROW(parse_vertical_channel("up"), io::InputError);
  EXPECT_EQ(parse_vertical_channel("damped"), nav::VerticalChannel::kDamped);
  EXPECT_STREQ(vertical_channel_name(nav::VerticalChannel::kFree), "free");
}

}  // namespace
}  // namespace rinskit::pipeline
