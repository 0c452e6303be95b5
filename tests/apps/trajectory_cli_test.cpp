// rinskit trajectory list|show|dump, simulate --trajectory and navigate --init truth on a
// moving base, run as a user runs them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace {
using ::testing::HasSubstr;
using ::testing::Not;
using rinskit::test::run_cli;

TEST(TrajectoryCli, ListShowDump) {
  const auto list = run_cli("trajectory list");
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_THAT(list.out, HasSubstr("harbour"));
  EXPECT_THAT(list.out, HasSubstr("ocean-3d"));
  EXPECT_THAT(list.out, HasSubstr("land"));
  const auto show = run_cli("trajectory show land");
  ASSERT_EQ(show.code, 0) << show.err;
  EXPECT_THAT(show.out, HasSubstr("trajectory land"));
  EXPECT_THAT(show.out, HasSubstr("bounding box"));
  EXPECT_THAT(show.out, HasSubstr("climb"));
  rinskit::test::TempDir dir("trajectory_cli");
  const auto dump = run_cli("trajectory dump harbour > " + (dir / "h.toml"));
  ASSERT_EQ(dump.code, 0) << dump.err;
  const auto again = run_cli("trajectory show " + (dir / "h.toml"));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("trajectory harbour"));
  const auto bad = run_cli("trajectory show no-such");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("harbour"));  // the message lists the built-ins
}

// A perfect IMU on the harbour exit for 10 minutes: simulate, then navigate from the truth's
// first line (its velocity is not zero once moving: here the start is at rest, so check the
// header's start too) with the vertical channel free.
TEST(TrajectoryCli, SimulateThenNavigateFromTheTruth) {
  rinskit::test::TempDir dir("trajectory_cli");
  const auto sim = run_cli("simulate --trajectory harbour --errors perfect --noise off --duration 10min --out " +
                           (dir / "imu.bin") + " --truth " + (dir / "truth.csv") + " --truth-rate 10Hz");
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto nav = run_cli("navigate " + (dir / "imu.bin") + " --init truth --truth " + (dir / "truth.csv") +
                           " --vertical free --summary " + (dir / "nav.json"));
  ASSERT_EQ(nav.code, 0) << nav.err;
  const nlohmann::json j = nlohmann::json::parse(rinskit::test::read_file(dir / "nav.json"));
  // The truth file's shortest round-trip decimals keep the start exact; the navigator's default
  // Earth-term refresh (0.6 m) is the floor here (docs/trajectories.md): well below 1 cm.
  EXPECT_LT(j["max_horizontal_position_error_m"].get<double>(), 1e-2);
  EXPECT_LT(j["max_attitude_error_arcsec"].get<double>(), 1e-2);
}

TEST(TrajectoryCli, BadInputBeforeAnyWork) {
  rinskit::test::TempDir dir("trajectory_cli");
  auto r = run_cli("simulate --trajectory harbour --duration 2h --out " + (dir / "x.csv"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("longer than trajectory harbour"));
  r = run_cli("simulate --trajectory land --heading-isolation --out " + (dir / "x.csv"));  // fan48: outer N
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("heading isolation needs the outer gimbal axis vertical"));
  r = run_cli("simulate --trajectory land --sway-roll 3deg,8s --out " + (dir / "x.csv"));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("sway"));
  r = run_cli("run --trajectory land --duration 10min");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--init truth"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// rinskit run on a moving base: simulate and navigate in one pipeline from the truth, the
// vertical channel free and the Earth terms every update (docs/trajectories.md).
TEST(TrajectoryCli, RunFromTheTruthOnAMovingBase) {
  rinskit::test::TempDir dir("trajectory_cli");
  const auto r = run_cli("run --trajectory land --scheme yuan16 --heading-isolation --errors perfect --noise off"
                         " --init truth --duration 20min --summary " + (dir / "run.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(rinskit::test::read_file(dir / "run.json"));
  const std::string s = j.dump();
  // tests/traj/perfect_imu_test.cpp bounds an hour by 5 mm and 1e-4″; 20 minutes stay below.
  ASSERT_NE(s.find("max_horizontal_position_error_m"), std::string::npos) << s;
  std::function<double(const nlohmann::json&, const char*)> find = [&](const nlohmann::json& x, const char* key) {
    if (x.is_object()) {
      if (x.contains(key)) return x[key].get<double>();
      for (const auto& [k, v] : x.items()) {
        const double d = find(v, key);
        if (d >= 0) return d;
      }
    }
    return -1.0;
  };
  const double horizontal = find(j, "max_horizontal_position_error_m");
  EXPECT_GE(horizontal, 0.0);
  EXPECT_LT(horizontal, 5e-3);
  EXPECT_LT(find(j, "max_attitude_error_arcsec"), 1e-4);
}

// The stretch: GNSS fixes and a body-frame velocity log beside the IMU log.
TEST(TrajectoryCli, GnssAndVelocityLogs) {
  rinskit::test::TempDir dir("trajectory_cli");
  const auto sim = run_cli("simulate --trajectory harbour --duration 300s --errors perfect --noise off --gnss " +
                           (dir / "gnss.csv") + " --gnss-rate 2Hz --gnss-position-noise 2m --gnss-velocity-noise 0.05m/s"
                           " --gnss-outages 100s-150s --gnss-lever-arm 0m,2m,10m --velocity-log " +
                           (dir / "vel.csv"));
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string g = rinskit::test::read_file(dir / "gnss.csv");
  EXPECT_EQ(g.rfind("# rinskit gnss 1\n# lever_arm = 0 2 10 m\n", 0), 0u) << g.substr(0, 200);
  EXPECT_THAT(g, HasSubstr("t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n0,"));
  EXPECT_THAT(g, HasSubstr("\n99.5,"));
  EXPECT_THAT(g, Not(HasSubstr("\n100,")));  // the outage
  EXPECT_THAT(g, HasSubstr("\n150,"));
  EXPECT_THAT(g, HasSubstr("\n300,"));
  const std::string v = rinskit::test::read_file(dir / "vel.csv");
  EXPECT_EQ(v.rfind("# rinskit velocity 1\n", 0), 0u);
  EXPECT_THAT(v, HasSubstr("t [s],v_x [m/s],v_y [m/s],v_z [m/s]\n0,"));
  EXPECT_THAT(v, HasSubstr("\n300,"));
  const auto bad = run_cli("simulate --duration 10s --gnss " + (dir / "x.csv"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("add --trajectory"));
  const auto bad2 = run_cli("simulate --trajectory land --duration 10s --gnss " + (dir / "x.csv") + " --gnss-outages 5s");
  EXPECT_EQ(bad2.code, 1);
  EXPECT_THAT(bad2.err, HasSubstr("--gnss-outages"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.csv"));
}

}  // namespace
