// rinskit simulate: an IMU log (CSV or binary) from a scheme, an error model and a site, with
// the truth beside it. Streams: memory does not grow with the duration.
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <memory>
#include <optional>
#include <vector>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flags.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/gnss_file.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct SimulateFlags {
  RunFlags run;
  std::string out, truth, summary;
  std::string truth_rate = "1 Hz";
  std::string gnss, gnss_rate = "1 Hz", gnss_position_noise, gnss_velocity_noise, gnss_outages, gnss_lever_arm;
  std::string velocity_log;
};


// Comma-separated parts of a flag's value.
std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = s.find(c, b);
    out.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) return out;
    b = e + 1;
  }
}

traj::GnssOptions gnss_options(const SimulateFlags& f, std::uint64_t seed) {
  traj::GnssOptions g;
  g.seed = traj::gnss_seed(seed);  // its own stream: the IMU's noise does not change with GNSS
  g.rate = flag_quantity("--gnss-rate", f.gnss_rate, io::Dimension::kFrequency);
  if (!f.gnss_position_noise.empty())
    g.position_noise = flag_quantity("--gnss-position-noise", f.gnss_position_noise, io::Dimension::kLength);
  if (!f.gnss_velocity_noise.empty())
    g.velocity_noise = flag_quantity("--gnss-velocity-noise", f.gnss_velocity_noise, io::Dimension::kVelocity);
  if (!f.gnss_lever_arm.empty()) {
    const auto parts = split(f.gnss_lever_arm, ',');
    if (parts.size() != 3)
      throw io::InputError("command line", 0, "--gnss-lever-arm", "expected x,y,z in the body frame, e.g. 0m,2.5m,12m");
    for (int i = 0; i < 3; ++i) g.lever_arm_b(i) = flag_quantity("--gnss-lever-arm", parts[i], io::Dimension::kLength);
  }
  if (!f.gnss_outages.empty()) g.outages = flag_intervals("--gnss-outages", f.gnss_outages);
  std::string why;
  if (!g.is_valid(&why)) throw io::InputError("command line", 0, "--gnss", why);
  return g;
}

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

  std::optional<traj::GnssSimulator> gnss_sim;
  if (!f.gnss.empty() || !f.velocity_log.empty()) {
    if (!run.trajectory)
      throw io::InputError("command line", 0, f.gnss.empty() ? "--velocity-log" : "--gnss",
                           "GNSS fixes and velocity logs need a moving base: add --trajectory");
    gnss_sim.emplace(run.trajectory, gnss_options(f, cfg.seed));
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

  std::unique_ptr<io::GnssWriter> gnss_out;
  std::unique_ptr<io::VelocityLogWriter> vel_out;
  if (!f.gnss.empty()) gnss_out = std::make_unique<io::GnssWriter>(f.gnss, gnss_sim->options().lever_arm_b, info);
  if (!f.velocity_log.empty()) vel_out = std::make_unique<io::VelocityLogWriter>(f.velocity_log, info);
  // Fixes at k/rate up to the last sample's time (+ a nanosecond of rounding).
  auto emit_gnss = [&](double t_end) {
    while (gnss_sim && gnss_sim->next_time() <= t_end + 1e-9) {
      const double tg = gnss_sim->next_time();
      traj::GnssFix fix;
      if (gnss_sim->next(&fix) && gnss_out) gnss_out->write(fix);
      if (vel_out) vel_out->write(tg, traj::body_velocity(*run.trajectory, tg));
    }
  };
  emit_gnss(run.simulator.t0);

  Progress progress("simulate", run.samples);
  const auto t_start = std::chrono::steady_clock::now();
  imu::ImuSample s;
  for (std::int64_t k = 1; k <= run.samples; ++k) {
    sim.next(&s);
    if (out) out->write(s);
    if (truth && truth->wants(k)) truth->write(sim.truth());
    if (gnss_sim) emit_gnss(s.t);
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
  if (gnss_out) gnss_out->commit();
  if (vel_out) vel_out->commit();

  const rotation::TurntableMotion& tm = scenario.turntable();
  if (!f.summary.empty()) {
    pipeline::SimulationOutputs outs;
    outs.out = f.out;
    outs.truth = f.truth;
    outs.truth_every_samples = every;
    outs.wall_time = wall;
    const pipeline::Json j = pipeline::simulation_json(run, sim.errors().model().active(), tm.period(), outs);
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
  sub->add_option("--gnss", f.gnss, "GNSS fixes CSV to write (with --trajectory; docs/trajectories.md)");
  sub->add_option("--gnss-rate", f.gnss_rate, "rate of the GNSS fixes and the velocity log (default 1 Hz)");
  sub->add_option("--gnss-position-noise", f.gnss_position_noise, "1 sigma per ENU axis, e.g. 2m (default 0)");
  sub->add_option("--gnss-velocity-noise", f.gnss_velocity_noise, "1 sigma per ENU axis, e.g. 0.05m/s (default 0)");
  sub->add_option("--gnss-outages", f.gnss_outages, "intervals without fixes, START-END[,START-END...], e.g. 10min-15min");
  sub->add_option("--gnss-lever-arm", f.gnss_lever_arm, "antenna from the turntable centre, body x,y,z, e.g. 0m,2m,12m");
  sub->add_option("--velocity-log", f.velocity_log, "body-frame velocity CSV to write (a log or DVL, with --trajectory)");
  on_run(sub, [] { simulate(f); });
}

}  // namespace rinskit::cli
