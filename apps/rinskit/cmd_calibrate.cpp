// rinskit calibrate IMU: systematic calibration of a rotating IMU on a static base (the
// library's calib::calibrate), and rinskit compensate IMU CAL.toml: the record with a
// calibration's errors removed. The commands parse, call and print; docs/calibration.md.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "flags.hpp"
#include <nlohmann/json.hpp>
#include <optional>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/pipeline/calibration_experiments.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/units.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct CalibrateFlags {
  std::string imu;
  RunFlags run;  // --scheme and the site for a file; the whole simulation with --simulate
  bool simulate = false;
  int monte_carlo = 0;
  int threads = 0;
  std::string with;
  std::string reference = "gyro";
  std::string lever_reference = "z";
  int passes = 5;
  int min_passes = 1;
  double tolerance = 0.01;
  std::string gravity;
  std::string static_start = "0 s";
  std::string static_end;  // empty: detect
  std::string rest_threshold = "20 deg/h";
  std::string measure_rate = "1 Hz";
  bool measure_position = false;
  bool measure_while_turning = false;
  std::string velocity_noise = "1e-4 m/s";
  std::string position_noise = "0.1 m";
  std::string noise_model;
  std::string propagation = "fast";
  int samples_per_update = 2;
  std::string out;
  std::string curves;
  bool json = false;
};

calib::CalibrationOptions options_of(const CalibrateFlags& f, const earth::Geodetic& site) {
  calib::CalibrationOptions o;
  if (!f.with.empty()) io::parse_layout_options(f.with, &o.states);
  if (f.reference == "gyro")
    o.states.reference = filter::ReferenceTriad::kGyro;
  else if (f.reference == "accel")
    o.states.reference = filter::ReferenceTriad::kAccel;
  else
    throw io::InputError("command line", 0, "--reference", fmt::format("expected gyro or accel, got '{}'", f.reference));
  if (f.lever_reference.size() != 1 || f.lever_reference[0] < 'x' || f.lever_reference[0] > 'z')
    throw io::InputError("command line", 0, "--lever-reference",
                         fmt::format("expected x, y or z (the accelerometer at the reference point), got '{}'",
                                     f.lever_reference));
  o.states.lever_reference = f.lever_reference[0] - 'x';
  o.site = site;
  if (!f.gravity.empty()) o.gravity = flag_quantity("--gravity", f.gravity, io::Dimension::kAcceleration);
  o.static_begin = flag_quantity("--static-start", f.static_start, io::Dimension::kTime);
  if (o.static_begin < 0) throw io::InputError("command line", 0, "--static-start", "must be >= 0 s");
  if (!f.static_end.empty()) {
    o.static_end = flag_quantity("--static-end", f.static_end, io::Dimension::kTime);
    if (!(o.static_end > o.static_begin))
      throw io::InputError("command line", 0, "--static-end", "must be after --static-start");
  }
  o.rest_threshold = flag_quantity("--rest-threshold", f.rest_threshold, io::Dimension::kAngularRate);
  if (!(o.rest_threshold > 0)) throw io::InputError("command line", 0, "--rest-threshold", "must be > 0");
  const double rate = flag_quantity("--measure-rate", f.measure_rate, io::Dimension::kFrequency);
  if (!(rate > 0)) throw io::InputError("command line", 0, "--measure-rate", "must be > 0 Hz");
  o.measurement_interval = 1.0 / rate;
  o.measure_position = f.measure_position;
  o.measure_while_turning = f.measure_while_turning;
  o.velocity_noise = flag_quantity("--velocity-noise", f.velocity_noise, io::Dimension::kVelocity);
  o.position_noise = flag_quantity("--position-noise", f.position_noise, io::Dimension::kLength);
  if (!f.noise_model.empty()) {
    // The filter's process noise: the random walks of an error model.
    o.noise = calib::filter_noise_of(io::load_error_model(f.noise_model));
  }
  if (f.propagation == "fast")
    o.propagation = calib::Propagation::kFast;
  else if (f.propagation == "exact")
    o.propagation = calib::Propagation::kExact;
  else
    throw io::InputError("command line", 0, "--propagation", fmt::format("expected fast or exact, got '{}'", f.propagation));
  if (f.passes < 1 || f.passes > 20) throw io::InputError("command line", 0, "--passes", "expected 1 to 20");
  if (f.min_passes < 1 || f.min_passes > f.passes)
    throw io::InputError("command line", 0, "--min-passes", "expected 1 to --passes");
  o.max_passes = f.passes;
  o.min_passes = f.min_passes;
  if (!(f.tolerance > 0)) throw io::InputError("command line", 0, "--tolerance", "must be > 0");
  o.tolerance = f.tolerance;
  o.samples_per_update = f.samples_per_update;
  return o;
}

void print_result(const calib::CalibrationResult& r, const imu::ImuErrorModel* truth) {
  const filter::StateLayout& L = r.layout;
  fmt::print("calibrated {} ({:.0f} s, static start {:.0f}-{:.0f} s, {} passes{}, {:.2f} s)\n", r.record.name,
             r.duration, r.static_begin, r.static_end, r.passes.size(), r.converged ? ", converged" : ", NOT converged",
             r.seconds);
  for (const calib::PassSummary& p : r.passes)
    fmt::print("  pass {}: largest correction {:.3g} sigma ({}), {} measurements, NIS {:.3g} per row\n", p.pass,
               p.correction, p.largest, p.measurements, p.mean_nis);
  const std::map<std::string, double> err = truth ? io::errors_against(r, *truth) : std::map<std::string, double>{};
  fmt::print("{:<9} {:>14} {:>12}{}  unit\n", "state", "estimate", "1 sigma", truth ? fmt::format(" {:>12}", "error") : "");
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    fmt::print("{:<9} {:>14.6f} {:>12.6f}{}  {}\n", L.name(i), r.estimate(i) / u.si, r.sigma(i) / u.si,
               truth ? fmt::format(" {:>12.6f}", err.at(L.name(i))) : "", u.name);
  }
}

void print_monte_carlo(const calib::MonteCarloResult& r) {
  fmt::print("Monte Carlo: {} runs, {:.1f} s; NEES of the {} sensor states: mean {:.2f}, 95% bounds {:.2f}-{:.2f} ({})\n",
             r.runs, r.seconds, r.dof, r.mean_nees, r.nees_low, r.nees_high,
             r.mean_nees >= r.nees_low && r.mean_nees <= r.nees_high ? "consistent" : "NOT consistent");
  fmt::print("{:<9} {:>12} {:>12} {:>12} {:>12}  unit\n", "state", "truth", "mean error", "spread", "mean 1 sigma");
  for (size_t k = 0; k < r.states.size(); ++k) {
    const calib::StateStatistics& s = r.states[k];
    const calib::StateUnit u = calib::state_unit(r.layout, r.layout.num_nav() + static_cast<int>(k));
    fmt::print("{:<9} {:>12.6f} {:>12.6f} {:>12.6f} {:>12.6f}  {}\n", s.name, s.truth / u.si, s.mean_error / u.si,
               s.std_error / u.si, s.mean_sigma / u.si, u.name);
  }
}

// The record to calibrate: the file, or the simulation the run flags describe.
struct Record {
  calib::RecordOpener open;
  calib::RecordInfo info;
  earth::Geodetic site;
  std::string scheme;
  std::optional<calib::SimulatedRecordSpec> spec;  // --simulate
};

Record record_of(const CalibrateFlags& f) {
  Record r;
  if (f.simulate) {
    if (!f.imu.empty()) throw io::InputError("command line", 0, "--simulate", "give a record or --simulate, not both");
    io::RunConfig cfg = f.run.resolve();
    if (!cfg.timing.start_after) cfg.timing.start_after = 300.0;  // a calibration record starts at rest
    const io::ResolvedRun run = io::resolve_run(cfg);
    const calib::SimulatedRecordSpec spec = pipeline::record_spec(run);
    r.open = calib::simulated_record(spec);
    r.info = calib::simulated_record_info(spec);
    r.site = cfg.base.position;
    r.scheme = run.scheme.name;
    r.spec = spec;
    return r;
  }
  if (f.imu.empty()) throw io::InputError("command line", 0, "imu", "give the IMU record to calibrate, or --simulate");
  if (f.monte_carlo > 0) throw io::InputError("command line", 0, "--monte-carlo", "needs --simulate");
  const std::unique_ptr<io::ImuReader> first = io::open_imu_log(f.imu);
  const io::ImuHeader hd = first->header();
  r.site = site_of(hd, SiteFlags{f.run.latitude, f.run.longitude, f.run.height}, f.imu);
  r.scheme = !f.run.scheme.empty() ? f.run.scheme : hd.scheme;
  const std::string path = f.imu;
  r.open = [path] { return std::unique_ptr<imu::SampleSource>(io::open_imu_log(path)); };
  r.info = calib::RecordInfo{f.imu, hd.dt, hd.t0};
  return r;
}

void run_calibrate(const CalibrateFlags& f) {
  const Record rec = record_of(f);
  calib::CalibrationOptions o = options_of(f, rec.site);
  const std::string where = f.simulate ? "simulation" : f.imu;
  if (f.monte_carlo > 0) {
    calib::MonteCarloOptions mc;
    mc.runs = f.monte_carlo;
    mc.first_seed = rec.spec->simulator.seed;
    mc.threads = f.threads;
    Progress progress("monte carlo", mc.runs);
    mc.progress = [&](int done, int) { progress.update(done); };
    calib::MonteCarloResult r;
    try {
      r = calib::calibration_monte_carlo(*rec.spec, o, mc);
    } catch (const calib::CalibrationError& e) {
      progress.finish();
      throw io::InputError(where, 0, "", e.what());
    }
    progress.finish();
    if (f.json)
      fmt::print("{}", io::monte_carlo_json(r));
    else
      print_monte_carlo(r);
    return;
  }
  Progress progress("calibrate", 1000);
  o.progress = [&](double x) { progress.update(static_cast<std::int64_t>(1000 * x)); };
  calib::CalibrationResult r;
  try {
    r = calib::calibrate(rec.open, rec.info, o);
  } catch (const calib::CalibrationError& e) {
    progress.finish();
    throw io::InputError(where, 0, "", e.what());
  }
  progress.finish();
  if (!f.out.empty()) io::write_file_atomically(f.out, io::format_calibration(r, rec.scheme));
  if (!f.curves.empty()) io::write_calibration_curves(f.curves, r);
  if (f.json) {
    std::string text = io::calibration_json(r, rec.scheme);
    if (rec.spec) {
      // A simulation knows its truth: add each state's error.
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
      j["errors_against_truth"] = io::errors_against(r, rec.spec->errors);
      text = j.dump(2) + "\n";
    }
    fmt::print("{}", text);
  } else {
    print_result(r, rec.spec ? &rec.spec->errors : nullptr);
  }
}

struct CompensateFlags {
  std::string imu, calibration, out;
};

void run_compensate(const CompensateFlags& f) {
  const io::CalibrationFile cal = io::load_calibration(f.calibration);
  const std::unique_ptr<io::ImuReader> rd = io::open_imu_log(f.imu);
  io::ImuHeader hd = rd->header();
  if (!(hd.dt > 0)) throw io::InputError(f.imu, 0, "dt", "the log states no sampling interval");
  imu::Compensator comp(cal.errors, hd.dt);
  io::LogInfo info = {{"compensated_with", f.calibration}, {"source_record", f.imu}};
  const std::unique_ptr<io::ImuWriter> w = io::create_imu_log(f.out, hd, info);
  imu::ImuSample s;
  while (rd->next(s)) {
    comp.apply(&s);
    w->write(s);
  }
  w->commit();
  fmt::print("wrote {} ({} samples, compensated with {})\n", f.out, w->count(), f.calibration);
}

struct RecalibrateFlags {
  RunFlags run;
  std::string errors_after;
  std::string calibration_before;
  std::string change_at = "1d", recalibrate_at, window = "2h";
  std::string output_rate;  // default: a row a minute
  std::string with;
  int passes = 3;
  std::string out;
  bool json = false;
};

void run_recalibrate(const RecalibrateFlags& f) {
  io::RunConfig cfg = f.run.resolve();
  if (f.run.duration.empty()) cfg.duration = 3 * units::day;
  if (f.run.errors.empty()) cfg.errors = "fan2021-table7";
  const calib::SimulatedRecordSpec rec = pipeline::record_spec(io::resolve_run(cfg));
  pipeline::RecalibrationSpec s;
  s.scheme = rec.scheme;
  s.base = rec.base;
  s.simulator = rec.simulator;
  s.before = rec.errors;
  if (f.errors_after.empty()) throw io::InputError("command line", 0, "--errors-after", "required: the IMU's errors after the change");
  s.after = io::load_calibration(f.errors_after).errors;
  s.initial_calibration = f.calibration_before.empty() ? rec.errors : io::load_calibration(f.calibration_before).errors;
  if (!cfg.noise) {
    s.after.mask &= ~imu::kRandomTerms;
    s.initial_calibration.mask &= ~imu::kRandomTerms;
  }
  s.change_at = flag_quantity("--change-at", f.change_at, io::Dimension::kTime);
  s.recalibrate_at = f.recalibrate_at.empty() ? s.change_at + 3600.0
                                              : flag_quantity("--recalibrate-at", f.recalibrate_at, io::Dimension::kTime);
  s.window = flag_quantity("--window", f.window, io::Dimension::kTime);
  s.duration = cfg.duration;
  const double rate =
      f.output_rate.empty() ? 1.0 / 60.0 : flag_quantity("--output-rate", f.output_rate, io::Dimension::kFrequency);
  if (!(rate > 0)) throw io::InputError("command line", 0, "--output-rate", "must be > 0 Hz");
  s.output_interval = 1.0 / rate;
  s.calibration.site = cfg.base.position;
  if (!f.with.empty()) io::parse_layout_options(f.with, &s.calibration.states);
  s.calibration.max_passes = f.passes;
  if (!(s.recalibrate_at >= s.change_at) || !(s.recalibrate_at + s.window < s.duration))
    throw io::InputError("command line", 0, "--recalibrate-at",
                         "expected --change-at <= --recalibrate-at and --recalibrate-at + --window < --duration");
  install_interrupt_handler();
  Progress progress("recalibrate", std::llround(s.duration / s.simulator.dt));
  pipeline::RecalibrationResult r;
  try {
    r = pipeline::recalibration(s, [&](std::int64_t done, std::int64_t) {
      progress.update(done);
      return !interrupted();
    });
  } catch (const calib::CalibrationError& e) {
    progress.finish();
    throw io::InputError("simulation", 0, "", e.what());
  }
  progress.finish();
  const pipeline::Json j = pipeline::recalibration_json(r, s, !f.out.empty());
  if (!f.out.empty()) {
    std::filesystem::create_directories(f.out);
    io::write_file_atomically((std::filesystem::path(f.out) / "recalibration.json").string(), j.dump(2) + "\n");
    std::string csv = "t [h],A no re-calibration [m],B re-calibrated [m],C reset, old values [m]\n";
    for (size_t k = 0; k < r.a.t.size(); ++k)
      csv += fmt::format("{:.6f},{:.3f},{:.3f},{}\n", r.a.t[k] / 3600.0, r.a.horizontal[k], r.b.horizontal[k],
                         k + r.c.t.size() >= r.a.t.size() ? fmt::format("{:.3f}", r.c.horizontal[k + r.c.t.size() - r.a.t.size()]) : "");
    io::write_file_atomically((std::filesystem::path(f.out) / "series.csv").string(), csv);
    io::write_file_atomically((std::filesystem::path(f.out) / "recalibration.toml").string(),
                              io::format_calibration(r.recalibration, s.scheme.name));
  }
  if (f.json) {
    fmt::print("{}", j.dump(2) + "\n");
    return;
  }
  fmt::print("{} running all the time; errors step at {:.1f} h; re-calibrated on [{:.1f} h, {:.1f} h] "
             "({} passes{}):\n",
             s.scheme.name, s.change_at / 3600.0, s.recalibrate_at / 3600.0, (s.recalibrate_at + s.window) / 3600.0,
             r.recalibration.passes.size(), r.recalibration.converged ? ", converged" : ", not converged");
  const auto line = [](const char* what, const pipeline::ErrorStatistics& st) {
    fmt::print("  {:<38} max position error {:8.1f} m ({:.3f} nmi), final {:8.1f} m\n", what, st.max_horizontal,
               st.max_horizontal / units::nmi, st.final_horizontal);
  };
  fmt::print(" after the window:\n");
  line("A  old values, never reset", r.a_after);
  line("B  re-calibrated, navigating on", r.b_after);
  line("C  reset like B, old values", r.c_after);
}

}  // namespace

void register_calibrate(CLI::App& app) {
  static CalibrateFlags f;
  CLI::App* c = app.add_subcommand(
      "calibrate",
      "Systematic calibration of a rotating IMU on a static base: Kalman filter over the record, several passes with "
      "feedback (docs/calibration.md). For a record, --scheme names its scheme and --latitude/--longitude/--height "
      "give its site if its header states none; with --simulate the run flags describe the simulation");
  c->add_option("imu", f.imu, "IMU record (PSINS .imu, rinskit .csv or .bin); or --simulate");
  add_run_flags(c, &f.run, /*with_init=*/false);
  c->add_flag("--simulate", f.simulate,
              "calibrate a simulation in memory, as the run flags describe it (--scheme, --errors, --duration, --seed, "
              "...; --start-after defaults to 5min), and print each state's error against the truth");
  c->add_option("--monte-carlo", f.monte_carlo, "with --simulate: N seeds from --seed on; each state's error statistics and the NEES");
  c->add_option("--threads", f.threads, "Monte Carlo threads (default: all cores)");
  c->add_option("--with", f.with, "optional states: nonlinearity,lever-arms,time-offset or all (default none)");
  c->add_option("--reference", f.reference,
                "triad that defines the IMU frame: gyro (eq. 13: E_g lower triangular, default) or accel (PSINS)");
  c->add_option("--lever-reference", f.lever_reference,
                "with lever-arms: the accelerometer at the reference point, x, y or z (default z)");
  c->add_option("--passes", f.passes, "at most this many passes (default 5)");
  c->add_option("--min-passes", f.min_passes, "at least this many passes (default 1)");
  c->add_option("--tolerance", f.tolerance,
                "stop when every correction of a pass is below this fraction of its 1 sigma (default 0.01)");
  c->add_option("--gravity", f.gravity, "local gravity with unit, e.g. '9.79532 m/s^2' (default: WGS-84 normal gravity)");
  c->add_option("--static-start", f.static_start, "start of the static start, with unit (default '0 s')");
  c->add_option("--static-end", f.static_end, "end of the static start, with unit (default: where the IMU first turns)");
  c->add_option("--rest-threshold", f.rest_threshold,
                "the IMU rests when its mean rate is below Earth rate plus this (default '20 deg/h')");
  c->add_option("--measure-rate", f.measure_rate, "zero-velocity measurement rate, with unit (default '1 Hz')");
  c->add_flag("--measure-position", f.measure_position, "also measure the known position");
  c->add_flag("--measure-while-turning", f.measure_while_turning,
              "measure zero velocity while turning too (the rotation centre must be the reference point)");
  c->add_option("--velocity-noise", f.velocity_noise, "zero-velocity measurement 1 sigma (default '1e-4 m/s')");
  c->add_option("--position-noise", f.position_noise, "known-position measurement 1 sigma (default '0.1 m')");
  c->add_option("--noise-model", f.noise_model,
                "error model (name or file) whose random walks drive the filter (default 0.002 deg/sqrt(h), 5 ug/sqrt(Hz))");
  c->add_option("--propagation", f.propagation, "fast (default) or exact (slow reference)");
  c->add_option("--samples-per-update", f.samples_per_update, "IMU samples per strapdown update, 1-4 (default 2)")
      ->check(CLI::Range(1, 4));
  c->add_option("--out", f.out, "calibration file to write (an error-model file with 1 sigma)");
  c->add_option("--curves", f.curves, "CSV of every state's estimate and 1 sigma over the last pass");
  c->add_flag("--json", f.json, "print the result as JSON");
  on_run(c, [] { run_calibrate(f); });

  static CompensateFlags g;
  CLI::App* k = app.add_subcommand("compensate", "Remove a calibration's errors from an IMU record");
  k->add_option("imu", g.imu, "IMU record (PSINS .imu, rinskit .csv or .bin)")->required();
  k->add_option("calibration", g.calibration, "calibration file (rinskit calibrate --out) or error model")->required();
  k->add_option("--out", g.out, "compensated record to write (.csv or .bin)")->required();
  on_run(k, [] { run_compensate(g); });

  static RecalibrateFlags h;
  CLI::App* rc = app.add_subcommand(
      "recalibrate",
      "Simulate a long static-base run on one running scheme in which the IMU's errors step part-way; the system "
      "re-calibrates on the same scheme without stopping it and navigates on, beside the same run without");
  add_run_flags(rc, &h.run, /*with_init=*/false);
  rc->add_option("--errors-after", h.errors_after, "the IMU's errors after the change (error model or calibration file)")
      ->required();
  rc->add_option("--calibration-before", h.calibration_before,
                 "what the system compensates with at first (default: the errors before the change, --errors)");
  rc->add_option("--change-at", h.change_at, "when the errors step, with unit (default 1d)");
  rc->add_option("--recalibrate-at", h.recalibrate_at, "start of the re-calibration window (default 1 h after the change)");
  rc->add_option("--window", h.window, "re-calibration window, with unit (default 2h)");
  rc->add_option("--output-rate", h.output_rate, "series rate, with unit (default one row a minute)");
  rc->add_option("--with", h.with, "optional calibration states (as calibrate --with)");
  rc->add_option("--passes", h.passes, "calibration passes (default 3)");
  rc->add_option("--out", h.out, "folder for recalibration.json, series.csv and recalibration.toml");
  rc->add_flag("--json", h.json, "print the result as JSON");
  on_run(rc, [] { run_recalibrate(h); });
}

}  // namespace rinskit::cli
