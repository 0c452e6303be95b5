#include "rinskit/pipeline/run_request.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/errors.hpp"

namespace rinskit::pipeline {
namespace {

// SimulatedRunOptions' member names as the request's keys.
std::string option_key(const std::string& member) {
  if (member == "output_interval") return "output_interval_s";
  if (member == "check_interval") return "check_interval_s";
  if (member == "align_time") return "align_length_s";
  if (member == "coarse_time") return "coarse_length_s";
  return member;
}

}  // namespace

RunRequest run_request(const Json& j, const std::string& origin, const FieldName& name,
                       const RequestObjects* objects) {
  const RequestReader r{j, origin, name};
  r.only({"run", "options", "id", "type", "series"}, "a run request (docs/simulation.md lists them)");
  if (!r.has("run")) r.fail("run", "missing: the run configuration");
  io::RunConfig cfg = run_config_from_json(j.at("run"), origin + " run");

  RunRequest q;
  q.origin = origin;
  q.name = name;
  SimulatedRunOptions& o = q.options;
  const Json none = Json::object();
  const Json& oj = r.has("options") ? j.at("options") : none;
  const RequestReader op{oj, origin, name};
  op.only({"output_interval_s", "check_interval_s", "align_length_s", "coarse_length_s", "samples_per_update",
           "calibration"},
          "a run's options (docs/simulation.md lists them)");
  o.output_interval = op.positive("output_interval_s", o.output_interval);
  o.check_interval = op.positive("check_interval_s", o.check_interval);
  o.align_time = op.positive("align_length_s", o.align_time);
  o.coarse_time = op.positive("coarse_length_s", o.coarse_time);
  o.samples_per_update = op.whole("samples_per_update", o.samples_per_update, 1, 4);
  q.calibration = op.string("calibration", "");
  if (!q.calibration.empty()) o.calibration = io::load_calibration(q.calibration).errors;

  if (cfg.init == "align") {
    if (!cfg.timing.start_after) {
      // Aligning while the turntable turns costs an order of magnitude in position: the default
      // parks it for the alignment.
      cfg.timing.start_after = o.align_time;
      q.notes.push_back(fmt::format("the turntable rests for the {:g} s alignment before the scheme starts ({}; init "
                                    "'truth' starts from the true attitude)",
                                    o.align_time, r.field("start_after_s")));
    } else if (*cfg.timing.start_after < o.align_time) {
      q.notes.push_back(fmt::format(
          "warning: the turntable turns during the alignment ({} {:g} s < {} {:g} s): the fine alignment has no "
          "scale-factor or misalignment states, so expect attitude errors of arcminutes and position errors about ten "
          "times those of a parked alignment",
          r.field("start_after_s"), *cfg.timing.start_after, r.field("align_length_s"), o.align_time));
    }
  }
  q.run = io::resolve_run(cfg, objects != nullptr && objects->scheme ? &*objects->scheme : nullptr,
                          objects != nullptr && objects->errors ? &*objects->errors : nullptr);
  naming_option_fields(origin, name, option_key, [&] {
    samples_in("output_interval", o.output_interval, q.run.config.rate);
    samples_in("check_interval", o.check_interval, q.run.config.rate);
  });
  return q;
}

Json run_request_json(const RunRequest& q) {
  const SimulatedRunOptions& o = q.options;
  Json opts = {{"output_interval_s", o.output_interval},
               {"check_interval_s", o.check_interval},
               {"align_length_s", o.align_time},
               {"coarse_length_s", o.coarse_time},
               {"samples_per_update", o.samples_per_update}};
  if (!q.calibration.empty()) opts["calibration"] = q.calibration;
  return {{"run", run_config_json(q.run.config)}, {"options", opts}};
}

SimulatedRunResult run_request_simulation(const RunRequest& q, const EpochSink& sink, const ProgressFn& progress) {
  return naming_option_fields(q.origin, q.name, option_key,
                              [&] { return run_simulation(q.run, q.options, sink, progress); });
}

std::vector<SimulatedRunResult> run_request_simulation_seeds(const RunRequest& q,
                                                             const std::vector<std::uint64_t>& seeds,
                                                             const SeedEpochSink& sink, const ProgressFn& progress) {
  return naming_option_fields(q.origin, q.name, option_key,
                              [&] { return run_simulation_seeds(q.run, q.options, seeds, sink, progress); });
}

}  // namespace rinskit::pipeline
