#include "rinskit/imu/rest_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "imu_test_support.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::imu {
namespace {

using units::deg;

// Samples of a perfect IMU (no errors, no noise) on a base, for `seconds`.
std::vector<ImuSample> simulate(const BaseMotion& base, const rotation::Scheme& scheme, double seconds,
                                double dt = 0.01) {
  RinsScenario sc(base, scheme);
  SimulatorOptions so;
  so.dt = dt;
  so.noise = false;
  ImuSimulator sim(sc, perfect_imu(), so);
  std::vector<ImuSample> out(static_cast<size_t>(std::llround(seconds / dt)));
  sim.next(out.data(), out.size());
  return out;
}

// Three moves after a 30-s static start: +90° inner, −90° outer, +180° inner, each at 10°/s
// with 10°/s² (10 s, 10 s and 19 s of turning), with 10-s dwells. Inner axis p x, outer b z.
rotation::Scheme three_moves() {
  using rotation::AxisKind;
  auto st = [](AxisKind kind, int sign, double angle) {
    return test::make_step({kind, 0, sign}, angle, 10.0 * deg, 10.0 * deg, 10.0);
  };
  rotation::Scheme s =
      test::make_scheme({st(AxisKind::kInner, +1, 90.0 * deg), st(AxisKind::kOuter, -1, 90.0 * deg),
                         st(AxisKind::kInner, +1, 180.0 * deg)},
                        Vec3::UnitZ());
  s.start_after = 30.0;
  return s;
}

// The edges are found to one step (0.05 s) plus the time a 10°/s² ramp takes to turn the edge
// angle (√(2·0.02°/10°/s²) = 0.06 s).
constexpr double kEdgeTol = 0.15;
// The turn's rotation holds the Earth's rotation over the turn (15°/h × 19 s = 0.08°).
constexpr double kAngleTol = 0.1 * deg;

TEST(RestDetector, FindsTheTurnsOfASchemeWithTheirTimesAxesAndAngles) {
  // The scheme repeats from t = 99 s (its period ends with the third move's dwell): 98 s.
  const std::vector<ImuSample> rec = simulate(test::site(), three_moves(), 98.0);
  const MotionSegments m = segment_motion(rec, 0.01);
  ASSERT_EQ(m.turns.size(), 3u);
  ASSERT_EQ(m.rests.size(), 4u);
  EXPECT_TRUE(m.starts_at_rest());
  EXPECT_NEAR(m.initial_rest_end(), 30.0, kEdgeTol);
  const double starts[] = {30.0, 50.0, 70.0}, ends[] = {40.0, 60.0, 89.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.turns[i].start, starts[i], kEdgeTol) << "turn " << i;
    EXPECT_NEAR(m.turns[i].end, ends[i], kEdgeTol) << "turn " << i;
    EXPECT_NEAR(m.rests[i].end, m.turns[i].start, 1e-12);
    EXPECT_NEAR(m.rests[i + 1].start, m.turns[i].end, 1e-12);
  }
  EXPECT_NEAR(m.rests.front().start, 0.0, 1e-12);
  EXPECT_NEAR(m.rests.back().end, 98.0, 1e-9);
}

TEST(RestDetector, GivesTheRotationVectorInTheImuFrameAtTheTurnStart) {
  // Inner axis along p x, outer along b z: +90° inner, then +90° outer (about b z, which after
  // the first move is along p −y... expressed in p at the second move's start).
  using rotation::AxisKind;
  rotation::Scheme s = test::make_scheme(
      {test::make_step({AxisKind::kInner, 0, +1}, 90.0 * deg, 10.0 * deg, 10.0 * deg, 10.0),
       test::make_step({AxisKind::kOuter, 0, -1}, 90.0 * deg, 10.0 * deg, 10.0 * deg, 10.0)},
      Vec3::UnitZ());
  s.start_after = 20.0;
  const MotionSegments m = segment_motion(simulate(test::site(), s, 59.0), 0.01);  // repeats at 60 s
  ASSERT_EQ(m.turns.size(), 2u);
  EXPECT_LT((m.turns[0].rotation_p - Vec3(90.0 * deg, 0, 0)).norm(), kAngleTol);
  // After +90° about p x, b z (= p z at zero angles) is p −y: −90° about b z = +90° about p y.
  const rotation::TurntableMotion tm(s);
  const Vec3 expected = tm.steps()[1].axis_p * tm.steps()[1].step.angle;
  EXPECT_LT((m.turns[1].rotation_p - expected).norm(), kAngleTol) << m.turns[1].rotation_p.transpose();
  EXPECT_NEAR(std::abs(expected.y()), 90.0 * deg, 1e-9);
}

TEST(RestDetector, AcceptsAShakingBaseThatDoesNotTurn) {
  // Sway of 0.2° in pitch (3 s), 0.15° in roll (1.7 s), 0.1° in heading (5 s): peak rates of
  // 0.42, 0.55 and 0.13°/s, which an instantaneous-rate test calls turning, but a net angle
  // over any second of at most 0.4° + 0.3° + 0.2°.
  BaseMotion b = test::site();
  b.sway_pitch = {0.2 * deg, 3.0, 0.0};
  b.sway_roll = {0.15 * deg, 1.7, 1.0};
  b.sway_heading = {0.1 * deg, 5.0, 2.0};
  const MotionSegments m = segment_motion(simulate(b, test::make_scheme({}), 120.0), 0.01);
  EXPECT_TRUE(m.turns.empty());
  ASSERT_EQ(m.rests.size(), 1u);
  EXPECT_NEAR(m.rests[0].duration(), 120.0, 1e-9);
}

TEST(RestDetector, CallsASwayOfDegreesTurning) {
  // The threshold is not a free pass: a 2° sway swings 4° within a window.
  BaseMotion b = test::site();
  b.sway_heading = {2.0 * deg, 4.0, 0.0};
  const MotionSegments m = segment_motion(simulate(b, test::make_scheme({}), 30.0), 0.01);
  EXPECT_FALSE(m.turns.empty());
}

TEST(RestDetector, SaysWhenTheRecordStartsTurning) {
  rotation::Scheme s = three_moves();
  s.start_after = 0.0;
  const MotionSegments m = segment_motion(simulate(test::site(), s, 25.0), 0.01);
  // The ramp turns 0.0125° in its first 0.05 s: at most one step counts as rest.
  EXPECT_LT(m.initial_rest_end(), 0.06);
  ASSERT_FALSE(m.turns.empty());
  EXPECT_LT(m.turns[0].start, 0.06);
}

TEST(RestDetector, StreamsTheSameAsABuffer) {
  const std::vector<ImuSample> rec = simulate(test::site(), three_moves(), 60.0);
  RestDetector d(0.01);
  for (size_t i = 0; i < rec.size(); ++i) {
    d.push(rec[i]);
    if (i == 5500) {
      // Part-way, inside the second move: the first move and the start of the second.
      const MotionSegments p = d.segments();
      ASSERT_EQ(p.turns.size(), 2u);
      EXPECT_NEAR(p.turns[0].end, 40.0, kEdgeTol);
    }
  }
  const MotionSegments a = d.segments(), b = segment_motion(rec, 0.01);
  ASSERT_EQ(a.turns.size(), b.turns.size());
  for (size_t i = 0; i < a.turns.size(); ++i) EXPECT_EQ(a.turns[i].start, b.turns[i].start);
}

TEST(RestDetector, RejectsBadOptions) {
  RestDetectorOptions o;
  EXPECT_TRUE(o.invalid_reason().empty());
  o.edge_angle = 2.0 * o.turn_angle;
  EXPECT_NE(o.invalid_reason().find("edge angle"), std::string::npos);
  o = {};
  o.window = 0.0;
  EXPECT_NE(o.invalid_reason().find("window"), std::string::npos);
  EXPECT_THROW(RestDetector(0.01, o), std::invalid_argument);
  EXPECT_THROW(RestDetector(0.0), std::invalid_argument);
}

// ---- The shipped records ------------------------------------------------------------------

std::vector<ImuSample> read_all(const std::string& rel, double* dt) {
  auto rd = io::open_imu_log(std::string(RINSKIT_SOURCE_DIR) + "/" + rel);
  *dt = rd->header().dt;
  std::vector<ImuSample> out;
  ImuSample s;
  while (rd->next(s)) out.push_back(s);
  return out;
}

TEST(RestDetector, TheLaserGyroRecordShakesButNeverTurns) {
  // 31 min on a standing vehicle: peak rates 1°/s, net angles up to 0.27° over 1-10 s.
  double dt = 0.0;
  const std::vector<ImuSample> rec = read_all("data/recordings/lasergyro.imu", &dt);
  const MotionSegments m = segment_motion(rec, dt);
  EXPECT_TRUE(m.turns.empty());
  ASSERT_EQ(m.rests.size(), 1u);
  EXPECT_GT(m.rests[0].duration(), 1840.0);
  // With the threshold at a quarter of its value, the shake is found: the margin is real.
  RestDetectorOptions tight;
  tight.turn_angle = 0.25 * deg;
  EXPECT_FALSE(segment_motion(rec, dt, tight).turns.empty());
}

TEST(RestDetector, TheFan48RecordRests62sThenTurns48Times) {
  double dt = 0.0;
  const std::vector<ImuSample> rec = read_all("data/recordings/psins-fan48/imu.bin", &dt);
  const MotionSegments m = segment_motion(rec, dt);
  // PSINS's smoothing starts each 9-s rotation about 0.5 s early (its rate is 0.1°/s at 61.6 s).
  EXPECT_NEAR(m.initial_rest_end(), 61.7, 0.3);
  ASSERT_EQ(m.turns.size(), 48u);
  for (const Turn& t : m.turns) {
    EXPECT_NEAR(t.angle(), 90.0 * deg, 0.1 * deg);
    // One IMU axis each (fan48 turns about IMU-frame axes).
    EXPECT_NEAR(t.rotation_p.cwiseAbs().maxCoeff(), 90.0 * deg, 0.1 * deg);
    EXPECT_NEAR(t.duration(), 10.0, 1.5);
  }
}

}  // namespace
}  // namespace rinskit::imu
