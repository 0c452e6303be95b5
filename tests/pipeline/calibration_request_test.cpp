// The calibration request: defaults, the fields that apply to a file or a simulation, names in
// messages, the states a truth implies, and one answer whoever asks.
#include "rinskit/pipeline/calibration_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/math/units.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "support/sanitized.hpp"

namespace rinskit::pipeline {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;

TEST(CalibrationRequest, DefaultsAreOneSimulation) {
  const CalibrationRequest q = calibration_request(Json::object(), "test");
  ASSERT_TRUE(q.simulation);
  EXPECT_TRUE(q.record.empty());
  EXPECT_EQ(q.scheme, "fan48");
  ASSERT_TRUE(q.truth);
  EXPECT_EQ(q.truth->name, "fan2021-table7");  // the calibration's truth, everywhere
  EXPECT_DOUBLE_EQ(q.simulation->scheme.start_after, 300.0);
  EXPECT_DOUBLE_EQ(q.simulation->duration, 3900.0);
  EXPECT_DOUBLE_EQ(q.simulation->simulator.dt, 0.01);
  EXPECT_TRUE(q.simulation->simulator.noise);
  EXPECT_EQ(q.simulation->simulator.seed, 1u);
  EXPECT_NEAR(q.options.site->lat, 34.0 * units::deg, 1e-15);
  EXPECT_EQ(q.options.gravity, 0.0);  // WGS-84
  EXPECT_FALSE(q.options.states.nonlinearity);  // Table 7 has no optional term
  EXPECT_TRUE(q.notes.empty());
  EXPECT_EQ(q.options.max_passes, 5);
  EXPECT_DOUBLE_EQ(q.options.velocity_noise, 1e-4);
}

// The form read again is the same request (its options bit for bit) and writes the same form.
void expect_round_trip(const Json& j) {
  const CalibrationRequest a = calibration_request(j, "test");
  const Json fa = calibration_request_json(a);
  const CalibrationRequest b = calibration_request(fa, "test");
  EXPECT_EQ(fa.dump(), calibration_request_json(b).dump()) << j.dump();
  const calib::CalibrationOptions &x = a.options, &y = b.options;
  EXPECT_EQ(x.max_passes, y.max_passes);
  EXPECT_EQ(x.min_passes, y.min_passes);
  EXPECT_EQ(x.tolerance, y.tolerance);
  EXPECT_EQ(x.static_begin, y.static_begin);
  EXPECT_EQ(x.static_end, y.static_end);
  EXPECT_EQ(x.rest_threshold, y.rest_threshold);
  EXPECT_EQ(x.measurement_interval, y.measurement_interval);
  EXPECT_EQ(x.velocity_noise, y.velocity_noise);
  EXPECT_EQ(x.position_noise, y.position_noise);
  EXPECT_EQ(x.samples_per_update, y.samples_per_update);
  EXPECT_EQ(x.noise.gyro_bias_rw, y.noise.gyro_bias_rw);
  EXPECT_EQ(x.states.nonlinearity, y.states.nonlinearity);
  EXPECT_EQ(x.states.reference, y.states.reference);
  EXPECT_EQ(x.gravity, y.gravity);
  EXPECT_EQ(x.site->lat, y.site->lat);
  EXPECT_EQ(a.in_service, b.in_service);
  ASSERT_EQ(a.simulation.has_value(), b.simulation.has_value());
  if (a.simulation) {
    EXPECT_EQ(a.simulation->duration, b.simulation->duration);
    EXPECT_EQ(a.simulation->simulator.dt, b.simulation->simulator.dt);
    EXPECT_EQ(a.simulation->simulator.seed, b.simulation->simulator.seed);
    EXPECT_EQ(a.simulation->errors.name, b.simulation->errors.name);
  }
}

TEST(CalibrationRequest, ItsJsonFormRoundTrips) {
  expect_round_trip(Json::object());
  expect_round_trip({{"scheme", "yuan16"}, {"errors", "fan2021-table6"}, {"rate_hz", 200.0}, {"seed", 3},
                     {"with", "all"}, {"max_passes", 2}, {"rest_threshold_deg_h", 12.5}, {"measure_rate_hz", 2.0},
                     {"gyro_bias_random_walk_deg_h_per_sqrt_h", 0.01}, {"align_length_s", 200.0}});
  expect_round_trip({{"record", test::recording("lasergyro.imu")}, {"site", {{"latitude_deg", 30.0}}},
                     {"gravity_m_s2", 9.79}});
  expect_round_trip({{"trajectory", "harbour"}, {"duration_s", 900.0}, {"gnss_position_noise_m", 2.0}});
  // Every default is written out: the form says what the request did.
  const Json f = calibration_request_json(calibration_request(Json::object(), "test"));
  for (const char* k : {"scheme", "errors", "start_after_s", "duration_s", "rate_hz", "noise", "seed", "with",
                        "reference", "max_passes", "tolerance", "velocity_noise_mps", "propagation"})
    EXPECT_TRUE(f.contains(k)) << k;
  EXPECT_EQ(f["errors"], "fan2021-table7");
  EXPECT_EQ(f["duration_s"], 3900.0);
}

TEST(CalibrationRequest, UnknownAndInapplicableFieldsAreNamed) {
  auto message = [](const Json& j, const FieldName& name = {}) {
    try {
      calibration_request(j, "req", name);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message({{"max_pases", 3}}), HasSubstr("field 'max_pases': unknown field"));
  EXPECT_THAT(message({{"gravity_m_s2", 9.0}}), HasSubstr("field 'gravity_m_s2': expected 9.7 to 9.9"));
  const std::string rec = test::recording("lasergyro.imu");
  for (const char* k : {"duration_s", "seed", "noise", "rate_hz", "start_after_s", "timing", "attitude", "runs"})
    EXPECT_THAT(message({{"record", rec}, {k, 1}}), HasSubstr(std::string("field '") + k + "': applies to a simulated"))
        << k;
  // The caller's spelling in the message.
  EXPECT_THAT(message({{"record", rec}, {"duration_s", 60}}, [](const std::string& k) { return k == "duration_s" ? "--duration" : k; }),
              HasSubstr("field '--duration'"));
  EXPECT_THAT(message({{"max_passes", 21}}), HasSubstr("field 'max_passes': expected a whole number from 1 to 20"));
  EXPECT_THAT(message({{"max_passes", 2}, {"min_passes", 3}}), HasSubstr("min_passes"));
  EXPECT_THAT(message({{"max_passes", 2.5}}), HasSubstr("max_passes"));
  EXPECT_THAT(message({{"velocity_noise_mps", -1}}), HasSubstr("velocity_noise_mps"));
  EXPECT_THAT(message({{"site", {{"latitude_deg", 91}}}}), HasSubstr("latitude_deg"));
  EXPECT_THAT(message({{"site", {{"lat", 30}}}}), HasSubstr("unknown key 'lat'"));
  EXPECT_THAT(message({{"reference", "both"}}), HasSubstr("field 'reference'"));
  EXPECT_THAT(message({{"duration_s", 100}}), HasSubstr("field 'duration_s'"));  // not past the 300 s rest
  EXPECT_THAT(message({{"timing", {{"dwell_s", 1e308}}}}), HasSubstr("field 'timing'"));
  EXPECT_THAT(message({{"record", "/no/such/file.imu"}}), HasSubstr("/no/such/file.imu"));
  EXPECT_THAT(message({{"propagation", "slow"}}), HasSubstr("field 'propagation'"));
  EXPECT_THAT(message(Json::array()), HasSubstr("expected an object"));
}

TEST(CalibrationRequest, ARecordTakesItsHeaderAndAGivenSiteWins) {
  const std::string rec = test::recording("lasergyro.imu");
  const CalibrationRequest q = calibration_request({{"record", rec}}, "req");
  EXPECT_FALSE(q.simulation);
  EXPECT_FALSE(q.truth);
  EXPECT_EQ(q.info.name, "lasergyro.imu");  // the name, not the folder
  EXPECT_NEAR(q.options.site->lat, 34.246 * units::deg, 1e-6);
  // A PSINS header's g is its µg (glv.g0 = 9.78 m/s^2, gravity at the equator, at any site), not
  // the site's gravity: the calibration takes normal gravity (0), which check_options accepts,
  // where the file's 9.780327 at 34.2 deg N was refused as 0.015 m/s^2 off normal gravity.
  EXPECT_EQ(q.options.gravity, 0.0);
  for (const std::string& n : q.notes) EXPECT_THAT(n, Not(HasSubstr("as the file states")));
  const CalibrationRequest r =
      calibration_request({{"record", rec}, {"site", {{"latitude_deg", 30.0}}}, {"gravity_m_s2", 9.79}}, "req");
  EXPECT_NEAR(r.options.site->lat, 30.0 * units::deg, 1e-15);
  EXPECT_NEAR(r.options.site->lon, q.options.site->lon, 1e-15);  // the rest of the site from the file
  EXPECT_DOUBLE_EQ(r.options.gravity, 9.79);
}

TEST(CalibrationRequest, TheStatesFollowTheTruthAndSaySo) {
  // Table 6 has a 5 ug/g^2 accelerometer nonlinearity: the default estimates it.
  const CalibrationRequest q = calibration_request({{"errors", "fan2021-table6"}}, "req");
  EXPECT_TRUE(q.options.states.nonlinearity);
  EXPECT_FALSE(q.options.states.lever_arms);
  ASSERT_FALSE(q.notes.empty());
  EXPECT_THAT(q.notes.front(), HasSubstr("estimating nonlinearity as well"));
  // Narrowed by hand: the request says what the estimates absorb.
  const CalibrationRequest n = calibration_request({{"errors", "fan2021-table6"}, {"with", ""}}, "req");
  EXPECT_FALSE(n.options.states.nonlinearity);
  ASSERT_EQ(n.notes.size(), 1u);
  EXPECT_THAT(n.notes.front(), HasSubstr("does not estimate: accel.nonlinearity"));
}

// The random walks of the sensor states in their units: 60 ppm/√h is 1 ppm/√s, 60 deg/h/√h is
// 1 deg/h/√s, 60 µg/√h is 1 µg/√s; the noise model's bias walks are replaced, a negative one named.
TEST(CalibrationRequest, RandomWalksOfTheSensorStates) {
  const CalibrationRequest q = calibration_request({{"gyro_bias_random_walk_deg_h_per_sqrt_h", 60.0},
                                                    {"accel_bias_random_walk_ug_per_sqrt_h", 60.0},
                                                    {"gyro_matrix_random_walk_ppm_per_sqrt_h", 60.0},
                                                    {"accel_matrix_random_walk_ppm_per_sqrt_h", 120.0},
                                                    {"noise_model", "fan2021-table7"}},
                                                   "req");
  EXPECT_NEAR(q.options.noise.gyro_bias_rw, units::deg_per_h, 1e-12 * units::deg_per_h);
  EXPECT_NEAR(q.options.noise.accel_bias_rw, units::ug, 1e-12 * units::ug);
  EXPECT_NEAR(q.options.noise.gyro_matrix_rw, 1e-6, 1e-18);
  EXPECT_NEAR(q.options.noise.accel_matrix_rw, 2e-6, 1e-18);
  const CalibrationRequest d = calibration_request(Json::object(), "req");
  EXPECT_EQ(d.options.noise.gyro_matrix_rw, 0.0);  // constant unless asked
  try {
    calibration_request({{"gyro_matrix_random_walk_ppm_per_sqrt_h", -1.0}}, "req");
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field 'gyro_matrix_random_walk_ppm_per_sqrt_h': must be >= 0"));
  }
}

TEST(CalibrationRequest, AWindowAndMonteCarloFields) {
  const CalibrationRequest q =
      calibration_request({{"align_start_s", 10.0}, {"align_length_s", 50.0}, {"runs", 4}, {"first_seed", 7}}, "req");
  EXPECT_DOUBLE_EQ(q.options.static_begin, 10.0);
  EXPECT_DOUBLE_EQ(q.options.static_end, 60.0);
  EXPECT_EQ(q.runs, 4);
  EXPECT_EQ(q.first_seed, 7u);
  const CalibrationRequest d = calibration_request(Json::object(), "req");
  EXPECT_LT(d.options.static_end, 0.0);  // detected
  for (const std::string& k : calibration_request_keys()) EXPECT_NE(k, "id");
}

// Noise free and short: the request's run recovers the injected gyro bias, and two calls give
// the same numbers bit for bit.
TEST(CalibrationRequest, RunIsDeterministic) {
  const Json j = {{"duration_s", 1320.0}, {"start_after_s", 120.0}, {"noise", false}, {"max_passes", 2}};
  const CalibrationRequest q = calibration_request(j, "req");
  const calib::CalibrationResult a = run_calibration(q), b = run_calibration(calibration_request(j, "req"));
  EXPECT_EQ(calibration_document(q, a)["estimates"], calibration_document(q, b)["estimates"]);
  const Json d = calibration_document(q, a);
  EXPECT_EQ(d["schema"], "rinskit.calibration/2");
  EXPECT_NEAR(d["errors_against_truth"]["eps_x"].get<double>(), 0.0, 1e-3);  // deg/h, of 0.01
  // Stopped by the caller: Cancelled, not a result.
  EXPECT_THROW(run_calibration(q, [] { return false; }), Cancelled);
}

}  // namespace
}  // namespace rinskit::pipeline

// ---- In service ------------------------------------------------------------------------

namespace rinskit::pipeline {
namespace {

// With noise (Table 7's, and fixes of 1 m and 0.05 m/s), over seeds: the NEES of the 21 sensor
// states at the end of half an hour of the ocean voyage (fan48) averages χ²(21·N)/N within its 95%
// bounds, and every error is within 4σ. The records come from `rinskit simulate`. The sanitized
// suite's shortened case (support/sanitized.hpp): a quarter of an hour, the same seeds and bounds.
TEST(CalibrationRequest, InServiceSensorNeesOverSeedsIsWithinItsBounds) {
  const test::TempDir d("in_service");
  constexpr int kSeeds = 6;
  const std::string duration = test::whole_or_shortened<std::string>("30min", "15min");
  const imu::ImuErrorModel truth = io::load_error_model("fan2021-table7");
  double sum = 0.0, worst = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const std::string rec = d / fmt::format("r{}.bin", seed), tr = d / fmt::format("t{}.csv", seed),
                      g = d / fmt::format("g{}.csv", seed);
    const auto sim = test::run_cli(fmt::format("simulate --trajectory ocean-3d --duration {} --scheme fan48 --errors "
                                               "fan2021-table7 --seed {} --out {} --truth {} --gnss {} "
                                               "--gnss-position-noise 1m --gnss-velocity-noise 0.05m/s",
                                               duration, seed, rec, tr, g));
    ASSERT_EQ(sim.code, 0) << sim.err;
    Json j = {{"record", rec}, {"gnss", g}, {"truth_file", tr}, {"noise_model", "fan2021-table7"}};
    const CalibrationRequest q = calibration_request(j, "test");
    const calib::CalibrationResult r = run_calibration(q);
    const filter::StateLayout& L = r.layout;
    const int n = L.num_nav(), m = L.size() - n;
    const filter::LayoutVec t = calib::sensor_states(truth, L);
    const Eigen::VectorXd e = (r.estimate - t).tail(m);
    const Eigen::MatrixXd P = r.covariance.bottomRightCorner(m, m);
    sum += e.dot(P.ldlt().solve(e));
    for (int i = 0; i < m; ++i) worst = std::max(worst, std::abs(e(i)) / std::sqrt(P(i, i)));
  }
  const double mean = sum / kSeeds;
  std::printf("in service: mean NEES of the 21 sensor states %.1f (21 expected), worst |e|/σ %.2f\n", mean, worst);
  // χ²(126)/6 ∈ [16.0, 26.6] at 95%.
  EXPECT_GT(mean, 16.0);
  EXPECT_LT(mean, 26.6);
  EXPECT_LT(worst, 4.0);
}

// The moving-base calibration on a trajectory that rests equals the bench calibration of the same
// record within its 1σ: the same 30-state error model (filter::system_matrix, the moving-base
// form against the static one), two references. The record is simulated once (fan48, Table 7,
// noise on) on a `rest`-only trajectory; the fixes are exact. The in-service filter is told they
// are 1e-4 m/s and 0.1 m, the bench filter measures zero velocity and the known position with the
// same 1σ, at the same 1 Hz, while turning too. So both filters see the same numbers (the true
// zero velocity and the site) with the same noise model and the same IMU noise: their estimates
// would be equal for linear models and equal priors. What remains is what differs in the
// algorithms, not in the data: the start (the truth's attitude against the bench's alignment on
// the first 5 min), one forward pass against passes with feedback, and the in-service prior on the
// matrices (the larger of 100 ppm and 100″ for every element). Those are small against the
// information of an hour of the scheme, so the difference stays inside the 1σ of either; a
// reference that disagreed (a sign, a frame, a lever arm, a time tag) would move the estimates by
// many σ. The bound is the (measured: 0.13σ at most).
TEST(CalibrationRequest, InServiceOnAStaticTrajectoryEqualsTheBenchCalibration) {
  const test::TempDir d("in_service_rest");
  const std::string traj = d / "rest.toml", rec = d / "rec.bin", tr = d / "truth.csv", g = d / "gnss.csv";
  {
    std::FILE* f = std::fopen(traj.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("name = \"rest\"\n[start]\nlatitude = \"34 deg\"\nlongitude = \"0 deg\"\n"
               "[[segment]]\nkind = \"rest\"\nduration = \"70 min\"\n", f);
    std::fclose(f);
  }
  const auto sim = test::run_cli(fmt::format("simulate --trajectory {} --duration 65min --start-after 5min --scheme "
                                             "fan48 --errors fan2021-table7 --seed 5 --out {} --truth {} --gnss {}",
                                             traj, rec, tr, g));
  ASSERT_EQ(sim.code, 0) << sim.err;
  const Json sea = {{"record", rec},           {"gnss", g},
                    {"truth_file", tr},        {"gnss_position_noise_m", 0.1},
                    {"gnss_velocity_noise_mps", 1e-4}, {"noise_model", "fan2021-table7"}};
  const Json bench = {{"record", rec},
                      {"measure_while_turning", true},
                      {"measure_position", true},
                      {"position_noise_m", 0.1},
                      {"velocity_noise_mps", 1e-4},
                      {"noise_model", "fan2021-table7"}};
  const calib::CalibrationResult s = run_calibration(calibration_request(sea, "test"));
  const calib::CalibrationResult b = run_calibration(calibration_request(bench, "test"));
  ASSERT_EQ(s.layout.size(), b.layout.size());
  const filter::StateLayout& L = s.layout;
  double worst = 0.0, worst_b = 0.0;
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const double diff = std::abs(s.estimate(i) - b.estimate(i));
    EXPECT_LT(diff, s.sigma(i)) << L.name(i);
    EXPECT_LT(diff, b.sigma(i)) << L.name(i);
    // The same information gives the same covariance: the 1σ agree to 1 % (measured 0.3 %;
    // the priors on the matrices and the first minutes differ).
    EXPECT_NEAR(s.sigma(i) / b.sigma(i), 1.0, 0.01) << L.name(i);
    worst = std::max(worst, diff / s.sigma(i));
    worst_b = std::max(worst_b, diff / b.sigma(i));
  }
  std::printf("static trajectory: in service - bench, largest %.2f of the in-service 1 sigma, %.2f of the bench's\n",
              worst, worst_b);
}

}  // namespace
}  // namespace rinskit::pipeline
