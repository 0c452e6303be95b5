// rinskit simulate: an IMU log (CSV or binary) from a scheme, an error model and a site, with
// the truth beside it. Streams: memory does not grow with the duration.
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/math/units.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct SimulateFlags {
  RunFlags run;
  std::string out, truth, summary;
  std::string truth_rate = "1 Hz";
};

void simulate(const SimulateFlags& f) {
  const io::ResolvedRun run = io::resolve_run(f.run.resolve());
  const io::RunConfig& cfg = run.config;
  const imu::RinsScenario scenario = run.scenario();
  imu::ImuSimulator sim(scenario, run.errors, run.simulator);

  std::int64_t every = 1;
  {
    double tr = 0;
    try {
      tr = io::parse_quantity(f.truth_rate, io::Dimension::kFrequency);
    } catch (const io::QuantityError& e) {
      throw io::InputError("command line", 0, "--truth-rate", e.what());
    }
    const double ratio = cfg.rate / tr;
    if (!(tr > 0) || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || std::round(ratio) < 1)
      throw io::InputError("command line", 0, "--truth-rate",
                           fmt::format("must divide the sampling rate {} Hz, got {} Hz", cfg.rate, tr));
    every = static_cast<std::int64_t>(std::round(ratio));
  }

  // Before any output exists: once a temporary file is there, an interrupt stops cleanly.
  install_interrupt_handler();
  const io::ImuHeader header = run.header();
  const io::LogInfo info = run.info();
  std::unique_ptr<io::ImuWriter> out;
  if (!f.out.empty()) out = io::create_imu_log(f.out, header, info);
  std::unique_ptr<io::TruthWriter> truth;
  if (!f.truth.empty()) {
    truth = std::make_unique<io::TruthWriter>(f.truth, header, every, info);
    truth->write(scenario.at(run.simulator.t0));  // the initial truth, at t0
  }

  Progress progress("simulate", run.samples);
  const auto t_start = std::chrono::steady_clock::now();
  imu::ImuSample s;
  for (std::int64_t k = 1; k <= run.samples; ++k) {
    sim.next(&s);
    if (out) out->write(s);
    if (truth && truth->wants(k)) truth->write(sim.truth());
    if ((k & 0xFFFF) == 0) {
      progress.update(k);
      if (interrupted()) {
        progress.finish();
        fmt::print(stderr, "rinskit: simulate: interrupted; no output written\n");
        throw ExitCode{130};  // the writers' destructors remove their temporary files
      }
    }
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (out) out->commit();
  if (truth) truth->commit();

  const rotation::TurntableMotion& tm = scenario.turntable();
  if (!f.summary.empty()) {
    nlohmann::ordered_json j;
    j["command"] = "simulate";
    j["scheme"] = cfg.scheme;
    j["scheme_period_s"] = tm.period();
    j["errors"] = cfg.errors;
    j["noise"] = cfg.noise;
    std::vector<std::string> terms;  // the error terms that act in this run
    const imu::ErrorMask act = sim.errors().model().active();
    for (std::uint32_t b = 1; b != 0 && b <= imu::kAllTerms; b <<= 1)
      if (act & b) terms.emplace_back(imu::term_name(static_cast<imu::ErrorTerm>(b)));
    j["error_terms"] = terms;
    j["seed"] = cfg.seed;
    j["samples"] = run.samples;
    j["duration_s"] = static_cast<double>(run.samples) * run.simulator.dt;
    j["rate_hz"] = cfg.rate;
    j["dt_s"] = run.simulator.dt;
    j["latitude_deg"] = cfg.base.position.lat / units::deg;
    j["longitude_deg"] = cfg.base.position.lon / units::deg;
    j["height_m"] = cfg.base.position.h;
    j["heading_deg"] = cfg.base.heading / units::deg;
    j["swaying"] = !cfg.base.is_static();
    j["trajectory"] = cfg.trajectory;
    j["heading_isolation"] = run.scheme.turntable.heading_isolation;
    j["out"] = f.out;
    j["truth"] = f.truth;
    j["truth_every_samples"] = every;
    j["wall_time_s"] = wall;
    j["ns_per_sample"] = wall * 1e9 / static_cast<double>(run.samples);
    io::AtomicFile file(f.summary);
    file.write(j.dump(2) + "\n");
    file.commit();
  }
  fmt::print("simulated {} samples ({} s at {} Hz, scheme {}, errors {}, noise {}) in {:.2f} s{}{}\n", run.samples,
             static_cast<double>(run.samples) * run.simulator.dt, cfg.rate, cfg.scheme, cfg.errors,
             cfg.noise ? "on" : "off", wall, f.out.empty() ? "" : " -> " + f.out,
             f.truth.empty() ? "" : ", truth -> " + f.truth);
}

}  // namespace

void register_simulate(CLI::App& app) {
  static SimulateFlags f;
  CLI::App* sub = app.add_subcommand("simulate", "Simulate a rotating IMU: increments with errors, and the truth");
  add_run_flags(sub, &f.run, false);
  sub->add_option("--out", f.out, "IMU log to write: FILE.csv or FILE.bin (+ FILE.bin.json sidecar)");
  sub->add_option("--truth", f.truth, "truth CSV to write (attitudes, velocity, position, gimbal angles)");
  sub->add_option("--truth-rate", f.truth_rate, "rate of the truth lines, dividing the sampling rate (default 1 Hz)");
  sub->add_option("--summary", f.summary, "summary JSON to write");
  on_run(sub, [] { simulate(f); });
}

}  // namespace rinskit::cli
