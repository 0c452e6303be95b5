#include "rinskit/calib/calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "calib/calib_test_support.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/psins_calibration.hpp"
#include "support/eigen_matchers.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::calib {
namespace {
using ::testing::HasSubstr;

// χ² quantile with k degrees of freedom by Wilson–Hilferty (relative error < 1e-3 for k > 50).
double chi2_quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3);
}
using test::SimRecord;

// Every sensor state within `rel` of its true value (or of `floor` for a zero truth).
void expect_recovered(const CalibrationResult& r, const imu::ImuErrorModel& truth, double rel) {
  const LayoutVec tx = test::truth_states(truth, r);
  for (int i = r.layout.num_nav(); i < r.layout.size(); ++i) {
    const StateUnit u = state_unit(r.layout, i);
    EXPECT_NEAR(r.estimate(i), tx(i), rel * std::abs(tx(i))) << r.layout.name(i) << " [" << u.name << "]: true "
                                                              << tx(i) / u.si << ", estimate " << r.estimate(i) / u.si;
  }
}

TEST(Calibration, NoiseFreeFan48RecoversTable7WithinHalfAPercent) {
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  const SimRecord rec("fan48", truth, 1.0);
  const CalibrationResult r = calibrate(rec.opener(), rec.info(), rec.options());
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.passes.size(), 5u);
  EXPECT_NEAR(r.static_end, 119.0, 1.0);  // detected: the scheme starts at 120 s
  ASSERT_EQ(r.layout.size(), 30);
  // The issue asks 0.5% (the paper's own 48-sequence column is within 0.3%, the drifts 2%).
  expect_recovered(r, truth, 5e-3);
  // Noise free, the passes converge to the truth itself: every parameter within 0.01%.
  expect_recovered(r, truth, 1e-4);
}

TEST(Calibration, NoiseFreeCal18RecoversTable7WithinOnePercent) {
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  SimRecord rec("cal18", truth, 1.0);
  const CalibrationResult r = calibrate(rec.opener(), rec.info(), rec.options());
  EXPECT_TRUE(r.converged);
  expect_recovered(r, truth, 1e-2);
  expect_recovered(r, truth, 1e-4);
}

imu::ImuErrorModel all_terms() {
  // Table 7 plus what the options estimate, at the sizes of PSINS's default calibration errors.
  imu::ImuErrorModel m = io::load_error_model("fan2021-table7");
  m.accel.nonlinearity = Vec3(10, -20, 30) * units::ug_per_g2;
  m.accel.lever_arm.col(0) = Vec3(0.01, 0.02, 0.03);
  m.accel.lever_arm.col(1) = Vec3(0.04, 0.05, 0.06);
  m.accel.time_offset = 0.005;
  return m;
}

TEST(Calibration, AllOptionsRecoverNonlinearityLeverArmsAndTimeOffset) {
  const imu::ImuErrorModel truth = all_terms();
  const SimRecord rec("fan48", truth, 1.0);
  CalibrationOptions o = rec.options();
  o.states.nonlinearity = o.states.lever_arms = o.states.time_offset = true;
  const CalibrationResult r = calibrate(rec.opener(), rec.info(), o);
  ASSERT_EQ(r.layout.size(), 40);
  EXPECT_TRUE(r.converged);
  expect_recovered(r, truth, 1e-2);
  // 0.1%: what increments cannot tell (the variance of ω within a sample in the size effect),
  // and the Earth's turn of f during τ, a constant 0.3 µg in n for 5 ms, remain.
  expect_recovered(r, truth, 1e-3);
  // The reference accelerometer (z) has no lever-arm states; rz was zero in the truth.
  EXPECT_EQ(r.layout.index("rz_x"), -1);
  EXPECT_NEAR(r.calibration.accel.time_offset, 0.005, 5e-5);
}

TEST(Calibration, TruthWithUpperGyroTermsIsEstimatedInTheGyroReferencedForm) {
  // Table 6 has 5″ on all six gyro off-diagonals; a gyro-referenced filter estimates the IMU
  // turned so that E_g is lower triangular, and the accelerometer-referenced one K_a.
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table6");
  const SimRecord rec("fan48", truth, 1.0);
  for (const auto ref : {filter::ReferenceTriad::kGyro, filter::ReferenceTriad::kAccel}) {
    CalibrationOptions o = rec.options();
    o.states.reference = ref;
    o.states.nonlinearity = true;  // Table 6 has 5 ug/g^2
    const CalibrationResult r = calibrate(rec.opener(), rec.info(), o);
    const LayoutVec tx = test::truth_states(truth, r);
    for (int i = r.layout.num_nav(); i < r.layout.size(); ++i) {
      // 1 ppm and 5″ truths: within 1% or 0.003 units (noise free).
      const StateUnit u = state_unit(r.layout, i);
      EXPECT_NEAR(r.estimate(i) / u.si, tx(i) / u.si, std::max(1e-2 * std::abs(tx(i) / u.si), 3e-3))
          << r.layout.name(i);
    }
  }
}

TEST(Calibration, LayoutFormKeepsTheInvariantsOfTheIMU) {
  // Turning p by R changes the misalignments of both triads by the same small rotation and
  // leaves the diagonals and each triad's non-orthogonality E_ij + E_ji alone to first order
  // (to μ² ≈ 1e-7 here); exactly, (I + K_a)·(I + E_g)⁻¹ does not change.
  imu::ImuErrorModel t = io::load_error_model("fan2021-table6");
  t.gyro.E(0, 1) = 60 * units::arcsec;
  t.accel.lever_arm.col(0) = Vec3(0.01, 0.02, 0.03);
  t.accel.lever_arm.col(2) = Vec3(0.005, 0.0, 0.01);
  filter::LayoutOptions lo;
  const imu::ImuErrorModel g = in_layout_form(t, lo);
  const Mat3 I = Mat3::Identity();
  EXPECT_EQ(g.gyro.E(0, 1), 0.0);
  EXPECT_EQ(g.gyro.E(0, 2), 0.0);
  EXPECT_EQ(g.gyro.E(1, 2), 0.0);
  EXPECT_MAT_NEAR(Mat3((I + g.accel.K) * (I + g.gyro.E).inverse()), Mat3((I + t.accel.K) * (I + t.gyro.E).inverse()),
                  1e-15);
  const double mu2 = std::pow(65 * units::arcsec, 2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g.gyro.E(i, i), t.gyro.E(i, i), mu2);
    EXPECT_NEAR(g.accel.K(i, i), t.accel.K(i, i), mu2);
  }
  EXPECT_NEAR(g.gyro.E(1, 0) + g.gyro.E(0, 1), t.gyro.E(1, 0) + t.gyro.E(0, 1), mu2);
  EXPECT_NEAR(g.accel.K(2, 1) + g.accel.K(1, 2), t.accel.K(2, 1) + t.accel.K(1, 2), mu2);
  EXPECT_MAT_NEAR(g.gyro.bias, t.gyro.bias, 0.0);
  // Lever arms relative to the z accelerometer, turned with the frame.
  EXPECT_NEAR(g.accel.lever_arm.col(2).norm(), 0.0, 1e-18);
  EXPECT_NEAR(g.accel.lever_arm.col(0).norm(), (t.accel.lever_arm.col(0) - t.accel.lever_arm.col(2)).norm(), 1e-15);
  // Already in form: unchanged.
  const imu::ImuErrorModel gg = in_layout_form(g, lo);
  EXPECT_MAT_NEAR(gg.gyro.E, g.gyro.E, 1e-16);
  EXPECT_MAT_NEAR(gg.accel.K, g.accel.K, 1e-16);
  lo.reference = filter::ReferenceTriad::kAccel;
  const imu::ImuErrorModel a = in_layout_form(t, lo);
  EXPECT_EQ(a.accel.K(0, 1), 0.0);
  EXPECT_EQ(a.accel.K(1, 2), 0.0);
  EXPECT_MAT_NEAR(Mat3((I + a.accel.K) * (I + a.gyro.E).inverse()), Mat3((I + t.accel.K) * (I + t.gyro.E).inverse()),
                  1e-15);
}

TEST(Calibration, ErrorsAreConsistentWithTheirSigmaOverSeeds) {
  // NEES of the 21 sensor states, summed over seeds, against the χ² 95% interval.
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  const int seeds = 6;
  double nees = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const SimRecord rec("fan48", truth, 0.5, true, static_cast<std::uint64_t>(seed));
    CalibrationOptions o = rec.options();
    o.max_passes = 3;
    const CalibrationResult r = calibrate(rec.opener(), rec.info(), o);
    const int n0 = r.layout.num_nav(), m = r.layout.size() - n0;
    const Eigen::VectorXd e = (r.estimate - test::truth_states(truth, r)).tail(m);
    const Eigen::MatrixXd P = r.covariance.bottomRightCorner(m, m);
    nees += e.dot(P.ldlt().solve(e));
  }
  constexpr double kZ975 = 1.959963984540054;
  EXPECT_GT(nees, chi2_quantile(21.0 * seeds, -kZ975));
  EXPECT_LT(nees, chi2_quantile(21.0 * seeds, kZ975));
}

TEST(Calibration, RecordWrittenToAFileCalibratesLikeTheRunInMemory) {
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  const SimRecord rec("fan48", truth, 0.3, true, 11);
  const ::rinskit::test::TempDir dir;
  const std::string path = (dir.path() / "cal.bin").string();
  {
    io::ImuHeader h;
    h.dt = rec.sim.dt;
    std::unique_ptr<io::ImuWriter> w = io::create_imu_bin(path, h);
    imu::SimulatedRecord src(rec.scenario, rec.errors, rec.sim, rec.samples);
    imu::ImuSample s;
    while (src.next(s)) w->write(s);
    w->commit();
  }
  const CalibrationResult mem = calibrate(rec.opener(), rec.info(), rec.options());
  const RecordOpener file = [&] { return std::unique_ptr<imu::SampleSource>(io::open_imu_bin(path)); };
  const CalibrationResult fil = calibrate(file, rec.info(), rec.options());
  ASSERT_EQ(mem.estimate.size(), fil.estimate.size());
  for (int i = 0; i < mem.estimate.size(); ++i) {
    EXPECT_EQ(mem.estimate(i), fil.estimate(i)) << mem.layout.name(i);
    EXPECT_EQ(mem.sigma(i), fil.sigma(i)) << mem.layout.name(i);
  }
}

// The record is read (simulated) once and held for the passes; read again for each pass (no
// memory, or a record longer than the memory allows) the result is the same to the last bit, and
// the record is opened once against 1 + (1) + 2·passes times.
TEST(Calibration, ARecordHeldInMemoryCalibratesLikeOneReadForEveryPass) {
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  const SimRecord rec("fan48", truth, 0.3, true, 5);
  int opened = 0;
  const RecordOpener counted = [&] {
    ++opened;
    return rec.opener()();
  };
  CalibrationOptions held = rec.options(), again = held, too_long = held;
  again.record_memory = 0;
  too_long.record_memory = 1000 * sizeof(imu::ImuSample);  // 10 s of the record
  const CalibrationResult a = calibrate(counted, rec.info(), held);
  EXPECT_EQ(opened, 1);
  opened = 0;
  const CalibrationResult b = calibrate(counted, rec.info(), again);
  EXPECT_EQ(opened, 2 + 2 * static_cast<int>(b.passes.size()));  // count, static end, and per pass
  opened = 0;
  const CalibrationResult c = calibrate(counted, rec.info(), too_long);
  EXPECT_EQ(opened, 2 + 2 * static_cast<int>(c.passes.size()));
  ASSERT_GT(a.passes.size(), 1u);
  ASSERT_EQ(a.passes.size(), b.passes.size());
  ASSERT_EQ(a.passes.size(), c.passes.size());
  for (int i = 0; i < a.estimate.size(); ++i) {
    EXPECT_EQ(a.estimate(i), b.estimate(i)) << a.layout.name(i);
    EXPECT_EQ(a.sigma(i), b.sigma(i)) << a.layout.name(i);
    EXPECT_EQ(a.estimate(i), c.estimate(i)) << a.layout.name(i);
  }
}

TEST(Calibration, PsinsRecordIsCalibratedCloserThanPsinsInEveryGroup) {
  // A noise-free fan48 record simulated by the PSINS toolbox with its default calibration
  // errors (nonlinearity, lever arms, a 5 ms time offset), and PSINS's own estimate of it.
  const std::string dir = ::rinskit::test::recording("psins-fan48/");
  const imu::ImuErrorModel truth = io::load_psins_clbt_csv(dir + "truth_psins.csv", io::PsinsClbtKind::kAppliedErrors);
  const imu::ImuErrorModel psins = io::load_psins_clbt_csv(dir + "estimate_psins.csv", io::PsinsClbtKind::kCompensation);
  const std::string path = dir + "imu.bin";
  const RecordOpener open = [&] { return std::unique_ptr<imu::SampleSource>(io::open_imu_bin(path)); };
  const auto hd = io::open_imu_bin(path)->header();
  CalibrationOptions o;
  o.site = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
  o.states.nonlinearity = o.states.lever_arms = o.states.time_offset = true;
  o.states.reference = filter::ReferenceTriad::kAccel;  // PSINS's triad: compare in its own form
  o.min_passes = 5;
  const CalibrationResult r = calibrate(open, RecordInfo{"psins-fan48", hd.dt, hd.t0}, o);
  EXPECT_NEAR(r.static_end, 60.0, 1.0);  // the record rests 62 s
  const GroupErrors ours = group_errors(r.calibration, truth, o.states);
  const GroupErrors theirs = group_errors(psins, truth, o.states);
  // PSINS's own errors, as its README states them (its µg is 1e-6 × 9.7803267715 m/s²).
  EXPECT_NEAR(theirs.accel_scale_factor / units::ppm, 1.09, 0.01);
  EXPECT_NEAR(theirs.gyro_bias / units::deg_per_h, 0.00037, 0.00001);
  EXPECT_NEAR(theirs.lever_arm / units::cm, 0.0064, 0.0001);
  EXPECT_LT(ours.gyro_scale_factor, theirs.gyro_scale_factor);
  EXPECT_LT(ours.gyro_misalignment, theirs.gyro_misalignment);
  EXPECT_LT(ours.accel_scale_factor, theirs.accel_scale_factor);
  EXPECT_LT(ours.accel_misalignment, theirs.accel_misalignment);
  EXPECT_LT(ours.gyro_bias, theirs.gyro_bias);
  EXPECT_LT(ours.accel_bias, theirs.accel_bias);
  EXPECT_LT(ours.nonlinearity, theirs.nonlinearity);
  EXPECT_LT(ours.lever_arm, theirs.lever_arm);
  EXPECT_LT(ours.time_offset, theirs.time_offset);
  // The same in the gyro-referenced form of eq. (13).
  CalibrationOptions g = o;
  g.states.reference = filter::ReferenceTriad::kGyro;
  const CalibrationResult rg = calibrate(open, RecordInfo{"psins-fan48", hd.dt, hd.t0}, g);
  const GroupErrors og = group_errors(rg.calibration, truth, g.states);
  EXPECT_LT(og.gyro_bias, theirs.gyro_bias);
  EXPECT_LT(og.lever_arm, theirs.lever_arm);
  EXPECT_LT(og.accel_scale_factor, theirs.accel_scale_factor);
}

TEST(Calibration, PsinsRecordStaticStartFromTheRestDetectorCalibratesAsBefore) {
  // The rest detector (imu/rest_detector.hpp) ends the PSINS record's rest at 61.65 s; less its
  // one-window guard, the static start ends at 60.65 s. The old 1-s rate blocks stopped at 60.0 s.
  const std::string dir = ::rinskit::test::recording("psins-fan48/");
  const imu::ImuErrorModel truth = io::load_psins_clbt_csv(dir + "truth_psins.csv", io::PsinsClbtKind::kAppliedErrors);
  const std::string path = dir + "imu.bin";
  const RecordOpener open = [&] { return std::unique_ptr<imu::SampleSource>(io::open_imu_bin(path)); };
  const auto hd = io::open_imu_bin(path)->header();
  CalibrationOptions o;
  o.site = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
  o.states.nonlinearity = o.states.lever_arms = o.states.time_offset = true;
  o.states.reference = filter::ReferenceTriad::kAccel;
  o.min_passes = 5;
  const CalibrationResult now = calibrate(open, RecordInfo{"psins-fan48", hd.dt, hd.t0}, o);
  EXPECT_NEAR(now.static_end, 60.7, 0.3);
  o.static_end = 60.0;
  const CalibrationResult before = calibrate(open, RecordInfo{"psins-fan48", hd.dt, hd.t0}, o);
  const GroupErrors a = group_errors(now.calibration, truth, o.states);
  const GroupErrors b = group_errors(before.calibration, truth, o.states);
  const double sensor_sigma_max = [&] {
    double m = 0.0;
    for (int i = now.layout.num_nav(); i < now.layout.size(); ++i)
      m = std::max(m, std::abs(now.estimate(i) - before.estimate(i)) / now.sigma(i));
    return m;
  }();
  // Measured: 2e-9 σ (gyro bias 0.00011 °/h and accelerometer scale factor 0.501 ppm from the
  // truth, both ways): the aligned attitude hardly depends on 0.7 s more of a noise-free rest.
  EXPECT_LT(sensor_sigma_max, 1e-6);
  EXPECT_NEAR(a.gyro_bias, b.gyro_bias, 1e-6 * units::deg_per_h);
  EXPECT_NEAR(a.accel_scale_factor, b.accel_scale_factor, 1e-6 * units::ppm);
}

TEST(Calibration, TheStaticStartOfAShakingVehicleIsNotCutShortByItsShake) {
  // The laser-gyro record shakes (1°/s peaks) but never turns: the old 1-s rate blocks (Earth
  // rate + 20 °/h) said it turned at t = 3 s; the rest detector finds no turn at all.
  auto log = io::open_imu_log(::rinskit::test::recording("lasergyro.imu"));
  const RecordInfo info{"lasergyro", log->header().dt, log->header().t0};
  try {
    detect_static_end(*log, info, 0.0);
    ADD_FAILURE() << "no error";
  } catch (const CalibrationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("does not turn in the first 1800 s"));
  }
  // The PSINS record's rest ends at 61.65 s: the static start one window earlier.
  auto fan = io::open_imu_log(::rinskit::test::recording("psins-fan48/imu.bin"));
  const RecordInfo fi{"fan48", fan->header().dt, fan->header().t0};
  EXPECT_NEAR(detect_static_end(*fan, fi, 0.0), 60.65, 0.011);
  // From a later start inside the first dwell (72-80 s), the rest ends at the second turn.
  auto again = io::open_imu_log(::rinskit::test::recording("psins-fan48/imu.bin"));
  EXPECT_NEAR(detect_static_end(*again, fi, 73.0), 79.65, 0.011);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Calibration, BadInputIsAClearErrorBeforeTheLongWork) {
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  // No static start: the scheme turns from t = 0.
  const SimRecord turning("fan48", truth, 0.2, false, 1, 0.0);
  EXPECT_THAT(error_of([&] { calibrate(turning.opener(), turning.info(), turning.options()); }),
              HasSubstr("no static start"));
  // A static start of 10 s only.
  const SimRecord brief("fan48", truth, 0.2, false, 1, 10.0);
  EXPECT_THAT(error_of([&] { calibrate(brief.opener(), brief.info(), brief.options()); }),
              HasSubstr("too short to align on"));
  // Never at rest: a scheme without dwells.
  SimRecord spinning("yuan16", truth, 0.1, false, 1, 0.0);
  {
    rotation::Scheme s = io::load_scheme("yuan16");
    for (auto& st : s.steps) st.dwell = 0.0;
    spinning.scenario = imu::RinsScenario(spinning.base, s);
  }
  EXPECT_THAT(error_of([&] { calibrate(spinning.opener(), spinning.info(), spinning.options()); }),
              HasSubstr("never rests"));
  // The site missing.
  const SimRecord ok("fan48", truth, 0.2);
  CalibrationOptions no_site = ok.options();
  no_site.site.reset();
  EXPECT_THAT(error_of([&] { calibrate(ok.opener(), ok.info(), no_site); }), HasSubstr("site is missing"));
  // Data the filter cannot fit: velocity increments in g·s, not m/s (a units mistake).
  const RecordOpener in_g = [&] {
    struct InG : imu::SampleSource {
      std::unique_ptr<imu::SampleSource> src;
      bool next(imu::ImuSample& s) override {
        if (!src->next(s)) return false;
        s.dv /= units::g0;
        return true;
      }
    };
    auto w = std::make_unique<InG>();
    w->src = ok.opener()();
    return std::unique_ptr<imu::SampleSource>(std::move(w));
  };
  EXPECT_THAT(error_of([&] { calibrate(in_g, ok.info(), ok.options()); }), HasSubstr("diverges"));
  // A gravity no place on Earth has (a unit slip).
  CalibrationOptions wrong_g = ok.options();
  wrong_g.gravity = 9.69;
  EXPECT_THAT(error_of([&] { calibrate(ok.opener(), ok.info(), wrong_g); }), HasSubstr("normal gravity at the site"));
  // A measurement interval the strapdown cannot keep.
  CalibrationOptions odd = ok.options();
  odd.measurement_interval = 0.015;
  EXPECT_THAT(error_of([&] { calibrate(ok.opener(), ok.info(), odd); }), HasSubstr("whole multiple"));
}

}  // namespace
}  // namespace rinskit::calib
