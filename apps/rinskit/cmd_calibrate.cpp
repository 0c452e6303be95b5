// rinskit calibrate IMU: systematic calibration of a rotating IMU on a static base (the
// library's calib::calibrate) or in service (pipeline::run_calibration with GNSS fixes or a
// simulated trajectory), and rinskit compensate IMU CAL.toml: the record with a
// calibration's errors removed. The commands parse, call and print; docs/calibration.md.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <map>
#include <string>

#include "commands.hpp"
#include "flags.hpp"
#include <nlohmann/json.hpp>
#include <optional>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/pipeline/calibration_experiments.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/recalibration_request.hpp"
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

// Every flag is optional: what is not given takes the request's default (calibration_request.hpp).
struct CalibrateFlags {
  std::string imu;
  RunFlags run;  // --scheme (and the site) for a file; the whole simulation with --simulate
  bool simulate = false;
  int monte_carlo = 0;
  std::optional<int> threads, passes, min_passes, samples_per_update, seeds_per_covariance;
  std::optional<double> tolerance;
  std::string with, reference, lever_reference, gravity, align_start, align_length, rest_threshold, measure_rate;
  bool measure_position = false;
  bool measure_while_turning = false;
  std::string velocity_noise, position_noise, noise_model, propagation;
  std::string gnss, gnss_position_noise, gnss_velocity_noise, truth;  // in service
  std::string gyro_bias_rw, accel_bias_rw, gyro_matrix_rw, accel_matrix_rw;  // re-calibration
  std::string out;
  std::string curves;
  bool json = false;
};

// The command line's spelling of each key of the request, for its messages.
std::string flag_of(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"record", "imu"}, {"scheme", "--scheme"}, {"errors", "--errors"},
      {"timing", "--dwell/--turn-rate/--turn-acceleration"}, {"start_after_s", "--start-after"},
      {"duration_s", "--duration"}, {"rate_hz", "--rate"}, {"noise", "--noise"}, {"seed", "--seed"},
      {"site", "--latitude/--longitude/--height"}, {"latitude_deg", "--latitude"}, {"longitude_deg", "--longitude"},
      {"height_m", "--height"}, {"attitude", "--pitch/--roll/--heading"}, {"gravity_m_s2", "--gravity"},
      {"with", "--with"}, {"reference", "--reference"}, {"lever_reference", "--lever-reference"},
      {"max_passes", "--passes"}, {"min_passes", "--min-passes"}, {"tolerance", "--tolerance"},
      {"align_start_s", "--align-start"}, {"align_length_s", "--align-length"},
      {"rest_threshold_deg_h", "--rest-threshold"}, {"measure_rate_hz", "--measure-rate"},
      {"measure_position", "--measure-position"}, {"measure_while_turning", "--measure-while-turning"},
      {"velocity_noise_mps", "--velocity-noise"}, {"position_noise_m", "--position-noise"},
      {"noise_model", "--noise-model"}, {"propagation", "--propagation"},
      {"samples_per_update", "--samples-per-update"}, {"curve_interval_s", "--curves"},
      {"runs", "--monte-carlo"}, {"first_seed", "--seed"}, {"threads", "--threads"},
      {"seeds_per_covariance", "--seeds-per-covariance"},
      {"gnss", "--gnss"}, {"gnss_position_noise_m", "--gnss-position-noise"},
      {"gnss_velocity_noise_mps", "--gnss-velocity-noise"}, {"truth_file", "--truth"},
      {"trajectory", "--trajectory"}, {"gyro_bias_random_walk_deg_h_per_sqrt_h", "--gyro-bias-random-walk"},
      {"accel_bias_random_walk_ug_per_sqrt_h", "--accel-bias-random-walk"},
      {"gyro_matrix_random_walk_ppm_per_sqrt_h", "--gyro-matrix-random-walk"},
      {"accel_matrix_random_walk_ppm_per_sqrt_h", "--accel-matrix-random-walk"}};
  const auto it = names.find(key);
  return it == names.end() ? key : it->second;
}

// The request's JSON form from the flags that were given (pipeline/calibration_request.hpp).
pipeline::Json request_of(const CalibrateFlags& f) {
  using io::Dimension;
  const RunFlags& r = f.run;
  pipeline::Json j = pipeline::Json::object();
  if (f.simulate && !f.imu.empty()) throw io::InputError("command line", 0, "--simulate", "give a record or --simulate, not both");
  if (!f.simulate && f.imu.empty())
    throw io::InputError("command line", 0, "imu", "give the IMU record to calibrate, or --simulate");
  if (!f.imu.empty()) j["record"] = f.imu;
  if (!r.scheme.empty()) j["scheme"] = r.scheme;
  if (!r.errors.empty()) j["errors"] = r.errors;
  if (!r.trajectory.empty()) j["trajectory"] = r.trajectory;
  pipeline::Json timing = pipeline::Json::object();
  if (!r.dwell.empty()) timing["dwell_s"] = flag_quantity("--dwell", r.dwell, Dimension::kTime);
  if (!r.turn_rate.empty()) timing["turn_rate_deg_s"] = flag_quantity("--turn-rate", r.turn_rate, Dimension::kAngularRate) / units::deg;
  if (!r.turn_acceleration.empty())
    timing["turn_acceleration_deg_s2"] =
        flag_quantity("--turn-acceleration", r.turn_acceleration, Dimension::kAngularAcceleration) / units::deg;
  if (!timing.empty()) j["timing"] = timing;
  if (!r.start_after.empty()) j["start_after_s"] = flag_quantity("--start-after", r.start_after, Dimension::kTime);
  if (!r.duration.empty()) j["duration_s"] = flag_quantity("--duration", r.duration, Dimension::kTime);
  if (!r.rate.empty()) j["rate_hz"] = flag_quantity("--rate", r.rate + (r.rate.find_first_not_of("0123456789.eE+-") == std::string::npos ? " Hz" : ""), Dimension::kFrequency);
  if (!r.noise.empty()) {
    if (r.noise != "on" && r.noise != "off") throw io::InputError("command line", 0, "--noise", "expected on or off");
    j["noise"] = r.noise == "on";
  }
  if (!r.seed.empty()) {
    std::size_t used = 0;
    unsigned long long seed = 0;
    try {
      seed = std::stoull(r.seed, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != r.seed.size() || r.seed[0] == '-') throw io::InputError("command line", 0, "--seed", "expected a whole number >= 0");
    j[f.monte_carlo > 0 ? "first_seed" : "seed"] = static_cast<double>(seed);
  }
  pipeline::Json site = pipeline::Json::object();
  if (!r.latitude.empty()) site["latitude_deg"] = flag_degrees("--latitude", r.latitude) / units::deg;
  if (!r.longitude.empty()) site["longitude_deg"] = flag_degrees("--longitude", r.longitude) / units::deg;
  if (!r.height.empty()) site["height_m"] = flag_quantity("--height", r.height, Dimension::kLength);
  if (!site.empty()) j["site"] = site;
  pipeline::Json att = pipeline::Json::object();
  if (!r.pitch.empty()) att["pitch_deg"] = flag_degrees("--pitch", r.pitch) / units::deg;
  if (!r.roll.empty()) att["roll_deg"] = flag_degrees("--roll", r.roll) / units::deg;
  if (!r.heading.empty()) att["heading_deg"] = flag_degrees("--heading", r.heading) / units::deg;
  if (!att.empty()) j["attitude"] = att;
  if (!f.gravity.empty()) j["gravity_m_s2"] = flag_quantity("--gravity", f.gravity, Dimension::kAcceleration);
  if (!f.with.empty()) j["with"] = f.with;
  if (!f.reference.empty()) j["reference"] = f.reference;
  if (!f.lever_reference.empty()) j["lever_reference"] = f.lever_reference;
  if (f.passes) j["max_passes"] = *f.passes;
  if (f.min_passes) j["min_passes"] = *f.min_passes;
  if (f.tolerance) j["tolerance"] = *f.tolerance;
  if (!f.align_start.empty()) j["align_start_s"] = flag_quantity("--align-start", f.align_start, Dimension::kTime);
  if (!f.align_length.empty()) j["align_length_s"] = flag_quantity("--align-length", f.align_length, Dimension::kTime);
  if (!f.rest_threshold.empty())
    j["rest_threshold_deg_h"] = flag_quantity("--rest-threshold", f.rest_threshold, Dimension::kAngularRate) / units::deg_per_h;
  if (!f.measure_rate.empty()) j["measure_rate_hz"] = flag_quantity("--measure-rate", f.measure_rate, Dimension::kFrequency);
  if (f.measure_position) j["measure_position"] = true;
  if (f.measure_while_turning) j["measure_while_turning"] = true;
  if (!f.velocity_noise.empty()) j["velocity_noise_mps"] = flag_quantity("--velocity-noise", f.velocity_noise, Dimension::kVelocity);
  if (!f.position_noise.empty()) j["position_noise_m"] = flag_quantity("--position-noise", f.position_noise, Dimension::kLength);
  if (!f.noise_model.empty()) j["noise_model"] = f.noise_model;
  if (!f.propagation.empty()) j["propagation"] = f.propagation;
  if (f.samples_per_update) j["samples_per_update"] = *f.samples_per_update;
  if (!f.gnss.empty()) j["gnss"] = f.gnss;
  if (!f.gnss_position_noise.empty())
    j["gnss_position_noise_m"] = flag_quantity("--gnss-position-noise", f.gnss_position_noise, Dimension::kLength);
  if (!f.gnss_velocity_noise.empty())
    j["gnss_velocity_noise_mps"] = flag_quantity("--gnss-velocity-noise", f.gnss_velocity_noise, Dimension::kVelocity);
  if (!f.truth.empty()) j["truth_file"] = f.truth;
  constexpr double kSqrtH = 60.0;  // √(3600 s)
  if (!f.gyro_bias_rw.empty())
    j["gyro_bias_random_walk_deg_h_per_sqrt_h"] =
        flag_quantity("--gyro-bias-random-walk", f.gyro_bias_rw, Dimension::kRateRandomWalk) * kSqrtH / units::deg_per_h;
  if (!f.accel_bias_rw.empty())
    j["accel_bias_random_walk_ug_per_sqrt_h"] =
        flag_quantity("--accel-bias-random-walk", f.accel_bias_rw, Dimension::kAccelRandomWalk) * kSqrtH / units::ug;
  if (!f.gyro_matrix_rw.empty())
    j["gyro_matrix_random_walk_ppm_per_sqrt_h"] =
        flag_quantity("--gyro-matrix-random-walk", f.gyro_matrix_rw, Dimension::kRatioRandomWalk) * kSqrtH / units::ppm;
  if (!f.accel_matrix_rw.empty())
    j["accel_matrix_random_walk_ppm_per_sqrt_h"] =
        flag_quantity("--accel-matrix-random-walk", f.accel_matrix_rw, Dimension::kRatioRandomWalk) * kSqrtH / units::ppm;
  if (!f.curves.empty()) j["curve_interval_s"] = 10.0;
  if (f.monte_carlo != 0) {
    if (f.monte_carlo < 2) throw io::InputError("command line", 0, "--monte-carlo", "expected at least 2 runs");
    j["runs"] = f.monte_carlo;
  }
  if (f.threads) j["threads"] = *f.threads;
  if (f.seeds_per_covariance) j["seeds_per_covariance"] = *f.seeds_per_covariance;
  return j;
}

void print_result(const calib::CalibrationResult& r, const imu::ImuErrorModel* truth) {
  const filter::StateLayout& L = r.layout;
  if (r.passes.empty())  // in service: one forward pass of the aided filter
    fmt::print("calibrated {} in service ({:.0f} s, aided by GNSS, one forward pass, {:.2f} s)\n", r.record.name,
               r.duration, r.seconds);
  else
    fmt::print("calibrated {} ({:.0f} s, static start {:.0f}-{:.0f} s, {} passes{}, {:.2f} s)\n", r.record.name,
               r.duration, r.static_begin, r.static_end, r.passes.size(),
               r.converged ? ", converged" : ", NOT converged", r.seconds);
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
  fmt::print("Monte Carlo: {} runs ({}), {:.1f} s; NEES of the {} sensor states: mean {:.2f}, 95% bounds {:.2f}-{:.2f} ({})\n",
             r.runs,
             r.seeds_per_covariance > 1 ? fmt::format("one covariance per {} seeds", r.seeds_per_covariance)
                                        : std::string("each seed its own filter"),
             r.seconds, r.dof, r.mean_nees, r.nees_low, r.nees_high,
             r.mean_nees >= r.nees_low && r.mean_nees <= r.nees_high ? "consistent" : "NOT consistent");
  fmt::print("{:<9} {:>12} {:>12} {:>12} {:>12}  unit\n", "state", "truth", "mean error", "spread", "mean 1 sigma");
  for (size_t k = 0; k < r.states.size(); ++k) {
    const calib::StateStatistics& s = r.states[k];
    const calib::StateUnit u = calib::state_unit(r.layout, r.layout.num_nav() + static_cast<int>(k));
    fmt::print("{:<9} {:>12.6f} {:>12.6f} {:>12.6f} {:>12.6f}  {}\n", s.name, s.truth / u.si, s.mean_error / u.si,
               s.std_error / u.si, s.mean_sigma / u.si, u.name);
  }
}

void run_calibrate(const CalibrateFlags& f) {
  const pipeline::CalibrationRequest q = pipeline::calibration_request(request_of(f), "command line", flag_of);
  for (const std::string& n : q.notes) fmt::print(stderr, "rinskit calibrate: note: {}\n", n);
  const std::string where = q.simulation ? "simulation" : f.imu;
  if (q.runs > 0) {
    Progress progress("monte carlo", q.runs);
    calib::MonteCarloResult r;
    try {
      r = pipeline::run_calibration_monte_carlo(q, [&](int done, int) { progress.update(done); });
    } catch (const calib::CalibrationError& e) {
      progress.finish();
      throw io::InputError(where, 0, "", e.what());
    }
    progress.finish();
    if (f.json)
      fmt::print("{}\n", pipeline::monte_carlo_json(r).dump(2));
    else
      print_monte_carlo(r);
    return;
  }
  Progress progress("calibrate", 1000);
  calib::CalibrationResult r;
  try {
    r = pipeline::run_calibration(q, {}, [&](double x) { progress.update(static_cast<std::int64_t>(1000 * x)); });
  } catch (const calib::CalibrationError& e) {
    progress.finish();
    throw io::InputError(where, 0, "", e.what());
  }
  progress.finish();
  if (const std::vector<std::string> un = pipeline::unobserved_states(q, r); !un.empty())
    fmt::print(stderr,
               "rinskit calibrate: note: the voyage did not observe {} (1 sigma above half the prior's): their "
               "estimates stay near the prior's zero (rinskit observability SCHEME --trajectory says which states a "
               "voyage sees)\n",
               fmt::join(un, ", "));
  if (!f.out.empty()) io::write_file_atomically(f.out, io::format_calibration(r, q.scheme));
  if (!f.curves.empty()) io::write_calibration_curves(f.curves, r);
  if (f.json) {
    // With a truth (a simulation's): each state's error against it too.
    fmt::print("{}\n", pipeline::calibration_document(q, r).dump(2));
  } else {
    print_result(r, q.truth ? &*q.truth : nullptr);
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

// The command line's spelling of each key of the re-calibration request, for its messages.
std::string recalibrate_flag_of(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"errors_after", "--errors-after"}, {"calibration_before", "--calibration-before"},
      {"change_at_s", "--change-at"}, {"recalibrate_at_s", "--recalibrate-at"}, {"window_s", "--window"},
      {"output_interval_s", "--output-rate"}, {"max_passes", "--passes"}};
  const auto it = names.find(key);
  return it == names.end() ? flag_of(key) : it->second;
}

// The re-calibration request's JSON form (pipeline/recalibration_request.hpp) from the flags
// that were given; what is not given takes the request's default.
pipeline::Json recalibrate_request_of(const RecalibrateFlags& f) {
  using io::Dimension;
  CalibrateFlags c;  // the run flags as a simulated calibration record's
  c.run = f.run;
  c.simulate = true;
  pipeline::Json j = request_of(c);
  j.erase("start_after_s");
  if (!f.run.start_after.empty()) j["timing"]["start_after_s"] = flag_quantity("--start-after", f.run.start_after, Dimension::kTime);
  if (f.errors_after.empty()) throw io::InputError("command line", 0, "--errors-after", "required: the IMU's errors after the change");
  j["errors_after"] = f.errors_after;
  if (!f.calibration_before.empty()) j["calibration_before"] = f.calibration_before;
  j["change_at_s"] = flag_quantity("--change-at", f.change_at, Dimension::kTime);
  if (!f.recalibrate_at.empty()) j["recalibrate_at_s"] = flag_quantity("--recalibrate-at", f.recalibrate_at, Dimension::kTime);
  j["window_s"] = flag_quantity("--window", f.window, Dimension::kTime);
  // A row a minute unless asked (the request's default is the study job's 100 s).
  const double rate =
      f.output_rate.empty() ? 1.0 / 60.0 : flag_quantity("--output-rate", f.output_rate, Dimension::kFrequency);
  if (!(rate > 0)) throw io::InputError("command line", 0, "--output-rate", "must be > 0 Hz");
  j["output_interval_s"] = 1.0 / rate;
  if (!f.with.empty()) j["with"] = f.with;
  j["max_passes"] = f.passes;
  j["series"] = !f.out.empty();
  return j;
}

void run_recalibrate(const RecalibrateFlags& f) {
  const pipeline::RecalibrationRequest q =
      pipeline::recalibration_request(recalibrate_request_of(f), "command line", recalibrate_flag_of);
  const pipeline::RecalibrationSpec& s = q.spec;
  install_interrupt_handler();
  Progress progress("recalibrate", std::llround(s.duration / s.simulator.dt));
  pipeline::RecalibrationResult r;
  try {
    r = pipeline::run_recalibration(q, [&](std::int64_t done, std::int64_t) {
      progress.update(done);
      return !interrupted();
    }, [] { return !interrupted(); });
  } catch (const calib::CalibrationError& e) {
    progress.finish();
    throw io::InputError("simulation", 0, "", e.what());
  }
  progress.finish();
  const pipeline::Json j = pipeline::recalibration_document(q, r);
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
      "give its site if its header states none; with --simulate the run flags describe the simulation. In service "
      "(docs/aiding.md): a moving-base record with --gnss, or --simulate --trajectory, by the aided filter");
  c->add_option("imu", f.imu, "IMU record (PSINS .imu, rinskit .csv or .bin); or --simulate");
  add_run_flags(c, &f.run, /*with_init=*/false, RunFlagSet::kStaticRecord);
  c->add_flag("--simulate", f.simulate,
              "calibrate a simulation in memory, as the run flags describe it (--scheme, --errors (default "
              "fan2021-table7), --duration (the whole record, default 65 min), --start-after (the rest, default "
              "5min), --seed, ...), and print each state's error against the truth");
  c->add_option("--trajectory", f.run.trajectory,
                "with --simulate: a moving base (a built-in trajectory: harbour, ocean-3d, land; or a trajectory "
                "file), simulated with GNSS fixes at 1 Hz of 1 sigma --gnss-position-noise and --gnss-velocity-noise "
                "and calibrated in service from the simulation's truth (from an alignment on the move with "
                "--align-start/--align-length); --duration defaults to 65 min or the trajectory's length");
  c->add_option("--monte-carlo", f.monte_carlo, "with --simulate: N seeds from --seed on; each state's error statistics and the NEES");
  c->add_option("--threads", f.threads, "Monte Carlo threads (default: all cores)");
  c->add_option("--seeds-per-covariance", f.seeds_per_covariance,
                "with --monte-carlo: seeds calibrated side by side on one covariance, the first of each group driving "
                "it (docs/calibration.md, 'One covariance for many seeds'); 1: every seed its own filter (default 25)");
  c->add_option("--with", f.with,
                "optional states: nonlinearity,lever-arms,time-offset, all or none (default: for --simulate the "
                "optional terms the true errors have, for a record none)");
  c->add_option("--reference", f.reference,
                "triad that defines the IMU frame: gyro (eq. 13: E_g lower triangular, default) or accel (PSINS)");
  c->add_option("--lever-reference", f.lever_reference,
                "with lever-arms: the accelerometer at the reference point, x, y or z (default z)");
  c->add_option("--passes", f.passes, "at most this many passes, 1-20 (default 5)");
  c->add_option("--min-passes", f.min_passes, "at least this many passes (default 1)");
  c->add_option("--tolerance", f.tolerance,
                "stop when every correction of a pass is below this fraction of its 1 sigma (default 0.01)");
  c->add_option("--gravity", f.gravity,
                "a record's local gravity with unit, e.g. '9.79532 m/s^2' (default: the file's, else WGS-84 normal "
                "gravity)");
  c->add_option("--align-start", f.align_start, "start of the rest the filter aligns on, with unit (default '0 s')");
  c->add_option("--align-length", f.align_length,
                "length of that rest, with unit (default: to 1 s before the rest detector's first turn)");
  c->add_option("--rest-threshold", f.rest_threshold,
                "zero-velocity measurements: an interval is a dwell when its mean rate is below Earth rate plus this (default '20 deg/h'; the static start comes from the rest detector)");
  c->add_option("--measure-rate", f.measure_rate, "zero-velocity measurement rate, with unit (default '1 Hz')");
  c->add_flag("--measure-position", f.measure_position, "also measure the known position");
  c->add_flag("--measure-while-turning", f.measure_while_turning,
              "measure zero velocity while turning too (the rotation centre must be the reference point)");
  c->add_option("--velocity-noise", f.velocity_noise, "zero-velocity measurement 1 sigma (default '1e-4 m/s')");
  c->add_option("--position-noise", f.position_noise, "known-position measurement 1 sigma (default '0.1 m')");
  c->add_option("--noise-model", f.noise_model,
                "error model (name or file) whose random walks drive the filter (default 0.002 deg/sqrt(h), 5 ug/sqrt(Hz))");
  c->add_option("--propagation", f.propagation, "fast (default) or exact (slow reference)");
  c->add_option("--gnss", f.gnss,
                "in service: calibrate a moving-base record by the aided filter with these GNSS fixes (docs/aiding.md)");
  c->add_option("--gnss-position-noise", f.gnss_position_noise,
                "in service: each fix's position 1σ per ENU axis, what the filter assumes and, with --trajectory, what "
                "the simulation draws (default '1 m')");
  c->add_option("--gnss-velocity-noise", f.gnss_velocity_noise,
                "in service: each fix's velocity 1σ per ENU axis, as --gnss-position-noise (default '0.05 m/s')");
  c->add_option("--truth", f.truth,
                "in service: a truth CSV whose first row starts the navigation (else an alignment on the move over "
                "--align-start/--align-length, default 10 min)");
  c->add_option("--gyro-bias-random-walk", f.gyro_bias_rw,
                "random walk of the gyro bias states, e.g. '0.001 deg/h/sqrt(h)' (default: --noise-model's): a filter "
                "that keeps re-calibrating (docs/aiding.md)");
  c->add_option("--accel-bias-random-walk", f.accel_bias_rw,
                "random walk of the accelerometer bias states, e.g. '1 ug/sqrt(h)' (default: --noise-model's)");
  c->add_option("--gyro-matrix-random-walk", f.gyro_matrix_rw,
                "random walk of each gyro scale-factor and misalignment state, e.g. '1 ppm/sqrt(h)' (default 0: constant)");
  c->add_option("--accel-matrix-random-walk", f.accel_matrix_rw,
                "random walk of each accelerometer scale-factor and misalignment state, e.g. '1 ppm/sqrt(h)' (default 0)");
  c->add_option("--samples-per-update", f.samples_per_update, "IMU samples per strapdown update, 1-4 (default 2)");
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
  add_run_flags(rc, &h.run, /*with_init=*/false, RunFlagSet::kStaticRecord);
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
