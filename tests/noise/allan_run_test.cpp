// Tests of src/pipeline/allan_run.cpp (the `rinskit allan` pipeline: JSON, CSV, error-model file).
#include "rinskit/pipeline/allan_run.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "synthetic.hpp"

namespace rinskit::pipeline {
namespace {

using noise::test::Injected;
using noise::test::Synthetic;
using ::testing::HasSubstr;

// Samples from a generator, with an optional turn: a rate of `turn_rate` about z from sample
// turn_from for turn_count samples.
class GeneratedSource : public imu::SampleSource {
 public:
  GeneratedSource(Synthetic s, double dt, std::int64_t n) : s_(std::move(s)), dt_(dt), n_(n) {}
  std::int64_t turn_from = -1, turn_count = 0;
  double turn_rate = 0.0;
  bool next(imu::ImuSample& out) override {
    if (k_ >= n_) return false;
    ++k_;
    const auto x = s_.next();
    out.index = k_;
    out.t = static_cast<double>(k_) * dt_;
    out.dtheta = Vec3(x[0], x[1], x[2]);
    out.dv = Vec3(x[3], x[4], x[5]);
    if (k_ >= turn_from && k_ < turn_from + turn_count) out.dtheta.z() += turn_rate * dt_;
    return true;
  }

 private:
  Synthetic s_;
  double dt_;
  std::int64_t n_, k_ = 0;
};

const double kN = 0.002 * units::deg_per_sqrt_h, kV = 5.0 * units::ug_per_sqrt_hz;

AllanAnalysis white_run(std::int64_t n, AllanRequest req = {}) {
  GeneratedSource src(Synthetic(noise::test::all_channels({kN}, {kV}), 0.01, 31), 0.01, n);
  return analyse_allan(src, 0.01, req, "synthetic");
}

TEST(AllanRun, JsonHasTheSchemaKeysAndUnits) {
  const AllanAnalysis a = white_run(100000);
  const Json j = allan_json(a);
  EXPECT_EQ(j["schema"], "rinskit.allan/1");
  ASSERT_TRUE(j["tau_s"].is_array());
  const std::size_t T = j["tau_s"].size();
  EXPECT_GE(T, 20u);
  EXPECT_NEAR(j["tau_s"].back().get<double>(), 1000.0 * 0.01 * 10, 150.0);  // ≤ a tenth of 1000 s
  for (const char* ch : {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"}) {
    const Json& c = j[ch];
    EXPECT_EQ(c["adev"].size(), T);
    EXPECT_EQ(c["adev_low"].size(), T);
    EXPECT_EQ(c["adev_high"].size(), T);
    ASSERT_TRUE(c["fit"].is_object());
    for (const char* k : {"quantization", "bias_instability", "rrw", "rate_ramp"}) EXPECT_TRUE(c["fit"].contains(k));
  }
  EXPECT_EQ(j["gyro_x"]["unit"], "deg/h");
  EXPECT_EQ(j["accel_x"]["unit"], "ug");
  // ARW in deg/sqrt(h): σ(1 s) [deg/h] / 60 is N.
  const Json& arw = j["gyro_x"]["fit"]["arw"];
  ASSERT_FALSE(arw.is_null());
  EXPECT_EQ(arw["unit"], "deg/sqrt(h)");
  EXPECT_NEAR(arw["value"].get<double>(), 0.002, 0.0001);
  EXPECT_EQ(j["accel_x"]["fit"]["vrw"]["unit"], "ug/sqrt(Hz)");
  EXPECT_NEAR(j["accel_x"]["fit"]["vrw"]["value"].get<double>(), 5.0, 0.25);
  // 1000 s of white noise identifies no rate random walk: null, with the reason beside it.
  EXPECT_TRUE(j["gyro_x"]["fit"]["rrw"].is_null());
  EXPECT_THAT(j["gyro_x"]["fit_notes"]["rrw"].get<std::string>(), HasSubstr("longer record"));
  // No NaN anywhere: every number is finite.
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
}

TEST(AllanRun, ErrorModelFileParsesBack) {
  const AllanAnalysis a = white_run(100000);
  const std::string text = allan_error_model_text(a);
  const imu::ImuErrorModel m = io::parse_error_model(text, "noise.toml");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m.gyro.angle_random_walk(k), a.fit[k].terms[noise::kRandomWalk].value, 1e-4 * kN);
    EXPECT_NEAR(m.accel.velocity_random_walk(k), a.fit[3 + k].terms[noise::kRandomWalk].value, 1e-4 * kV);
  }
  EXPECT_TRUE(m.gyro.bias.isZero(0.0));
  EXPECT_TRUE(m.gyro.rate_random_walk.isZero(0.0));
  EXPECT_THAT(text, HasSubstr("# gyro_x rrw: not identifiable"));
}

TEST(AllanRun, CsvHasOneRowPerTau) {
  const AllanAnalysis a = white_run(20000);
  const std::string csv = allan_csv(a);
  EXPECT_THAT(csv, ::testing::StartsWith("tau_s,gyro_x_deg_h,gyro_x_low_deg_h,gyro_x_high_deg_h"));
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), a.deviation.tau.size() + 1);
}

TEST(AllanRun, TurningRecordIsRefusedNamingWhere) {
  GeneratedSource src(Synthetic(noise::test::all_channels({kN}, {kV}), 0.01, 32), 0.01, 50000);
  src.turn_from = 20001;
  src.turn_count = 1000;
  src.turn_rate = 9.0 * units::deg;
  try {
    (void)analyse_allan(src, 0.01, AllanRequest{}, "turning.bin");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("turning.bin"));
    EXPECT_THAT(e.what(), HasSubstr("turns at t = 200.000 s"));
    EXPECT_THAT(e.what(), HasSubstr("--start and --length"));
  }
  // Its rest interval before the turn is analysed.
  GeneratedSource again(Synthetic(noise::test::all_channels({kN}, {kV}), 0.01, 32), 0.01, 50000);
  again.turn_from = 20001;
  again.turn_count = 1000;
  again.turn_rate = 9.0 * units::deg;
  AllanRequest r;
  r.length = 199.0;
  const AllanAnalysis a = analyse_allan(again, 0.01, r, "turning.bin");
  EXPECT_EQ(a.deviation.samples, 19900);
}

// With rest_only, the rest intervals either side of a turn are pooled; the turn and a window on
// each side are left out, and the white noise's ARW comes back.
TEST(AllanRun, RestOnlyPoolsTheIntervalsAroundATurn) {
  GeneratedSource src(Synthetic(noise::test::all_channels({kN}, {kV}), 0.01, 33), 0.01, 100000);
  src.turn_from = 40001;  // t = 400 s to 410 s
  src.turn_count = 1000;
  src.turn_rate = 9.0 * units::deg;
  AllanRequest r;
  r.rest_only = true;
  const AllanAnalysis a = analyse_allan(src, 0.01, r, "turning.bin");
  ASSERT_EQ(a.intervals.size(), 2u);
  EXPECT_NEAR(a.intervals[0].first, 0.0, 1e-9);
  EXPECT_NEAR(a.intervals[0].second, 399.0, 1e-9);   // to the window before the turn
  EXPECT_NEAR(a.intervals[1].first, 411.0, 1e-9);    // from the window after it
  EXPECT_NEAR(a.intervals[1].second, 589.0, 1e-9);
  EXPECT_EQ(a.deviation.samples, 39900 + 58900);
  EXPECT_EQ(a.deviation.segments.size(), 2u);
  // τ up to a tenth of the longer interval.
  EXPECT_LE(a.deviation.tau.back(), 58.9);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(a.fit[ch].terms[noise::kRandomWalk].value, kN, 0.05 * kN);
  for (int ch = 3; ch < 6; ++ch) EXPECT_NEAR(a.fit[ch].terms[noise::kRandomWalk].value, kV, 0.05 * kV);
  const Json j = allan_json(a);
  EXPECT_EQ(j["rest_intervals"].size(), 2u);
  EXPECT_EQ(j["request"]["rest_only"], true);
}

TEST(AllanRun, RestIntervalTooShortForTheTausIsAnError) {
  AllanRequest r;
  r.start = 10.0;
  r.length = 0.3;  // 30 samples
  try {
    (void)white_run(5000, r);
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("synthetic"));
    EXPECT_THAT(e.what(), HasSubstr("too short: 30 samples"));
  }
  r.start = 1000.0;
  EXPECT_THROW((void)white_run(5000, r), io::InputError);
}

TEST(AllanRun, NanSampleIsAnErrorNamingIt) {
  class NanSource : public imu::SampleSource {
   public:
    bool next(imu::ImuSample& out) override {
      if (k_ >= 500) return false;
      ++k_;
      out.index = k_;
      out.t = 0.01 * static_cast<double>(k_);
      out.dtheta = Vec3::Constant(1e-7 * static_cast<double>(k_ % 7));
      out.dv = Vec3::Zero();
      if (k_ == 300) out.dv.y() = std::nan("");
      return true;
    }
    std::int64_t k_ = 0;
  } src;
  try {
    (void)analyse_allan(src, 0.01, AllanRequest{}, "nan.csv");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nan.csv"));
    EXPECT_THAT(e.what(), HasSubstr("sample 300"));
  }
}

TEST(AllanRun, RequestRoundTripsThroughJson) {
  AllanRequest r;
  r.allan.kind = noise::AllanKind::kHadamard;
  r.allan.points_per_decade = 7;
  r.start = 12.5;
  r.length = 600.0;
  r.rest_threshold = 2.0 * units::deg;
  r.fit.dominance = 0.6;
  const Json j = allan_request_json(r);
  EXPECT_EQ(j["rest_threshold_deg_s"].get<double>(), 2.0);
  const AllanRequest back = allan_request_from_json(j, "req.json");
  EXPECT_EQ(back.allan.kind, noise::AllanKind::kHadamard);
  EXPECT_EQ(back.allan.points_per_decade, 7);
  EXPECT_EQ(back.start, 12.5);
  EXPECT_EQ(back.length, 600.0);
  EXPECT_DOUBLE_EQ(back.rest_threshold, 2.0 * units::deg);
  EXPECT_EQ(back.fit.dominance, 0.6);
  EXPECT_EQ(allan_request_json(back), j);
  try {
    (void)allan_request_from_json(Json{{"length", 3}}, "req.json");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("req.json"));
    EXPECT_THAT(e.what(), HasSubstr("field 'length': unknown key"));
  }
  EXPECT_THROW((void)allan_request_from_json(Json{{"points_per_decade", 0}}, "req.json"), io::InputError);
  EXPECT_THROW((void)allan_request_from_json(Json{{"kind", "total"}}, "req.json"), io::InputError);
  // The result carries its request.
  EXPECT_EQ(allan_json(white_run(2000))["request"]["kind"], "overlapping");
}

// The shipped laser-gyro recording (31 min at 100 Hz, at rest with disturbances).
TEST(AllanRun, LaserGyroRecording) {
  const AllanAnalysis a = analyse_allan_log(std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/lasergyro.imu", AllanRequest{});
  EXPECT_NEAR(a.deviation.dt, 0.01, 1e-12);
  EXPECT_GT(a.duration, 1800.0);
  EXPECT_LE(a.deviation.tau.back(), 0.1 * a.duration);
  const Json j = allan_json(a);
  // The mean gyro output is the Earth's rate, about 14.9 deg/h in magnitude.
  const double wx = j["gyro_x"]["mean"], wy = j["gyro_y"]["mean"], wz = j["gyro_z"]["mean"];
  EXPECT_NEAR(std::sqrt(wx * wx + wy * wy + wz * wz), 14.9, 0.3);
  // The vehicle's motion (engine, wind, people) shapes the gyro deviation: it rises from 0.02 s to
  // 0.2 s and stays far above an RLG's noise. The fit says so (a large residual), and the white
  // part it reads, 0.06-0.1 deg/sqrt(h), is 30-50 times Table 6's 0.002 deg/sqrt(h): an upper
  // bound, not the gyro's ARW (docs/noise.md).
  for (const char* ch : {"gyro_x", "gyro_y", "gyro_z"}) {
    const Json& arw = j[ch]["fit"]["arw"];
    ASSERT_FALSE(arw.is_null()) << ch << ": " << j[ch]["fit_notes"].dump();
    EXPECT_GT(arw["value"].get<double>(), 10.0 * 0.002) << ch;
    EXPECT_GT(j[ch]["fit_rms_residual"].get<double>(), 5.0) << ch;
    // 31 minutes cannot show a rate random walk.
    EXPECT_TRUE(j[ch]["fit"]["rrw"].is_null()) << ch;
    EXPECT_THAT(j[ch]["fit_notes"]["rrw"].get<std::string>(), HasSubstr("a longer record is needed"));
  }
  // The deviation at 0.2 s is above that at 0.02 s on every gyro (the disturbance's bump).
  const auto& tau = j["tau_s"];
  std::size_t i02 = 0, i20 = 0;
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (std::abs(tau[i].get<double>() - 0.02) < 1e-9) i02 = i;
    if (std::abs(tau[i].get<double>() - 0.2) < 1e-9) i20 = i;
  }
  ASSERT_GT(i20, i02);
  for (const char* ch : {"gyro_x", "gyro_y", "gyro_z"})
    EXPECT_GT(j[ch]["adev"][i20].get<double>(), j[ch]["adev"][i02].get<double>()) << ch;
}

}  // namespace
}  // namespace rinskit::pipeline
