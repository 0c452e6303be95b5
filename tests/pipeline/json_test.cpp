// pipeline JSON: run configurations round-trip, errors name the key, documents carry the schema.
#include "rinskit/pipeline/json.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

TEST(PipelineJson, RunConfigRoundTripsThroughText) {
  io::RunConfig c;
  c.scheme = "yuan16";
  c.errors = "fan2021-table7";
  c.error_terms = {"gyro.bias"};
  c.duration = 7200.0;
  c.rate = 200.0;
  c.seed = 42;
  c.noise = false;
  c.init = "truth";
  c.base.position = {28.2 * units::deg, 112.9 * units::deg, 50.0};
  c.base.heading = 30.0 * units::deg;
  c.base.sway_roll = {3.0 * units::deg, 8.0, 0.5};
  c.timing.dwell = 20.0;
  const Json j = Json::parse(run_config_json(c).dump());
  const io::RunConfig b = run_config_from_json(j, "spec");
  // The text of the re-made configuration is the same: a spec carries a run exactly.
  EXPECT_EQ(run_config_json(b).dump(), j.dump());
  EXPECT_EQ(b.scheme, "yuan16");
  EXPECT_EQ(b.seed, 42u);
  EXPECT_FALSE(b.noise);
  EXPECT_EQ(*b.timing.dwell, 20.0);
  EXPECT_NEAR(b.base.sway_roll.amplitude, 3.0 * units::deg, 1e-15);
  EXPECT_FALSE(b.timing.rate);
}

TEST(PipelineJson, BadRunConfigNamesTheKey) {
  EXPECT_THAT([] { run_config_from_json(Json::parse(R"({"duration_s": "3 d"})"), "job 7"); },
              ::testing::ThrowsMessage<io::InputError>(
                  ::testing::HasSubstr("job 7: field 'duration_s': expected a finite number")));
  EXPECT_THAT([] { run_config_from_json(Json::parse(R"({"site": {"latitude_deg": true}})"), "job"); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'site.latitude_deg'")));
  EXPECT_THROW(run_config_from_json(Json::parse(R"({"seed": -1})"), "job"), io::InputError);
  EXPECT_THROW(run_config_from_json(Json::parse(R"([1])"), "job"), io::InputError);
  EXPECT_THROW(run_config_from_json(Json::parse(R"({"init": "later"})"), "job"), io::InputError);
}

TEST(PipelineJson, ModulationKeysAndSchema) {
  const rotation::Scheme s = io::load_scheme("yuan16");
  const Json j = modulation_json(analysis::analyze_modulation(s), s);
  EXPECT_EQ(j["schema_version"], kSchemaVersion);
  EXPECT_EQ(j["sawtooth_east_mean_symbolic"], "5/2*E13+3/2*E31");
  EXPECT_EQ(j["sequences"].size(), 16u);
  EXPECT_EQ(j["principles"].size(), 6u);
}

TEST(PipelineJson, ErrorStatisticsInTheirUnits) {
  ErrorStatistics s;
  s.add(Vec3(3.0, 4.0, 1.0), Vec3(-0.5, 0.25, 0.0), Vec3(0.0, 0.0, 2.0 * units::arcsec));
  const Json j = error_statistics_json(s);
  EXPECT_DOUBLE_EQ(j["max_horizontal_position_error_m"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(j["max_horizontal_position_error_nmi"].get<double>(), 5.0 / 1852.0);
  EXPECT_DOUBLE_EQ(j["max_abs_velocity_error_mps"]["E"].get<double>(), 0.5);
  EXPECT_NEAR(j["max_attitude_error_arcsec"].get<double>(), 2.0, 1e-12);
  EXPECT_EQ(j["comparisons"], 1);
}

}  // namespace
}  // namespace rinskit::pipeline
