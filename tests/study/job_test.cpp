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
                          {"window", {{"start_s", 0.0}, {"length_s", 300.0}, {"coarse_s", 60.0}}}});
  EXPECT_NEAR(a["heading_deg"].get<double>(), 90.6, 0.3);
  EXPECT_EQ(a["record"], "lasergyro.imu");
}

TEST(Job, BadSpecsAndCalibrateThenNavigateNotYetAvailable) {
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "teleport"}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job x: field 'type': unknown job type 'teleport'; expected one of: modulation")));
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "misalignment"}, {"scheme", "fan48"}}); },
              ThrowsMessage<io::InputError>(HasSubstr("job x: field 'E': missing")));
  EXPECT_THAT([] { run_job({{"id", "x"}, {"type", "navigation"}, {"run", {{"duration_s", "long"}}}}); },
              ThrowsMessage<io::InputError>(HasSubstr("field 'duration_s'")));
  EXPECT_THAT([] { run_job({{"id", "c"}, {"type", "calibrate_navigate"}}); },
              ThrowsMessage<JobUnavailable>(HasSubstr("not available yet")));
  EXPECT_THROW(run_job_text("{not json"), io::InputError);
  EXPECT_THROW(run_job(Json::array()), io::InputError);
}

}  // namespace
}  // namespace rinskit::study
