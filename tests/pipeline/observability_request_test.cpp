// The observability request (pipeline/observability_request.hpp): its JSON form round trip,
// every bad field rejected with its name, and one analysis the same to the last bit through
// the command line, the study's job and the library.
#include "rinskit/pipeline/observability_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/study/job.hpp"
#include "support/cli.hpp"

namespace rinskit::pipeline {
namespace {

using ::testing::HasSubstr;

const char* const kWhere = "test request";

double nan_value() { return std::numeric_limits<double>::quiet_NaN(); }

// A request with every key set away from its default.
Json full_request() {
  return {{"scheme", "yuan16"},
          {"timing", {{"dwell_s", 20.0}, {"turn_rate_deg_s", 12.0}, {"turn_acceleration_deg_s2", 20.0}, {"start_after_s", 5.0}}},
          {"site", {{"latitude_deg", 45.5}, {"height_m", 120.0}, {"gravity_m_s2", 9.8}, {"start", "N,E,D"}}},
          {"sequences", 24},
          {"measure", "velocity"},
          {"rank_tolerance", 1e-10},
          {"som_rotation_step_s", 0.5},
          {"covariance", true},
          {"update_interval_s", 2.0},
          {"velocity_noise_mps", 0.02},
          {"position_noise_m", 0.2},
          {"gyro_arw_rad_sqrt_s", 1e-6},
          {"accel_vrw_m_s_sqrt_s", 1e-4},
          {"cov_rotation_step_s", 0.5},
          {"settle_band", 0.2},
          {"sigma0_si", {{"eps_x", 4.8e-7}, {"dL", 5.0}}},
          {"series", true}};
}

TEST(ObservabilityRequest, JsonRoundTrip) {
  for (const Json& j : {Json{{"scheme", "yuan16"}}, full_request()}) {
    const Json once = observability_request_json(observability_request(j, kWhere));
    const Json twice = observability_request_json(observability_request(once, kWhere));
    EXPECT_EQ(once.dump(), twice.dump());
  }
  // Every key is written, with the defaults of the command line.
  const ObservabilityRequest d = observability_request({{"scheme", "yuan16"}}, kWhere);
  const Json dj = observability_request_json(d);
  EXPECT_EQ(dj.size(), 17u);
  EXPECT_DOUBLE_EQ(dj["site"]["latitude_deg"].get<double>(), 28.2);
  EXPECT_EQ(d.settings.site.latitude, 28.2 * units::deg);
  EXPECT_EQ(dj["measure"], "both");
  EXPECT_EQ(dj["covariance"], true);
  EXPECT_EQ(dj["series"], false);
  EXPECT_EQ(d.settings.cov.rotation_step, 0.2);
  EXPECT_EQ(d.settings.cov.noise.gyro_arw, 0.002 * units::deg_per_sqrt_h);
  // The full request reads back as given.
  const ObservabilityRequest f = observability_request(full_request(), kWhere);
  EXPECT_EQ(f.scheme.steps.front().dwell, 20.0);
  EXPECT_EQ(f.settings.site.sequences, 24);
  EXPECT_EQ(f.settings.som.measure, filter::Measurement::kVelocity);
  EXPECT_EQ(f.settings.cov.measure, filter::Measurement::kVelocity);
  EXPECT_EQ((*f.settings.cov.sigma0)(filter::kGyroBias), 4.8e-7);
  EXPECT_NEAR((*f.settings.cov.sigma0)(filter::kLat) * 6.37e6, 5.0, 0.05);  // 5 m as radians of latitude
  // A study job's id and type are allowed.
  Json job = full_request();
  job["id"] = "observability/yuan16";
  job["type"] = "observability";
  EXPECT_NO_THROW(observability_request(job, kWhere));
}

TEST(ObservabilityRequest, ASchemeObjectStandsForTheName) {
  RequestObjects o;
  o.scheme = io::load_scheme("cal18");
  const ObservabilityRequest q = observability_request(Json::object(), kWhere, {}, &o);
  EXPECT_EQ(q.scheme_name, "cal18");
  EXPECT_EQ(observability_request_json(q)["scheme"], "cal18");
}

// Each bad field is an io::InputError naming the origin and the field.
TEST(ObservabilityRequest, EveryBadFieldIsRejectedWithItsName) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    Json patch;           // its keys replace those of {"scheme": "yuan16"}
    std::string field;    // the field the message must name
  };
  const Case cases[] = {
      {{{"colour", "red"}}, "colour"},
      {{{"site", {{"latitude_deg", 90.5}}}}, "latitude_deg"},
      {{{"site", {{"latitude_deg", -91.0}}}}, "latitude_deg"},
      {{{"site", {{"latitude_deg", nan}}}}, "latitude_deg"},
      {{{"site", {{"latitude_deg", "north"}}}}, "latitude_deg"},
      {{{"site", {{"height_m", 2e5}}}}, "height_m"},
      {{{"site", {{"gravity_m_s2", -9.8}}}}, "gravity_m_s2"},
      {{{"site", {{"start", "N,E,U"}}}}, "start"},
      {{{"site", {{"longitude_deg", 10.0}}}}, "site"},
      {{{"site", 34.0}}, "site"},
      {{{"timing", {{"dwell", 10.0}}}}, "timing"},
      {{{"timing", {{"dwell_s", -10.0}}}}, "timing"},
      {{{"sequences", -1}}, "sequences"},
      {{{"sequences", 2.5}}, "sequences"},
      {{{"measure", "attitude"}}, "measure"},
      {{{"rank_tolerance", 0.0}}, "rank_tolerance"},
      {{{"rank_tolerance", 1.0}}, "rank_tolerance"},
      {{{"som_rotation_step_s", -0.5}}, "som_rotation_step_s"},
      {{{"covariance", "yes"}}, "covariance"},
      {{{"update_interval_s", 0.0}}, "update_interval_s"},
      {{{"velocity_noise_mps", -0.01}}, "velocity_noise_mps"},
      {{{"position_noise_m", nan}}, "position_noise_m"},
      {{{"gyro_arw_rad_sqrt_s", -1e-6}}, "gyro_arw_rad_sqrt_s"},
      {{{"accel_vrw_m_s_sqrt_s", -1e-5}}, "accel_vrw_m_s_sqrt_s"},
      {{{"cov_rotation_step_s", -0.2}}, "cov_rotation_step_s"},
      {{{"settle_band", 1.5}}, "settle_band"},
      {{{"sigma0_si", {{"eps_q", 1.0}}}}, "eps_q"},
      {{{"sigma0_si", {{"eps_x", -1.0}}}}, "eps_x"},
      {{{"sigma0_si", {{"eps_x", 0.0}}}}, "eps_x"},
      {{{"sigma0_si", 1.0}}, "sigma0_si"},
      {{{"series", 1}}, "series"},
      {{{"scheme", "no_such_scheme"}}, "no_such_scheme"},
  };
  for (const Case& c : cases) {
    Json j = {{"scheme", "yuan16"}};
    j.update(c.patch);
    EXPECT_THAT([&] { observability_request(j, kWhere); },
                ::testing::ThrowsMessage<io::InputError>(HasSubstr(c.field)))
        << c.patch.dump();
    EXPECT_THAT([&] { observability_request(j, kWhere); }, ::testing::ThrowsMessage<io::InputError>(HasSubstr(kWhere)))
        << c.patch.dump();
  }
  EXPECT_THAT([] { observability_request(Json::object(), kWhere); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("field 'scheme': missing")));
  EXPECT_THAT([] { observability_request(Json::array(), kWhere); }, ::testing::Throws<io::InputError>());
  // Through a caller's names: the command line's flags.
  const FieldName flags = [](const std::string& k) {
    return k == "site.latitude_deg" ? std::string("--latitude") : k == "rank_tolerance" ? std::string("--rank-tol") : k;
  };
  EXPECT_THAT([&] { observability_request({{"scheme", "yuan16"}, {"site", {{"latitude_deg", 95.0}}}}, kWhere, flags); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("field '--latitude'")));
  EXPECT_THAT([&] { observability_request({{"scheme", "yuan16"}, {"rank_tolerance", 2.0}}, kWhere, flags); },
              ::testing::ThrowsMessage<io::InputError>(HasSubstr("field '--rank-tol'")));
}

// One analysis three ways: `rinskit observability --json`, the study's job and the library's
// request give the same document, every number to the last bit.
TEST(ObservabilityRequest, CommandJobAndLibraryGiveTheSameNumbers) {
  const test::CliResult cli = test::run_cli("observability yuan16 --latitude 34 --sequences 20 --json");
  ASSERT_EQ(cli.code, 0) << cli.err;
  const Json from_cli = Json::parse(cli.out);
  const Json request = {{"scheme", "yuan16"}, {"site", {{"latitude_deg", 34.0}}}, {"sequences", 20}};
  Json spec = request;
  spec["id"] = "observability/yuan16";
  spec["type"] = "observability";
  const Json from_job = study::run_job(spec);
  const Json from_library = observability_document(observability_request(request, kWhere));
  ASSERT_TRUE(from_library.contains("sigma_ratio"));
  EXPECT_EQ(from_library["sequences"], 20);
  EXPECT_EQ(from_cli.dump(), from_library.dump());
  EXPECT_EQ(from_job.dump(), from_library.dump());
  // And with the defaults (the paper's site, one period).
  const test::CliResult d = test::run_cli("observability yuan16 --json");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(Json::parse(d.out).dump(),
            observability_document(observability_request({{"scheme", "yuan16"}}, kWhere)).dump());
  EXPECT_EQ(study::run_job({{"id", "o"}, {"type", "observability"}, {"scheme", "yuan16"}}).dump(),
            observability_document(observability_request({{"scheme", "yuan16"}}, kWhere)).dump());
}

// On a moving base: the voyage's keys, its own checks, and the command's document.
TEST(ObservabilityRequest, AVoyageRoundTripsAndIsTheCommands) {
  const Json voyage = {{"scheme", "fan48"}, {"trajectory", "harbour"}, {"duration_s", 600.0}, {"rate_hz", 10.0}};
  const ObservabilityRequest q = observability_request(voyage, kWhere);
  ASSERT_TRUE(q.voyage.has_value());
  EXPECT_EQ(q.voyage->trajectory, "harbour");
  EXPECT_EQ(q.voyage->gnss_rate, 1.0);
  const Json once = observability_request_json(q);
  EXPECT_EQ(once.dump(), observability_request_json(observability_request(once, kWhere)).dump());
  EXPECT_FALSE(once.contains("site"));

  const test::CliResult cli =
      test::run_cli("observability fan48 --trajectory harbour --duration 10min --rate 10Hz --json");
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(Json::parse(cli.out).dump(), observability_document(q).dump());

  struct Case {
    Json patch;
    std::string field;
  };
  const Case cases[] = {
      {{{"site", {{"latitude_deg", 30.0}}}}, "site.latitude_deg"},  // a static base's key
      {{{"sequences", 10}}, "sequences"},
      {{{"covariance", false}}, "covariance"},
      {{{"duration_s", 30 * 86400.0}}, "duration_s"},                // longer than the voyage
      {{{"duration_s", -1.0}}, "duration_s"},
      {{{"rate_hz", 0.0}}, "rate_hz"},
      {{{"gnss_rate_hz", 6.0}}, "gnss_rate_hz"},                     // above half the rate
      {{{"gnss_position_noise_m", 0.0}}, "gnss_position_noise_m"},
      {{{"gnss_velocity_noise_mps", nan_value()}}, "gnss_velocity_noise_mps"},
      {{{"heading_isolation", "yes"}}, "heading_isolation"},
      {{{"gyro_arw_rad_sqrt_s", -1.0}}, "gyro_arw_rad_sqrt_s"},
      {{{"trajectory", "no_such_voyage"}}, "no_such_voyage"},
      {{{"trajectory", ""}}, "trajectory"},
  };
  for (const Case& c : cases) {
    Json j = voyage;
    j.update(c.patch);
    EXPECT_THAT([&] { observability_request(j, kWhere); }, ::testing::ThrowsMessage<io::InputError>(HasSubstr(c.field)))
        << c.patch.dump();
  }
  // The voyage's keys without a trajectory.
  for (const char* k : {"duration_s", "rate_hz", "gnss_rate_hz", "heading_isolation"}) {
    Json j = {{"scheme", "fan48"}, {k, 1.0}};
    if (std::string(k) == "heading_isolation") j[k] = true;
    EXPECT_THAT([&] { observability_request(j, kWhere); },
                ::testing::ThrowsMessage<io::InputError>(HasSubstr(std::string("field '") + k + "': applies with a trajectory")))
        << k;
  }
}

}  // namespace
}  // namespace rinskit::pipeline
