#include "rinskit/analysis/record_inspection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::analysis {
namespace {

using rotation::AxisKind;
using units::deg;

constexpr double kDt = 0.01;

rotation::Step step(AxisKind kind, double angle) {
  rotation::Step s;
  s.axis = {kind, 0, +1};
  s.angle = angle;
  s.rate = 20.0 * deg;
  s.acceleration = 20.0 * deg;
  s.dwell = 5.0;
  return s;
}

// Inner axis p x, outer axis b z (U); six 90° moves of 5.5 s with 5-s dwells after a 10-s
// static start: 73 s. An outer move's axis in p depends only on the inner angle, so deleting or
// reversing an outer move leaves every later move's expected rotation in p as it was.
rotation::Scheme six_moves() {
  rotation::Scheme s;
  s.name = "six";
  s.turntable.inner_axis_p = Vec3::UnitX();
  s.turntable.outer_axis_b = Vec3::UnitZ();
  s.steps = {step(AxisKind::kInner, 90 * deg),  step(AxisKind::kOuter, 90 * deg),
             step(AxisKind::kInner, 90 * deg),  step(AxisKind::kOuter, -90 * deg),
             step(AxisKind::kInner, -90 * deg), step(AxisKind::kOuter, 90 * deg)};
  s.start_after = 10.0;
  return s;
}

// A navigation-grade IMU's noise (explicit seed), so that the medians and MADs are those of a
// real record and not of identical values.
std::vector<imu::ImuSample> simulate(const rotation::Scheme& s, double seconds) {
  imu::BaseMotion b;
  b.position = {34.0 * deg, 108.9 * deg, 380.0};
  b.heading = 30.0 * deg;
  imu::ImuErrorModel e = imu::perfect_imu();
  e.gyro.angle_random_walk = Vec3::Constant(0.002 * units::deg_per_sqrt_h);
  e.accel.velocity_random_walk = Vec3::Constant(5.0 * units::ug_per_sqrt_hz);
  imu::SimulatorOptions so;
  so.dt = kDt;
  so.seed = 20261220;
  imu::ImuSimulator sim(imu::RinsScenario(b, s), e, so);
  std::vector<imu::ImuSample> out(static_cast<size_t>(std::llround(seconds / kDt)));
  sim.next(out.data(), out.size());
  return out;
}

RecordInspection inspect(const std::vector<imu::ImuSample>& rec, const rotation::Scheme* scheme = nullptr,
                         bool explicit_time = true) {
  RecordInspector ins(kDt, explicit_time);
  for (const imu::ImuSample& s : rec) ins.push(s);
  if (!scheme) return ins.finish();
  const rotation::TurntableMotion tm(*scheme);
  return ins.finish(&tm);
}

TEST(RecordInspection, ASoundRecordOfTheSchemeHasNoFindingsAndEveryMoveMatched) {
  const rotation::Scheme s = six_moves();
  const RecordInspection r = inspect(simulate(s, 73.0), &s);
  EXPECT_TRUE(r.sound());
  EXPECT_EQ(r.samples, 7300);
  EXPECT_NEAR(r.duration(), 73.0, 1e-9);
  EXPECT_EQ(r.gaps + r.repeated + r.backward, 0);
  EXPECT_TRUE(r.saturation.empty());
  EXPECT_EQ(r.spike_count, 0);
  ASSERT_EQ(r.motion.turns.size(), 6u);
  EXPECT_EQ(r.matched, 6);
  ASSERT_EQ(r.moves.size(), 6u);
  for (const MoveCheck& m : r.moves) {
    EXPECT_EQ(m.status, MoveCheck::Status::kMatched) << m.what;
    EXPECT_LT(m.axis_error, 0.1 * deg);
    EXPECT_LT(std::abs(m.angle_error), 0.1 * deg);  // the Earth's 15°/h over 5.5 s: 0.02°
  }
  // The dwells: 5 s each (the last ends with the record, so it is not compared).
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(r.moves[static_cast<size_t>(i)].dwell_found, 5.0, 0.3) << i;
  EXPECT_FALSE(r.moves.back().dwell_known);
  EXPECT_NEAR(r.peak_rate.maxCoeff(), 20.0 * deg, 0.1 * deg);
}

TEST(RecordInspection, FindsInjectedGapsRepeatedAndBackwardTimeStamps) {
  std::vector<imu::ImuSample> rec = simulate(six_moves(), 73.0);
  rec.erase(rec.begin() + 500, rec.begin() + 503);  // records 501-503 lost: a 0.04-s step
  rec[1000].t = rec[999].t;                         // a repeated stamp
  std::swap(rec[2000].t, rec[2001].t);              // two stamps out of order
  const RecordInspection r = inspect(rec);
  EXPECT_FALSE(r.sound());
  // The lost records, and the swapped pair's first step (2 dt); the stamp after the repeated one
  // is judged from the last good stamp (2 records, 2 dt on): no gap.
  EXPECT_EQ(r.gaps, 2);
  EXPECT_EQ(r.repeated, 1);
  EXPECT_EQ(r.backward, 1);
  ASSERT_GE(r.time_faults.size(), 3u);
  EXPECT_EQ(r.time_faults[0].kind, TimeFault::Kind::kGap);
  EXPECT_EQ(r.time_faults[0].record, 501);
  EXPECT_NEAR(r.time_faults[0].step, 0.04, 1e-9);
  EXPECT_NEAR(r.time_faults[0].missing, 3.0, 1e-9);
  EXPECT_EQ(r.time_faults[1].kind, TimeFault::Kind::kRepeated);
  EXPECT_EQ(r.time_faults[1].record, 1001);
  ASSERT_EQ(r.time_faults.size(), 4u);
  EXPECT_EQ(r.time_faults[2].kind, TimeFault::Kind::kGap);
  EXPECT_EQ(r.time_faults[2].record, 2001);
  EXPECT_EQ(r.time_faults[3].kind, TimeFault::Kind::kBackward);
  EXPECT_EQ(r.time_faults[3].record, 2002);
  // With implicit time (PSINS .imu) the stamps are the reader's own: nothing is checked.
  const RecordInspection im = inspect(rec, nullptr, false);
  EXPECT_FALSE(im.explicit_time);
  EXPECT_EQ(im.gaps + im.repeated + im.backward, 0);
}

TEST(RecordInspection, FindsAnInjectedSpikeAtRestAndNotTheTurnsAsSpikes) {
  std::vector<imu::ImuSample> rec = simulate(six_moves(), 73.0);
  rec[300].dtheta.y() += 30.0 * deg * kDt;  // 30°/s for one sample at t = 3 s (rest)
  rec[4800].dv.z() += 20.0 * kDt;           // 20 m/s² at t = 48 s (a dwell)
  const RecordInspection r = inspect(rec);
  EXPECT_EQ(r.spike_count, 2);
  ASSERT_EQ(r.spikes.size(), 2u);
  EXPECT_EQ(r.spikes[0].channel, 1);
  EXPECT_EQ(r.spikes[0].record, 301);
  EXPECT_NEAR(r.spikes[0].value, 30.0 * deg, 0.01 * deg);
  EXPECT_EQ(r.spikes[1].channel, 5);
  EXPECT_EQ(r.spikes[1].record, 4801);
  EXPECT_FALSE(r.sound());
  // A spike smaller than the floor (4°/s, under 5°/s) is not one: a shaking vehicle reaches 1°/s.
  std::vector<imu::ImuSample> small = simulate(six_moves(), 73.0);
  small[300].dtheta.y() += 4.0 * deg * kDt;
  EXPECT_EQ(inspect(small).spike_count, 0);
}

TEST(RecordInspection, FindsAnInjectedSaturation) {
  std::vector<imu::ImuSample> rec = simulate(six_moves(), 73.0);
  // Accelerometer x clipped at 5 g for 0.2 s during the static start (a shock it cannot measure).
  const double clip = 5.0 * 9.8 * kDt;
  for (size_t k = 400; k < 420; ++k) rec[k].dv.x() = clip;
  const RecordInspection r = inspect(rec);
  ASSERT_EQ(r.saturation.size(), 1u);
  EXPECT_EQ(r.saturation[0].channel, 3);
  EXPECT_EQ(r.saturation[0].first_record, 401);
  EXPECT_EQ(r.saturation[0].length, 20);
  EXPECT_NEAR(r.saturation[0].value, 49.0, 1e-9);
  EXPECT_EQ(r.saturated_samples, 20);
  // The held samples are the saturation's, not spikes.
  EXPECT_EQ(r.spike_count, 0);
  EXPECT_FALSE(r.sound());
  // Four held samples are fewer than the run that counts (5).
  std::vector<imu::ImuSample> short_run = simulate(six_moves(), 73.0);
  for (size_t k = 400; k < 404; ++k) short_run[k].dv.x() = clip;
  EXPECT_TRUE(inspect(short_run).saturation.empty());
}

TEST(RecordInspection, FindsAMissingMoveAndContinues) {
  const rotation::Scheme told = six_moves();
  rotation::Scheme ran = told;
  ran.steps.erase(ran.steps.begin() + 3);  // the turntable skipped step 4 (−90° outer)
  // 62.5 s: the five moves made, and 5 s of rest after the last (no room for another).
  const RecordInspection r = inspect(simulate(ran, 62.5), &told);
  ASSERT_EQ(r.motion.turns.size(), 5u);
  EXPECT_EQ(r.missing, 1);
  EXPECT_EQ(r.matched, 5);  // steps 1-3, 5 and 6
  ASSERT_GE(r.moves.size(), 6u);
  EXPECT_EQ(r.moves[3].status, MoveCheck::Status::kMissing);
  EXPECT_EQ(r.moves[3].step, 3);
  EXPECT_EQ(r.moves[4].step, 4);
  EXPECT_EQ(r.moves[4].turn, 3);
  EXPECT_FALSE(r.sound());
}

TEST(RecordInspection, FindsAReversedMove) {
  const rotation::Scheme told = six_moves();
  rotation::Scheme ran = told;
  ran.steps[1].angle = -ran.steps[1].angle;  // step 2 turned the other way
  const RecordInspection r = inspect(simulate(ran, 73.0), &told);
  ASSERT_EQ(r.moves.size(), 6u);
  EXPECT_EQ(r.wrong, 1);
  EXPECT_EQ(r.matched, 5);
  const MoveCheck& m = r.moves[1];
  EXPECT_EQ(m.status, MoveCheck::Status::kWrong);
  EXPECT_TRUE(m.reversed);
  EXPECT_NEAR(m.axis_error, 180.0 * deg, 0.2 * deg);
  EXPECT_NE(m.what.find("reversed"), std::string::npos);
}

TEST(RecordInspection, AHalfTurnMatchesEitherWay) {
  // π about a and π about −a are one rotation: a half turn the other way cannot be told apart.
  rotation::Scheme told = six_moves();
  told.steps[4].angle = 180.0 * deg;  // 10 s of turning instead of 5.5 s: 77.5 s
  rotation::Scheme ran = told;
  ran.steps[4].angle = -180.0 * deg;
  const RecordInspection r = inspect(simulate(ran, 77.5), &told);
  EXPECT_EQ(r.matched, 6);
  ASSERT_EQ(r.moves.size(), 6u);
  EXPECT_FALSE(r.moves[4].reversed);
  EXPECT_LT(r.moves[4].axis_error, 0.1 * deg);
}

TEST(RecordInspection, FindsAWrongAngleAndAWrongDwell) {
  const rotation::Scheme told = six_moves();
  rotation::Scheme ran = told;
  ran.steps[2].angle = 80.0 * deg;  // step 3 stops 10° short
  ran.steps[0].dwell = 8.0;         // step 1 dwells 8 s instead of 5 s
  const RecordInspection r = inspect(simulate(ran, 76.0), &told);
  ASSERT_GE(r.moves.size(), 3u);
  EXPECT_EQ(r.moves[0].status, MoveCheck::Status::kWrong);
  EXPECT_NEAR(r.moves[0].dwell_found - r.moves[0].dwell_expected, 3.0, 0.3);
  EXPECT_NE(r.moves[0].what.find("dwell"), std::string::npos);
  EXPECT_EQ(r.moves[2].status, MoveCheck::Status::kWrong);
  EXPECT_NEAR(r.moves[2].angle_error, -10.0 * deg, 0.1 * deg);
}

TEST(RecordInspection, MovesMissingAtTheEndAreThoseTheRecordHadTimeFor) {
  const rotation::Scheme s = six_moves();
  // 52 s: moves 1-4 end by 52 s; the record ends 5 s into move 4's dwell: 5 and 6 not expected.
  const RecordInspection short_rec = inspect(simulate(s, 52.0), &s);
  EXPECT_EQ(short_rec.matched, 4);
  EXPECT_EQ(short_rec.missing, 0);
  // With 20 s more at rest, moves 5 and 6 (5 s dwell + 5.5 s of turning each) had time.
  std::vector<imu::ImuSample> rec = simulate(s, 52.0);
  imu::ImuSample last = rec.back();
  for (int k = 0; k < 2000; ++k) {
    last.t += kDt;
    last.index += 1;
    rec.push_back(last);  // held: the noise repeats, at rest (Earth rate only)
  }
  const RecordInspection r = inspect(rec, &s);
  EXPECT_EQ(r.missing, 2);  // moves 5 and 6 fit into 20 s more
}

TEST(RecordInspection, RejectsBadOptions) {
  InspectionOptions o;
  EXPECT_TRUE(o.invalid_reason().empty());
  o.gap_factor = 1.0;
  EXPECT_FALSE(o.invalid_reason().empty());
  EXPECT_THROW(RecordInspector(kDt, true, o), std::invalid_argument);
  EXPECT_THROW(RecordInspector(0.0, true), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::analysis
