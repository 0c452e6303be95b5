// The alignment and navigation requests (pipeline/record_request.hpp): their JSON round trip,
// every bad field named, and one log aligned and navigated the same, bit for bit, by the
// command, the study's job and the library.
#include "rinskit/pipeline/record_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/study/job.hpp"
#include "sim_log.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::pipeline {
namespace {

using ::testing::HasSubstr;

const std::string kFan48 = test::recording("psins-fan48/imu.bin");  // states no site
const Json kFan48Site = {{"latitude_deg", 34.0}, {"longitude_deg", 108.9}, {"height_m", 380.0}};

Json fan48_request() { return {{"record", kFan48}, {"site", kFan48Site}}; }

// A short simulated log with encoder angles, noise and Table 7's errors, and its truth.
struct SimLog {
  test::TempDir dir{"record_request"};
  std::string imu = dir / "sim.csv", truth = dir / "truth.csv";
  SimLog() {
    io::RunConfig c;
    c.scheme = "fan48";
    c.errors = "fan2021-table7";
    c.noise = true;
    c.seed = 7;
    c.duration = 12 * 60.0;
    c.base.heading = 30.0 * units::deg;
    test::write_sim_log(c, imu, truth);
  }
};
const SimLog& sim() {
  static const SimLog s;
  return s;
}

// The message of the error the request throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RecordRequest, AlignmentRequestRoundTripsThroughItsJson) {
  Json j = fan48_request();
  j["align_length_s"] = 50.0;
  j["coarse_length_s"] = 20.0;
  j["gravity_m_s2"] = 9.7965;
  j["samples_per_update"] = 1;
  const AlignmentRequest q = alignment_request(j, "test");
  const Json once = alignment_request_json(q);
  const Json twice = alignment_request_json(alignment_request(once, "test"));
  EXPECT_EQ(once.dump(), twice.dump());
  EXPECT_EQ(once["align_length_s"], 50.0);
  EXPECT_EQ(once["site"]["longitude_deg"], 108.9);
  EXPECT_EQ(q.window.samples_per_update, 1);
  EXPECT_FALSE(q.window.shorten_to_rest);  // a length given: a turn inside it is an error
  EXPECT_NEAR(q.window.gravity_offset, 9.7965 - earth::normal_gravity(34.0 * units::deg, 380.0), 1e-15);
  // The default window: no length written, so the rest detector may shorten it again.
  const Json d = alignment_request_json(alignment_request(fan48_request(), "test"));
  EXPECT_FALSE(d.contains("align_length_s"));
  EXPECT_TRUE(alignment_request(d, "test").window.shorten_to_rest);
}

TEST(RecordRequest, NavigationRequestRoundTripsThroughItsJson) {
  Json j = fan48_request();
  j["init"] = "truth";
  j["truth"] = sim().truth;
  j["output_interval_s"] = 10.0;
  j["zero_velocity_s"] = Json::array({Json::array({0.0, 50.0}), Json::array({100.0, 120.0})});
  j["zero_velocity_noise_mps"] = 0.02;
  j["filter_interval_s"] = 2.0;
  j["noise_model"] = "fan2021-table6";
  j["vertical"] = "damped";
  j["sensor_matrices"] = true;
  const NavigationRequest q = navigation_request(j, "test");
  const Json once = navigation_request_json(q);
  const Json twice = navigation_request_json(navigation_request(once, "test"));
  EXPECT_EQ(once.dump(), twice.dump());
  EXPECT_EQ(once["vertical"], "damped");
  EXPECT_EQ(once["zero_velocity_s"].size(), 2u);
  EXPECT_EQ(q.options.aiding.filter_interval, 2.0);
  EXPECT_TRUE(q.options.aiding.sensor_matrices);
  // Written out, every default is there: the request says what it did.
  const Json d = navigation_request_json(navigation_request(fan48_request(), "test"));
  for (const char* k : {"init", "output_interval_s", "align_start_s", "coarse_length_s", "samples_per_update",
                        "gnss_position_noise_m", "filter_interval_s", "vertical", "damping_ratio"})
    EXPECT_TRUE(d.contains(k)) << k;
  EXPECT_EQ(d["init"], "align");
  EXPECT_EQ(d["vertical"], "hold");
}

TEST(RecordRequest, EveryBadFieldIsNamed) {
  const auto align = [](Json j) { return error_of([&] { alignment_request(j, "req"); }); };
  const auto navigate = [](Json j) { return error_of([&] { navigation_request(j, "req"); }); };
  const auto with = [](const char* k, Json v) {
    Json j = fan48_request();
    j[k] = std::move(v);
    return j;
  };
  EXPECT_THAT(align(with("colour", "red")), HasSubstr("field 'colour': unknown field of an alignment request"));
  EXPECT_THAT(align(with("init", "truth")), HasSubstr("field 'init': applies to a navigation"));
  EXPECT_THAT(align(with("smooth", true)), HasSubstr("field 'smooth': applies to a navigation"));
  EXPECT_THAT(navigate(with("colour", "red")), HasSubstr("field 'colour': unknown field of a navigation request"));
  EXPECT_THAT(align({{"site", kFan48Site}}), HasSubstr("field 'record'"));
  EXPECT_THAT(align({{"record", kFan48}}), HasSubstr("field 'site': "));  // the file states none
  EXPECT_THAT(align(with("align_start_s", "10 s")), HasSubstr("field 'align_start_s': expected a finite number"));
  EXPECT_THAT(align(with("align_start_s", -1.0)), HasSubstr("field 'align_start_s'"));
  EXPECT_THAT(align(with("coarse_length_s", 0.0)), HasSubstr("field 'coarse_length_s'"));
  EXPECT_THAT(align(with("align_length_s", 10.0)), HasSubstr("field 'align_length_s'"));  // shorter than coarse
  EXPECT_THAT(align(with("samples_per_update", 5)), HasSubstr("field 'samples_per_update'"));
  EXPECT_THAT(align(with("samples_per_update", 1.5)), HasSubstr("field 'samples_per_update'"));
  EXPECT_THAT(align(with("gravity_m_s2", 12.0)), HasSubstr("field 'gravity_m_s2'"));
  EXPECT_THAT(align(with("site", {{"latitude_deg", 95.0}})), HasSubstr("field 'site.latitude_deg'"));
  EXPECT_THAT(align(with("site", {{"lat", 34.0}})), HasSubstr("field 'site'"));
  EXPECT_THAT(align(with("scheme", "no-such-scheme")), HasSubstr("field 'scheme'"));
  EXPECT_THAT(align(with("calibration", "/no/such.toml")), HasSubstr("/no/such.toml"));
  EXPECT_THAT(navigate(with("init", "magic")), HasSubstr("field 'init'"));
  EXPECT_THAT(navigate(with("output_interval_s", -1.0)), HasSubstr("field 'output_interval_s'"));
  EXPECT_THAT(navigate(with("filter_interval_s", 0.0)), HasSubstr("field 'filter_interval_s'"));
  EXPECT_THAT(navigate(with("gnss_position_noise_m", -1.0)), HasSubstr("field 'gnss_position_noise_m'"));
  EXPECT_THAT(navigate(with("vertical", "up")), HasSubstr("field 'vertical'"));
  EXPECT_THAT(navigate(with("damping", true)), HasSubstr("field 'damping'"));  // no reference velocity
  EXPECT_THAT(navigate(with("init", "gnss")), HasSubstr("field 'init'"));      // no fixes
  // A caller's spelling of the keys (the command line's flags).
  const FieldName flags = [](const std::string& k) { return k == "align_start_s" ? std::string("--align-start") : k; };
  EXPECT_THAT(error_of([&] { alignment_request(with("align_start_s", -1.0), "command line", flags); }),
              HasSubstr("field '--align-start'"));
  // An error found while aligning names the request's field too: a given length over a turn.
  const AlignmentRequest over_turn = alignment_request(with("align_length_s", 100.0), "req");
  EXPECT_THAT(error_of([&] { run_alignment(over_turn); }), HasSubstr("field 'align_length_s': "));
}

TEST(RecordRequest, AGivenSiteReplacesTheLogsAndSaysSo) {
  Json j = {{"record", sim().imu}};
  const AlignmentRequest own = alignment_request(j, "req");
  EXPECT_TRUE(own.notes.empty());
  j["site"] = {{"latitude_deg", 40.0}};
  const AlignmentRequest given = alignment_request(j, "req");
  EXPECT_DOUBLE_EQ(given.site.lat, 40.0 * units::deg);
  EXPECT_EQ(given.site.lon, own.site.lon);  // the members not given are the log's
  ASSERT_EQ(given.notes.size(), 1u);
  EXPECT_THAT(given.notes[0], HasSubstr("replaces"));
}

// The numbers of an alignment document: everything but the record's name and the request.
Json numbers_of(Json j) {
  for (const char* k : {"schema", "rinskit_version", "record", "request", "notes"}) j.erase(k);
  return j;
}

void expect_same_alignment_everywhere(const Json& request, const std::string& flags) {
  const AlignmentRequest q = alignment_request(request, "test");
  const Json lib = alignment_document(q, run_alignment(q));
  Json spec = request;
  spec["id"] = "a";
  spec["type"] = "alignment";
  const Json job = study::run_job(spec);
  const test::CliResult cli = test::run_cli("align " + flags + " --json");
  ASSERT_EQ(cli.code, 0) << cli.err;
  const Json cmd = Json::parse(cli.out);
  // Bit for bit: the dumped numbers are the shortest round-trip form of each double.
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(job).dump());
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(cmd).dump());
  EXPECT_FALSE(job.contains("request"));  // the spec is the request
  EXPECT_EQ(job["record"], cmd["record"]);
}

TEST(RecordRequest, ThePsinsFan48RecordAlignsTheSameFromTheCommandTheJobAndTheLibrary) {
  Json j = fan48_request();
  j["align_length_s"] = 60.0;
  j["coarse_length_s"] = 30.0;
  expect_same_alignment_everywhere(
      j, "'" + kFan48 + "' --latitude 34 --longitude 108.9 --height '380 m' --align-length 60s --coarse-length 30s");
}

TEST(RecordRequest, ASimulatedLogAlignsTheSameFromTheCommandTheJobAndTheLibrary) {
  Json j = {{"record", sim().imu}, {"truth", sim().truth}, {"align_start_s", 30.0}};
  expect_same_alignment_everywhere(j, "'" + sim().imu + "' --truth '" + sim().truth + "' --align-start 30s");
  // The request took the log's scheme for its encoder angles, and the truth's error is there
  // (the same in all three documents, compared above). Its size is not this test's: over a
  // turning IMU with Table 7's uncalibrated errors the level errors are 26″ and 47″ here.
  const AlignmentRequest q = alignment_request(j, "test");
  EXPECT_TRUE(q.gimbal.turning());
  const AlignmentRun run = run_alignment(q);
  ASSERT_TRUE(run.error.has_value());
  EXPECT_TRUE(run.error->allFinite());
}

void expect_same_navigation_everywhere(const Json& request, const std::string& flags) {
  const NavigationRequest q = navigation_request(request, "test");
  const Json lib = navigation_document(q, run_navigation(q));
  Json spec = request;
  spec["id"] = "n";
  spec["type"] = "log_navigation";
  const Json job = study::run_job(spec);
  test::TempDir d("record_request_nav");
  const std::string summary = d / "summary.json";
  const test::CliResult cli = test::run_cli("navigate " + flags + " --summary '" + summary + "'");
  ASSERT_EQ(cli.code, 0) << cli.err;
  const Json cmd = Json::parse(test::read_file(summary));
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(job).dump());
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(cmd).dump());
  EXPECT_GT(lib["duration_s"].get<double>(), 0.0);
}

TEST(RecordRequest, ThePsinsFan48RecordNavigatesTheSameFromTheCommandTheJobAndTheLibrary) {
  expect_same_navigation_everywhere(fan48_request(), "'" + kFan48 + "' --latitude 34 --longitude 108.9 --height '380 m'");
}

TEST(RecordRequest, ASimulatedLogNavigatesTheSameFromTheCommandTheJobAndTheLibrary) {
  Json j = {{"record", sim().imu}, {"truth", sim().truth}, {"init", "truth"}, {"zero_velocity_s", {{0.0, 120.0}}}};
  expect_same_navigation_everywhere(j, "'" + sim().imu + "' --truth '" + sim().truth + "' --init truth --zupt 0s-120s");
}

}  // namespace
}  // namespace rinskit::pipeline
