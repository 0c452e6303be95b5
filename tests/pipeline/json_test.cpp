// pipeline JSON: run configurations round-trip, errors name the key, documents carry the schema.
#include "rinskit/pipeline/json.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/version.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/calib/calibration.hpp"
#include <fstream>
#include <sstream>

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
  EXPECT_EQ(j["schema"], "rinskit.modulation/2");
  EXPECT_EQ(j["rinskit_version"], kVersion);
  EXPECT_EQ(j.begin().key(), "schema");  // the header comes first
  EXPECT_EQ(j["sawtooth_east_mean_symbolic"], "5/2*E13+3/2*E31");
  EXPECT_EQ(j["sequences"].size(), 16u);
  EXPECT_EQ(j["principles"].size(), 6u);
}

TEST(PipelineJson, CalibrationDocumentWithTruth) {
  calib::CalibrationOptions o;
  o.states.nonlinearity = o.states.lever_arms = o.states.time_offset = true;
  o.gravity = 9.7953;
  calib::CalibrationResult r;
  r.layout = filter::StateLayout(o.states);
  r.options = o;
  r.record.name = "rec.bin";
  r.estimate = filter::LayoutVec::Zero(r.layout.size());
  r.sigma = filter::LayoutVec::LinSpaced(r.layout.size(), 1e-9, 1e-6);
  int tGA = -1;
  for (int i = 0; i < r.layout.size(); ++i)
    if (r.layout.name(i) == "tGA") tGA = i;
  ASSERT_GE(tGA, 0);
  r.estimate(tGA) = 5e-3;
  r.passes.resize(2);
  const Json plain = calibration_json(r, "fan48");
  EXPECT_EQ(plain["schema"], "rinskit.calibration/2");
  EXPECT_EQ(plain["rinskit_version"], kVersion);
  EXPECT_EQ(plain["states"].size(), static_cast<size_t>(r.layout.size()));
  EXPECT_EQ(plain["units"]["eps_x"], "deg/h");
  EXPECT_EQ(plain["units"]["tGA"], "ms");
  EXPECT_EQ(plain["units"]["rx_y"], "cm");
  EXPECT_NEAR(plain["estimates"]["tGA"].get<double>(), 5.0, 1e-12);
  EXPECT_EQ(plain["passes"].size(), 2u);
  EXPECT_EQ(plain["reference"], "gyro");
  EXPECT_DOUBLE_EQ(plain["gravity_m_s2"].get<double>(), 9.7953);
  EXPECT_FALSE(plain.contains("gravity_mps2"));
  EXPECT_FALSE(plain.contains("errors_against_truth"));
  // With a truth: its values and estimate − truth, in the same units, in the same document.
  imu::ImuErrorModel truth;
  truth.name = "t";
  truth.gyro.bias = Vec3(0.01, 0.0, 0.0) * units::deg_per_h;
  const Json j = calibration_json(r, "fan48", &truth);
  EXPECT_EQ(j["truth_errors"], "t");
  EXPECT_NEAR(j["truth"]["eps_x"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(j["errors_against_truth"]["eps_x"].get<double>(), -0.01, 1e-12);
  EXPECT_NEAR(j["errors_against_truth"]["tGA"].get<double>(), 5.0, 1e-12);
  // Embedded in another document, a document loses its header.
  const Json e = embedded(j);
  EXPECT_FALSE(e.contains("schema"));
  EXPECT_FALSE(e.contains("rinskit_version"));
  EXPECT_EQ(schema_of(j), "rinskit.calibration/2");
  EXPECT_EQ(schema_of(e), "");
}

// docs/results.md lists every document rinskit writes, by schema id.
TEST(PipelineJson, ResultsPageNamesEverySchema) {
  std::ifstream in(std::string(RINSKIT_SOURCE_DIR) + "/docs/results.md");
  ASSERT_TRUE(in) << "docs/results.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  for (const io::DocumentSchema& d : io::document_schemas())
    EXPECT_NE(page.find("`" + io::schema_id(d) + "`"), std::string::npos) << io::schema_id(d) << " is not in docs/results.md";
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
