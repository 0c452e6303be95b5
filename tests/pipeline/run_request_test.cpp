// The simulated run's request (pipeline/run_request.hpp): its JSON round trip, the parked
// alignment by default, every bad field named, and one run giving the same numbers from the
// command, the study's job and the library.
#include "rinskit/pipeline/run_request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "rinskit/io/errors.hpp"
#include "rinskit/study/job.hpp"
#include "support/cli.hpp"

namespace rinskit::pipeline {
namespace {

using ::testing::HasSubstr;

Json short_run(const std::string& init) {
  io::RunConfig c;
  c.scheme = "fan48";
  c.errors = "fan2021-table6";
  c.duration = 900.0;
  c.init = init;
  c.seed = 3;
  return {{"run", run_config_json(c)}};
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunRequest, ItsJsonFormRoundTrips) {
  Json j = short_run("align");
  j["options"] = {{"output_interval_s", 30.0}, {"align_length_s", 240.0}, {"samples_per_update", 1}};
  const RunRequest q = run_request(j, "test");
  const Json once = run_request_json(q);
  const Json twice = run_request_json(run_request(once, "test"));
  EXPECT_EQ(once.dump(), twice.dump());
  EXPECT_EQ(once["options"]["check_interval_s"], 1.0);  // the defaults written out
  EXPECT_EQ(once["options"]["coarse_length_s"], 60.0);
  EXPECT_EQ(q.options.samples_per_update, 1);
  // A moving base goes through the form too.
  Json m = short_run("truth");
  m["run"]["trajectory"] = "harbour";
  m["run"]["heading_isolation"] = true;
  m["run"]["scheme"] = "yuan16";
  const RunRequest mq = run_request(m, "test");
  EXPECT_EQ(run_request_json(mq)["run"]["trajectory"], "harbour");
  EXPECT_TRUE(mq.run.trajectory != nullptr);
  EXPECT_TRUE(run_request(run_request_json(mq), "test").run.config.heading_isolation);
}

TEST(RunRequest, AnAlignedRunParksTheTurntableForTheAlignmentAndSaysSo) {
  Json j = short_run("align");
  j["options"] = {{"align_length_s", 240.0}};
  const RunRequest parked = run_request(j, "test");
  ASSERT_TRUE(parked.run.config.timing.start_after.has_value());
  EXPECT_EQ(*parked.run.config.timing.start_after, 240.0);
  EXPECT_EQ(parked.run.scheme.start_after, 240.0);
  ASSERT_EQ(parked.notes.size(), 1u);
  EXPECT_THAT(parked.notes[0], HasSubstr("the turntable rests for the 240 s alignment"));
  // Read back from its form, the rest is explicit and nothing more is said.
  EXPECT_TRUE(run_request(run_request_json(parked), "test").notes.empty());
  // A shorter rest is the user's choice, with what it costs.
  j["run"]["timing"] = {{"start_after_s", 60.0}};
  const RunRequest turning = run_request(j, "test");
  EXPECT_EQ(turning.run.scheme.start_after, 60.0);
  ASSERT_EQ(turning.notes.size(), 1u);
  EXPECT_THAT(turning.notes[0], HasSubstr("warning: the turntable turns during the alignment"));
  // From the truth nothing is parked.
  EXPECT_FALSE(run_request(short_run("truth"), "test").run.config.timing.start_after.has_value());
}

TEST(RunRequest, EveryBadFieldIsNamed) {
  const auto bad = [](Json j) { return error_of([&] { run_request(j, "req"); }); };
  Json j = short_run("align");
  EXPECT_THAT(bad(Json::object()), HasSubstr("field 'run': missing"));
  EXPECT_THAT(bad({{"run", j["run"]}, {"colour", 1}}), HasSubstr("field 'colour': unknown field of a run request"));
  Json k = j;
  k["options"] = {{"output_rate", 1.0}};
  EXPECT_THAT(bad(k), HasSubstr("field 'output_rate': unknown field of a run's options"));
  k["options"] = {{"output_interval_s", 0.015}};  // not a whole number of 10-ms samples
  EXPECT_THAT(bad(k), HasSubstr("field 'output_interval_s'"));
  k["options"] = {{"check_interval_s", -1.0}};
  EXPECT_THAT(bad(k), HasSubstr("field 'check_interval_s'"));
  k["options"] = {{"samples_per_update", 5}};
  EXPECT_THAT(bad(k), HasSubstr("field 'samples_per_update'"));
  k["options"] = {{"align_length_s", "5 min"}};
  EXPECT_THAT(bad(k), HasSubstr("field 'align_length_s'"));
  k = j;
  k["run"]["colour"] = 1;
  EXPECT_THAT(bad(k), HasSubstr("field 'colour': unknown field of a run configuration"));
  k = j;
  k["run"]["site"]["lat"] = 1;
  EXPECT_THAT(bad(k), HasSubstr("field 'site.lat'"));
  k = j;
  k["run"]["timing"] = {{"dwell", 5}};
  EXPECT_THAT(bad(k), HasSubstr("field 'timing.dwell'"));
  k = j;
  k["run"]["init"] = "gnss";
  EXPECT_THAT(bad(k), HasSubstr("field 'init'"));
  const FieldName flags = [](const std::string& key) { return key == "samples_per_update" ? std::string("--spu") : key; };
  k = j;
  k["options"] = {{"samples_per_update", 0}};
  EXPECT_THAT(error_of([&] { run_request(k, "command line", flags); }), HasSubstr("field '--spu'"));
}

// The numbers of a run's summary: the run's definition and the maxima, without what only the
// command adds (wall time, memory) and the header.
Json numbers_of(Json j) {
  for (const char* k : {"schema", "rinskit_version", "command", "wall_time_s", "ns_per_sample", "peak_memory_mb",
                        "notes", "series"})
    j.erase(k);
  return j;
}

TEST(RunRequest, OneRunGivesTheSameNumbersFromTheCommandTheJobAndTheLibrary) {
  const Json j = short_run("align");
  const RunRequest q = run_request(j, "test");
  const Json lib = simulated_run_json(q.run, run_request_simulation(q));
  Json spec = j;
  spec["id"] = "n";
  spec["type"] = "navigation";
  const Json job = study::run_job(spec);
  const test::CliResult cli = test::run_cli(
      "run --scheme fan48 --errors fan2021-table6 --duration 15min --init align --seed 3 --json");
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_THAT(cli.err, HasSubstr("the turntable rests for the 300 s alignment"));
  EXPECT_THAT(cli.err, HasSubstr("--start-after"));  // the command names its flag
  const Json cmd = Json::parse(cli.out);
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(job).dump());
  EXPECT_EQ(numbers_of(lib).dump(), numbers_of(cmd).dump());
  EXPECT_GT(lib["max_horizontal_position_error_m"].get<double>(), 0.0);
}

}  // namespace
}  // namespace rinskit::pipeline
