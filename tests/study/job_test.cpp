// study jobs: every type from its spec, and the errors a malformed spec gets.
#include "rinskit/study/job.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::study {
namespace {
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Job, ModulationCarriesTable3TheTrackAndTheSawtoothInMetresPerSecond) {
  Json E = Json::array();
  for (int k = 0; k < 9; ++k) E.push_back(k == 6 ? 5.0 * units::arcsec : 0.0);  // E31 only
  const Json r = run_job({{"id", "m"}, {"type", "modulation"}, {"scheme", "fan48-table3"}, {"gyro_E", E},
                          {"latitude_deg", 0.0}, {"track_interval_s", 10.0}});
  EXPECT_EQ(r["sawtooth_east_mean_symbolic"], "-E31");
  // Table 3's mean −E31·g·T_S with E31 = 5″, T_S = 10 s at the equator.
  const double g = 9.7803253359;
  EXPECT_NEAR(r["sawtooth_mps"]["mean_east"].get<double>(), -5.0 * units::arcsec * g * 10.0, 1e-9);
  EXPECT_EQ(run_job({{"id", "f"}, {"type", "modulation"}, {"scheme", "fan48"}, {"gyro_E", E}})["principles_held"], 6);
  // The drift vector is a unit vector at a corner of the cube during every dwell.
  const Json& t = r["drift_track"];
  ASSERT_GT(t["t_s"].size(), 10u);
  for (size_t k = 0; k < t["t_s"].size(); ++k) {
    const double e = t["E"][k], n = t["N"][k], u = t["U"][k];
    EXPECT_NEAR(e * e + n * n + u * u, 1.0, 1e-12);
  }
  EXPECT_NEAR(std::abs(t["E"][0].get<double>()), 1 / std::sqrt(3.0), 1e-12);
}

TEST(Job, NavigationIsAPureFunctionOfItsSpec) {
  io::RunConfig c;
  c.scheme = "yuan16";
  c.duration = 1800.0;
  c.init = "truth";
  const Json spec = {{"id", "n"}, {"type", "navigation"}, {"run", pipeline::run_config_json(c)},
                     {"options", {{"output_interval_s", 60.0}}}, {"series", true}};
  const Json a = run_job(spec), b = Json::parse(run_job_text(spec.dump()));
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_EQ(a["series"]["t_s"].size(), 31u);
  EXPECT_EQ(a["seed"], 1);
  EXPECT_GT(a["max_horizontal_position_error_m"].get<double>(), 0.0);
}

TEST(Job, NavigationMonteCarloRunsAreTheNavigationJobsOfItsSeeds) {
  io::RunConfig c;
  c.scheme = "fan48";
  c.duration = 1200.0;
  c.init = "truth";
  c.seed = 99;  // not used: the seeds are the job's
  const Json options = {{"output_interval_s", 60.0}, {"samples_per_update", 1}};
  const Json mc = run_job({{"id", "m"}, {"type", "navigation_monte_carlo"}, {"run", pipeline::run_config_json(c)},
                           {"options", options}, {"seeds", {3, 1}}});
  EXPECT_EQ(mc["seeds"], Json({3, 1}));
  ASSERT_EQ(mc["runs"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    c.seed = mc["seeds"][k].get<std::uint64_t>();
    const Json alone = run_job({{"id", "n"}, {"type", "navigation"}, {"run", pipeline::run_config_json(c)},
                                {"options", options}});
    EXPECT_EQ(mc["runs"][k].dump(), alone.dump()) << "seed " << c.seed;
  }
  EXPECT_NE(mc["runs"][0]["max_horizontal_position_error_m"], mc["runs"][1]["max_horizontal_position_error_m"]);
  EXPECT_DOUBLE_EQ(mc["statistics"]["max_horizontal_position_error_nmi"]["mean"].get<double>(),
                   0.5 * (mc["runs"][0]["max_horizontal_position_error_nmi"].get<double>() +
                          mc["runs"][1]["max_horizontal_position_error_nmi"].get<double>()));
  EXPECT_FALSE(mc.contains("schema"));  // embedded: the study's results carry the header
  for (const Json& seeds : {Json::array(), Json({1, -2}), Json({1.5}), Json("1")})
    EXPECT_THAT([&] { run_job({{"id", "m"}, {"type", "navigation_monte_carlo"}, {"run", pipeline::run_config_json(c)},
                               {"seeds", seeds}}); },
                ThrowsMessage<io::InputError>(HasSubstr("field 'seeds'")))
        << seeds.dump();
  EXPECT_THAT([&] { run_job({{"id", "m"}, {"type", "navigation_monte_carlo"}, {"run", pipeline::run_config_json(c)},
                             {"seeds", {1}}, {"options", {{"samples_per_update", 9}}}}); },
              ThrowsMessage<io::InputError>(HasSubstr("samples_per_update")));
}

TEST(Job, ObservabilityMisalignmentAndAlignment) {
  const Json o = run_job({{"id", "o"}, {"type", "observability"}, {"scheme", "fan48"},
                          {"site", {{"latitude_deg", 28.2}, {"start", "N,E,D"}}}, {"covariance", false}});
  EXPECT_EQ(o["rank_by_position"][3], 29);
  Json E = Json::array();
  for (int k = 0; k < 9; ++k) E.push_back(k % 4 == 0 ? 0.0 : 5.0 * units::arcsec);
  const Json m = run_job({{"id", "m"}, {"type", "misalignment"}, {"scheme", "yuan16"}, {"E", E},
                          {"duration_s", 3600.0}, {"interval_s", 1.0}});
  EXPECT_NEAR(m["max_abs_phi_N_arcsec"].get<double>(), 42.1, 0.05);  // Fig. 3, docs/modulation.md
  EXPECT_EQ(m["series"]["t_s"].size(), 3601u);
  const Json a = run_job({{"id", "a"}, {"type", "alignment"},
                          {"record", std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/lasergyro.imu"},
                          {"align_start_s", 0.0}, {"align_length_s", 300.0}, {"coarse_length_s", 60.0}});
  EXPECT_NEAR(a["heading_deg"].get<double>(), 90.6, 0.3);
  EXPECT_EQ(a["record"], "lasergyro.imu");
}

// The shipped laser-gyro recording's noise beside Table 6's (docs/noise.md gives the numbers).
TEST(Job, AllanOfTheRealRecordingBesideTable6) {
  const Json spec = {{"id", "allan/lasergyro"}, {"type", "allan"},
                     {"record", std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/lasergyro.imu"},
                     {"points_per_decade", 10}};
  const Json a = run_job(spec), b = Json::parse(run_job_text(spec.dump()));
  EXPECT_EQ(a.dump(), b.dump());  // deterministic: no wall time, no absolute path
  EXPECT_FALSE(a.contains("schema"));
  EXPECT_EQ(a["record"], "lasergyro.imu");
  EXPECT_EQ(a["source"], "lasergyro.imu");
  EXPECT_EQ(a["samples"], 184718);
  EXPECT_EQ(a["tau_s"].size(), 40u);
  EXPECT_EQ(a["request"]["points_per_decade"], 10);
  for (const char* ch : {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"})
    EXPECT_EQ(a[ch]["adev"].size(), 40u) << ch;
  const Json& cmp = a["comparison"];
  EXPECT_EQ(cmp["reference_errors"], "fan2021-table6");
  EXPECT_DOUBLE_EQ(cmp["poor_fit_residual"].get<double>(), 5.0);
  ASSERT_EQ(cmp["channels"].size(), 6u);
  for (int k = 0; k < 6; ++k) {
    const Json& c = cmp["channels"][static_cast<size_t>(k)];
    EXPECT_EQ(c["term"], k < 3 ? "arw" : "vrw");
    EXPECT_EQ(c["unit"], k < 3 ? "deg/sqrt(h)" : "ug/sqrt(Hz)");
    // Table 6's 0.002 deg/sqrt(h); 5 ug/sqrt(Hz), rinskit's choice.
    EXPECT_NEAR(c["reference"].get<double>(), k < 3 ? 0.002 : 5.0, 1e-12) << k;
    // The rocking vehicle: the five terms do not explain any channel (residual 36-69).
    EXPECT_GT(c["rms_residual"].get<double>(), 30.0) << k;
    EXPECT_TRUE(c["poor_fit"].get<bool>()) << k;
  }
  // gyro x: ARW 0.0753 ± 0.0002 deg/sqrt(h) over 0.01-1 s, bias instability from 1.26 s; no RRW.
  const Json& gx = cmp["channels"][0];
  EXPECT_EQ(gx["channel"], "gyro_x");
  EXPECT_NEAR(gx["fitted"]["value"].get<double>(), 0.0753, 0.00005);
  EXPECT_NEAR(gx["ratio"].get<double>(), gx["fitted"]["value"].get<double>() / 0.002, 1e-9);
  EXPECT_GT(gx["ratio"].get<double>(), 30.0);
  EXPECT_LT(gx["fitted"]["sigma"].get<double>(), 0.0005);
  EXPECT_NEAR(gx["fitted"]["tau_range_s"][0].get<double>(), 0.01, 1e-9);
  EXPECT_EQ(gx["identifiable"], Json::parse(R"(["arw", "bias_instability"])"));
  // gyro z: its ARW alone; accel y: no VRW (its flat-to-rising part reads as a "RRW").
  EXPECT_EQ(cmp["channels"][2]["identifiable"], Json::parse(R"(["arw"])"));
  EXPECT_NEAR(cmp["channels"][2]["fitted"]["value"].get<double>(), 0.0637, 0.00005);
  EXPECT_NEAR(cmp["channels"][5]["fitted"]["value"].get<double>(), 93.0, 0.5);
  EXPECT_TRUE(cmp["channels"][4]["fitted"].is_null());
  EXPECT_TRUE(cmp["channels"][4]["ratio"].is_null());
  EXPECT_FALSE(cmp["channels"][4]["not_identified_because"].get<std::string>().empty());
  // The Allan options are checked with the job's name and the key.
  Json bad = spec;
  bad["points_per_decade"] = "ten";
  EXPECT_THAT([&] { run_job(bad); },
              ThrowsMessage<io::InputError>(HasSubstr("job allan/lasergyro: field 'points_per_decade'")));
  bad = spec;
  bad["windows"] = 3;
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'windows': unknown key")));
}

// A simulated calibration record of `scheme`: Table 7's errors after a 2-min rest, 20 min in all.
Json calibration_record(const char* scheme, bool noise) {
  return {{"scheme", scheme},     {"errors", "fan2021-table7"},
          {"site", {{"latitude_deg", 34.0}, {"longitude_deg", 108.9}, {"height_m", 380.0}}},
          {"start_after_s", 120.0}, {"duration_s", 1200.0}, {"rate_hz", 100.0}, {"noise", noise}, {"seed", 3}};
}

TEST(Job, CalibrationStatesEstimatesSigmaUnitsTruthAndCurves) {
  Json spec = calibration_record("fan48", false);
  spec["id"] = "c";
  spec["type"] = "calibration";
  spec["curve_interval_s"] = 60.0;
  const Json r = run_job(spec);
  EXPECT_EQ(r["schema"], "rinskit.calibration/2");
  EXPECT_EQ(r["states"].size(), 30u);
  EXPECT_EQ(r["truth"].size(), 21u);
  EXPECT_FALSE(r.contains("wall_time_s"));  // results.json holds no times
  for (const auto& p : r["passes"]) EXPECT_FALSE(p.contains("seconds"));
  // Noise free, every injected parameter of Table 7 comes back within 1% of its value.
  for (const auto& [name, truth] : r["truth"].items()) {
    EXPECT_EQ(r["units"][name], r["series"]["parameters"][name]["unit"]) << name;
    const double t = truth.get<double>();
    if (t != 0.0) {
      EXPECT_LT(std::abs(r["errors_against_truth"][name].get<double>()), 0.01 * std::abs(t)) << name;
    }
    EXPECT_NEAR(r["estimates"][name].get<double>() - t, r["errors_against_truth"][name].get<double>(), 1e-9) << name;
  }
  EXPECT_EQ(r["series"]["t_s"].size(), r["series"]["parameters"]["eps_x"]["sigma"].size());
  EXPECT_GT(r["series"]["t_s"].size(), 15u);
  // The same spec gives the same result, text in and text out.
  EXPECT_EQ(r.dump(), Json::parse(run_job_text(spec.dump())).dump());
}

TEST(Job, CalibrationOfARecordedFile) {
  const std::string dir = std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/psins-fan48/";
  const Json spec = {{"id", "f"}, {"type", "calibration"}, {"record", dir + "imu.bin"},
                     {"site", {{"latitude_deg", 34.0}, {"longitude_deg", 108.9}, {"height_m", 380.0}}},
                     {"with", "all"}, {"reference", "accel"}};
  const Json r = run_job(spec);
  EXPECT_EQ(r["record"], "imu.bin");
  EXPECT_EQ(r["reference"], "accel");
  EXPECT_EQ(r["states"].size(), 40u);
  EXPECT_FALSE(r.contains("truth"));  // no truth given
  Json bad = spec;
  bad["record"] = dir + "missing.bin";
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("missing.bin")));
  bad = spec;
  bad["with"] = "levers";
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("job f: field 'with'")));
}

TEST(Job, CalibrationMonteCarloHasTheNeesAndItsBounds) {
  Json spec = calibration_record("fan48", true);
  spec.erase("seed");
  spec["id"] = "mc";
  spec["type"] = "calibration_monte_carlo";
  spec["duration_s"] = 720.0;
  spec["runs"] = 3;
  spec["first_seed"] = 5;
  spec["threads"] = 1;
  const Json r = run_job(spec);
  EXPECT_EQ(r["schema"], "rinskit.calibration-monte-carlo/2");
  EXPECT_EQ(r["runs"], 3);
  EXPECT_EQ(r["dof"], 21);
  EXPECT_EQ(r["nees"]["per_run"].size(), 3u);
  EXPECT_LT(r["nees"]["low_95"].get<double>(), 21.0);
  EXPECT_GT(r["nees"]["high_95"].get<double>(), 21.0);
  EXPECT_EQ(r["states"].size(), 21u);
  EXPECT_EQ(r["first_seed"], 5);
  EXPECT_FALSE(r.contains("wall_time_s"));
  spec["threads"] = 2;  // the result does not depend on the threads
  EXPECT_EQ(run_job(spec).dump(), r.dump());
  spec["runs"] = 1;
  EXPECT_THAT([&] { run_job(spec); }, ThrowsMessage<io::InputError>(HasSubstr("job mc: field 'runs'")));
}

TEST(Job, CalibrateThenNavigateAndRecalibration) {
  io::RunConfig c;
  c.scheme = "fan48";
  c.errors = "fan2021-table7";
  c.duration = 3600.0;
  c.init = "truth";
  c.noise = false;
  c.base.position = {34.0 * units::deg, 108.9 * units::deg, 380.0};
  const Json r = run_job({{"id", "cn"}, {"type", "calibrate_navigate"}, {"calibration", calibration_record("cal18", false)},
                          {"run", pipeline::run_config_json(c)}, {"output_interval_s", 60.0}});
  EXPECT_EQ(r["navigation_scheme"], "fan48");
  EXPECT_EQ(r["calibration_scheme"], "cal18");
  EXPECT_EQ(r["series"]["calibrated"]["t_s"].size(), 61u);
  EXPECT_EQ(r["calibration"]["truth"].size(), 21u);
  EXPECT_LT(r["calibrated"]["max_horizontal_position_error_m"].get<double>(),
            0.1 * r["uncalibrated"]["max_horizontal_position_error_m"].get<double>());
  EXPECT_THAT([] { run_job({{"id", "cn"}, {"type", "calibrate_navigate"}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job cn: field 'calibration': missing")));

  Json rs = {{"id", "rc"}, {"type", "recalibration"}, {"scheme", "fan48"}, {"errors", "fan2021-table7"},
             {"site", {{"latitude_deg", 34.0}}}, {"noise", false}, {"change_at_s", 600.0},
             {"recalibrate_at_s", 900.0}, {"window_s", 1200.0}, {"duration_s", 3600.0}, {"output_interval_s", 60.0},
             {"step", {{"gyro_bias_deg_h", {0.02, -0.01, 0.015}}, {"gyro_scale_factor_ppm", {20, 10, -15}},
                       {"accel_bias_ug", {30, -20, 10}}}}};
  const Json q = run_job(rs);
  for (const char* k : {"A_no_recalibration", "B_recalibrated", "C_reset_old_values"})
    EXPECT_TRUE(q["after_window"][k].contains("max_horizontal_position_error_m")) << k;
  EXPECT_EQ(q["series"]["B"]["t_s"].size(), q["series"]["A"]["t_s"].size());
  EXPECT_NEAR(q["recalibration"]["truth"]["eps_x"].get<double>(), 0.01 + 0.02, 1e-12);  // after the step
  rs["window_s"] = 5000.0;
  EXPECT_THAT([&] { run_job(rs); }, ThrowsMessage<io::InputError>(HasSubstr("job rc: field 'recalibrate_at_s'")));
  rs["window_s"] = 1200.0;
  rs["step"]["accel_bias_ug"] = {1.0, 2.0};
  EXPECT_THAT([&] { run_job(rs); }, ThrowsMessage<io::InputError>(HasSubstr("field 'accel_bias_ug'")));
}

TEST(Job, PsinsRecordIsCalibratedCloserThanPsinsInEveryGroup) {
  const std::string dir = std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/psins-fan48/";
  const Json r = run_job({{"id", "p"}, {"type", "psins_record"}, {"record", dir + "imu.bin"},
                          {"truth_csv", dir + "truth_psins.csv"}, {"estimate_csv", dir + "estimate_psins.csv"},
                          {"site", {{"latitude_deg", 34.0}, {"longitude_deg", 108.9}, {"height_m", 380.0}}},
                          {"with", "all"}, {"reference", "accel"}, {"min_passes", 5}, {"max_passes", 5}});
  EXPECT_EQ(r["record"], "psins-fan48/imu.bin");
  ASSERT_EQ(r["group_errors"]["rinskit"].size(), 9u);
  for (const auto& [group, ours] : r["group_errors"]["rinskit"].items())
    EXPECT_LT(ours.get<double>(), r["group_errors"]["psins"][group].get<double>()) << group;
}

// The at_sea job (pipeline/at_sea.hpp): the voyage's modes and a modulation run with one error
// term, a pure function of the spec, and its bad fields named.
TEST(Job, AtSeaRunsItsModesAndNamesBadFields) {
  Json spec = {{"id", "at_sea/yuan16"}, {"type", "at_sea"}, {"trajectory", "harbour"}, {"scheme", "yuan16"},
               {"errors", "fan2021-table6"}, {"noise", true}, {"seed", 3}, {"rate_hz", 10.0}, {"duration_s", 300.0},
               {"modes", {"inertial", "gnss"}}, {"series_interval_s", 60.0},
               {"gnss", {{"outage_start_s", 120.0}, {"outage_length_s", 60.0}, {"lever_arm_body_m", {0.0, 1.0, 5.0}}}}};
  const Json a = run_job(spec), b = run_job(spec);
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_FALSE(a.contains("schema"));  // embedded in results.json
  EXPECT_EQ(a["modes_run"], (Json{"inertial", "gnss"}));
  EXPECT_EQ(a["series"]["t_s"].size(), 6u);
  EXPECT_DOUBLE_EQ(a["gnss"]["outage_end_s"].get<double>(), 180.0);
  EXPECT_DOUBLE_EQ(a["gnss"]["lever_arm_body_m"]["z"].get<double>(), 5.0);
  Json e = spec;
  e["modes"] = {"inertial"};
  e["base"] = "moored";
  e["noise"] = false;
  e["error_terms"] = {"gyro.asymmetry"};
  e["gyro_asymmetry_ppm"] = 2.0;
  const Json m = run_job(e);
  EXPECT_EQ(m["base"], "moored");
  EXPECT_DOUBLE_EQ(m["gyro_asymmetry_ppm"].get<double>(), 2.0);
  EXPECT_EQ(m["error_terms"], (Json{"gyro.asymmetry"}));
  Json bad = spec;
  bad["modes"] = {"kalman"};
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("job at_sea/yuan16: field 'modes'")));
  bad = spec;
  bad["base"] = "dock";
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'base': unknown base 'dock'")));
  bad = spec;
  bad["error_terms"] = {"gyro.scale"};
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'error_terms'")));
  bad = spec;
  bad["scheme"] = "fan48";
  bad["heading_isolation"] = true;
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'heading_isolation'")));
  bad = spec;
  bad["series_interval_s"] = 0.01;
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("series_interval")));
}

// A calibration at sea is a calibration job with a trajectory, in the calibration request's
// keys (gnss_position_noise_m, gnss_velocity_noise_mps): in service, the 30 states, and a
// site beside the trajectory refused naming the field.
TEST(Job, CalibrationInServiceTakesTheRequestsTrajectoryKeys) {
  Json spec = {{"id", "calibration_at_sea/fan48/600s"}, {"type", "calibration"}, {"trajectory", "harbour"},
               {"scheme", "fan48"}, {"errors", "fan2021-table7"}, {"rate_hz", 20.0}, {"noise", true}, {"seed", 1},
               {"start_after_s", 120.0}, {"duration_s", 720.0}, {"gnss_position_noise_m", 1.0},
               {"gnss_velocity_noise_mps", 0.05}};
  const Json a = run_job(spec);
  EXPECT_EQ(a["states"].size(), 30u);
  EXPECT_TRUE(a["unobserved"].is_array());
  EXPECT_EQ(a["truth"].size(), 21u);
  for (const auto& [name, v] : a["truth"].items()) EXPECT_TRUE(std::isfinite(a["sigma"][name].get<double>())) << name;
  spec["site"] = {{"latitude_deg", 34.0}};
  EXPECT_THAT([&] { run_job(spec); }, ThrowsMessage<io::InputError>(HasSubstr("field 'site'")));
}

TEST(Job, SeaRecalibrationRunsAndNamesBadFields) {
  const Json spec = {{"id", "sea_recalibration/fan48"}, {"type", "sea_recalibration"}, {"trajectory", "harbour"},
                     {"scheme", "fan48"}, {"errors", "fan2021-table7"}, {"rate_hz", 10.0}, {"noise", true},
                     {"seed", 2}, {"step", {{"gyro_bias_deg_h", {0.05, 0.0, 0.0}}, {"accel_bias_ug", {0.0, 50.0, 0.0}}}},
                     {"change_at_s", 300.0}, {"coast_at_s", 900.0}, {"duration_s", 1200.0},
                     {"output_interval_s", 60.0}, {"series_points", 10}};
  const Json a = run_job(spec), b = run_job(spec);
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_FALSE(a.contains("schema"));  // embedded in results.json
  EXPECT_EQ(a["trajectory"], "harbour");
  EXPECT_EQ(a["step"], spec["step"]);
  EXPECT_NEAR(a["states"]["eps_x"]["step"].get<double>(), 0.05, 1e-9);
  EXPECT_NEAR(a["states"]["nabla_y"]["step"].get<double>(), 50.0, 1e-6);
  EXPECT_EQ(a["states"]["dSgx"]["step"].get<double>(), 0.0);
  EXPECT_LE(a["series"]["tracked"]["t_s"].size(), 10u);
  EXPECT_GT(a["tracks"]["lab"]["coast"]["comparisons"].get<int>(), 200);
  Json bad = spec;
  bad["step"]["gyro_drift"] = {1.0, 0.0, 0.0};
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'gyro_drift': unknown step")));
  bad = spec;
  bad["coast_at_s"] = 100.0;  // before the step
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("job sea_recalibration/fan48: field 'duration_s'")));
  bad = spec;
  bad["trajectory"] = "the-moon";
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'trajectory'")));
  bad = spec;
  bad["gnss_position_noise_m"] = 0.0;
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'gnss_position_noise_m'")));
  bad = spec;
  bad.erase("step");
  EXPECT_THAT([&] { run_job(bad); }, ThrowsMessage<io::InputError>(HasSubstr("field 'step': missing")));
}

TEST(Job, BadSpecs) {
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "teleport"}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job x: field 'type': unknown job type 'teleport'; expected one of: modulation")));
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "misalignment"}, {"scheme", "fan48"}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job x: field 'E': missing")));
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "navigation"}, {"run", {{"duration_s", "long"}}}}); },
              ThrowsMessage<io::InputError>(HasSubstr("field 'duration_s'")));
  EXPECT_THAT([] { run_job({{"id", "c"}, {"type", "calibration"}, {"scheme", "fan48"}, {"errors", "fan2021-table7"},
                            {"site", {{"latitude_deg", 34.0}}}, {"start_after_s", 120.0}, {"duration_s", 60.0}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job c: field 'duration_s'")));
  EXPECT_THROW(run_job_text("{not json"), io::InputError);
  EXPECT_THROW(run_job(Json::array()), io::InputError);
}

}  // namespace
}  // namespace rinskit::study
