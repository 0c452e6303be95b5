#include "rinskit/io/trajectory_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;
using units::deg;

const char* kStart = "[start]\nlatitude = \"30 deg\"\nlongitude = \"120 deg\"\nspeed = \"5 m/s\"\n";

std::string error_of(const std::string& body) {
  try {
    parse_trajectory(std::string(kStart) + body, "my.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrajectoryFile, ParsesEveryKindWithUnits) {
  const auto tr = parse_trajectory(std::string(kStart) +
                                       "[vehicle]\nmax_speed = \"20 kn\"\n"
                                       "[sea]\nstate = \"calm\"\nheave = [{ amplitude = \"0.5 m\", period = \"9 s\" }]\n"
                                       "[[segment]]\nkind = \"cruise\"\ndistance = \"1 km\"\n"
                                       "[[segment]]\nkind = \"turn\"\nangle = \"-90 deg\"\nradius = \"200 m\"\n"
                                       "[[segment]]\nkind = \"dive\"\nheight = \"10 m\"\nrate = \"0.5 m/s\"\n"
                                       "[[segment]]\nkind = \"decelerate\"\nspeed = \"0 kn\"\nduration = \"1 min\"\n"
                                       "[[segment]]\nkind = \"rest\"\nduration = \"10 s\"\n",
                                   "my.toml");
  const traj::TrajectorySpec& s = tr->spec();
  EXPECT_EQ(s.name, "my");
  EXPECT_NEAR(s.start.position.lat, 30 * deg, 1e-15);
  EXPECT_NEAR(s.limits.max_speed, 20 * 1852.0 / 3600.0, 1e-12);
  ASSERT_EQ(s.segments.size(), 5u);
  EXPECT_NEAR(s.segments[0].distance, 1000.0, 1e-12);
  EXPECT_NEAR(s.segments[1].angle, -90 * deg, 1e-15);
  EXPECT_NEAR(s.segments[2].height, -10.0, 0.0);  // a dive descends
  EXPECT_EQ(s.sea.name, "calm");
  ASSERT_EQ(s.sea.heave.size(), 1u);  // the explicit channel replaces the named state's
  EXPECT_EQ(s.sea.heave[0].amplitude, 0.5);
  EXPECT_EQ(s.sea.roll.size(), 1u);
  EXPECT_NEAR(tr->summaries()[0].t_end, 200.0, 1e-12);
}

TEST(TrajectoryFile, ErrorsNameFileLineAndField) {
  EXPECT_THAT(error_of("[[segment]]\nkind = \"cruise\"\nduration = 60\n"), HasSubstr("my.toml:7: field 'segment[1].duration'"));
  EXPECT_THAT(error_of("[[segment]]\nkind = \"cruise\"\nduration = 60\n"), HasSubstr("no unit"));
  EXPECT_THAT(error_of("[[segment]]\nkind = \"cruise\"\ntime = \"60 s\"\n"),
              HasSubstr("field 'segment[1].time': unknown key"));
  EXPECT_THAT(error_of("[[segment]]\nkind = \"fly\"\n"), HasSubstr("field 'segment[1].kind'"));
  EXPECT_THAT(error_of("[[segment]]\nkind = \"cruise\"\nduration = \"-5 s\"\n"),
              HasSubstr("my.toml:7: field 'segment[1].duration': segment 1: the duration must be > 0"));
  EXPECT_THAT(error_of("[[segment]]\nkind = \"turn\"\nangle = \"90 deg\"\nrate = \"1 deg/s\"\nradius = \"100 m\"\n"),
              HasSubstr("not both"));
  EXPECT_THAT(error_of("[vehicle]\nmax_turn_rate = \"2 deg/s\"\n[[segment]]\nkind = \"cruise\"\nduration = \"1 s\"\n"
                       "[[segment]]\nkind = \"turn\"\nangle = \"90 deg\"\nrate = \"3 deg/s\"\n"),
              HasSubstr("my.toml:13: field 'segment[2].rate'"));
  EXPECT_THAT(error_of("[vehicle]\nmax_acceleration = \"0.1 m/s^2\"\n[[segment]]\nkind = \"accelerate\"\n"
                       "speed = \"10 m/s\"\nduration = \"10 s\"\n"),
              HasSubstr("max_acceleration"));
  EXPECT_THAT(error_of("[sea]\nstate = \"stormy\"\n[[segment]]\nkind = \"cruise\"\nduration = \"1 s\"\n"),
              HasSubstr("field 'sea.state': unknown sea state 'stormy'"));
  EXPECT_THAT(error_of(""), HasSubstr("at least one segment"));
  try {
    parse_trajectory("bank = \"steep\"\n" + std::string(kStart) + "[[segment]]\nkind = \"cruise\"\nduration = \"1 s\"\n",
                     "b.toml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.toml:1: field 'bank': expected \"none\" or \"coordinated\""));
  }
  EXPECT_TRUE(parse_trajectory("bank = \"coordinated\"\n" + std::string(kStart) +
                                   "[[segment]]\nkind = \"cruise\"\nduration = \"1 s\"\n",
                               "b.toml")
                  ->spec()
                  .coordinated_bank);
  EXPECT_THAT(error_of("[[segment]]\nkind = \"climb\"\nheight = \"-5 m\"\nrate = \"1 m/s\"\n"), HasSubstr("dive"));
}

TEST(TrajectoryFile, CrossingAPoleNamesTheSegment) {
  const std::string text =
      "[start]\nlatitude = \"89.8 deg\"\nlongitude = \"0 deg\"\nspeed = \"20 m/s\"\n"
      "[[segment]]\nkind = \"cruise\"\nduration = \"1 s\"\n[[segment]]\nkind = \"cruise\"\nduration = \"2 h\"\n";
  try {
    parse_trajectory(text, "polar.toml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("polar.toml:8: field 'segment[2].latitude'"));
    EXPECT_THAT(e.what(), HasSubstr("pole"));
  }
  EXPECT_THROW(parse_trajectory("[start]\nlatitude = \"89.95 deg\"\nlongitude = \"0 deg\"\n[[segment]]\nkind = \"rest\"\n"
                                "duration = \"1 s\"\n",
                                "p.toml"),
               InputError);
}

TEST(TrajectoryFile, BuiltinsLoadWithTheirStatedDurations) {
  const auto names = builtin_trajectory_names();
  EXPECT_EQ(names, (std::vector<std::string>{"harbour", "land", "ocean-3d"}));
  EXPECT_GE(load_trajectory("harbour")->duration(), 3600.0);
  EXPECT_GE(load_trajectory("land")->duration(), 3600.0);
  EXPECT_NEAR(load_trajectory("ocean-3d")->duration(), 3 * 86400.0, 600.0);
  // dump gives text that loads back to the same trajectory.
  const auto again = parse_trajectory(trajectory_text("land"), "land.toml");
  EXPECT_EQ(again->duration(), load_trajectory("land")->duration());
  EXPECT_THROW(load_trajectory("no-such-trajectory"), InputError);
}

}  // namespace
}  // namespace rinskit::io
