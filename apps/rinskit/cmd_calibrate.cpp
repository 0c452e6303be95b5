// rinskit calibrate IMU: systematic calibration of a rotating IMU on a static base (the
// library's calib::calibrate), and rinskit compensate IMU CAL.toml: the record with a
// calibration's errors removed. The commands parse, call and print; docs/calibration.md.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <string>

#include "commands.hpp"
#include "flags.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/units.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct CalibrateFlags {
  std::string imu;
  std::string scheme;
  std::string with;
  std::string reference = "gyro";
  std::string lever_reference = "z";
  int passes = 5;
  int min_passes = 1;
  double tolerance = 0.01;
  SiteFlags site;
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

calib::CalibrationOptions options_of(const CalibrateFlags& f, const io::ImuHeader& hd) {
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
  o.site = site_of(hd, f.site, f.imu);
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
    const imu::ImuErrorModel m = io::load_error_model(f.noise_model);
    o.noise.gyro_arw = m.gyro.angle_random_walk.maxCoeff();
    o.noise.accel_vrw = m.accel.velocity_random_walk.maxCoeff();
    o.noise.gyro_bias_rw = m.gyro.rate_random_walk.maxCoeff();
    o.noise.accel_bias_rw = m.accel.random_walk.maxCoeff();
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

void print_result(const calib::CalibrationResult& r) {
  const filter::StateLayout& L = r.layout;
  fmt::print("calibrated {} ({:.0f} s, static start {:.0f}-{:.0f} s, {} passes{}, {:.2f} s)\n", r.record.name,
             r.duration, r.static_begin, r.static_end, r.passes.size(), r.converged ? ", converged" : ", NOT converged",
             r.seconds);
  for (const calib::PassSummary& p : r.passes)
    fmt::print("  pass {}: largest correction {:.3g} sigma ({}), {} measurements, NIS {:.3g} per row\n", p.pass,
               p.correction, p.largest, p.measurements, p.mean_nis);
  fmt::print("{:<9} {:>14} {:>12}  unit\n", "state", "estimate", "1 sigma");
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    fmt::print("{:<9} {:>14.6f} {:>12.6f}  {}\n", L.name(i), r.estimate(i) / u.si, r.sigma(i) / u.si, u.name);
  }
}

void run_calibrate(const CalibrateFlags& f) {
  const std::unique_ptr<io::ImuReader> first = io::open_imu_log(f.imu);
  const io::ImuHeader hd = first->header();
  const calib::CalibrationOptions base = options_of(f, hd);
  calib::CalibrationOptions o = base;
  Progress progress("calibrate", 1000);
  o.progress = [&](double x) { progress.update(static_cast<std::int64_t>(1000 * x)); };
  const calib::RecordOpener open = [&] { return std::unique_ptr<imu::SampleSource>(io::open_imu_log(f.imu)); };
  const std::string scheme = !f.scheme.empty() ? f.scheme : hd.scheme;
  calib::CalibrationResult r;
  try {
    r = calib::calibrate(open, calib::RecordInfo{f.imu, hd.dt, hd.t0}, o);
  } catch (const calib::CalibrationError& e) {
    progress.finish();
    throw io::InputError(f.imu, 0, "", e.what());
  }
  progress.finish();
  if (!f.out.empty()) io::write_file_atomically(f.out, io::format_calibration(r, scheme));
  if (!f.curves.empty()) io::write_calibration_curves(f.curves, r);
  if (f.json)
    fmt::print("{}", io::calibration_json(r, scheme));
  else
    print_result(r);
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

}  // namespace

void register_calibrate(CLI::App& app) {
  static CalibrateFlags f;
  CLI::App* c = app.add_subcommand(
      "calibrate",
      "Systematic calibration of a rotating IMU on a static base: Kalman filter over the record, several passes with "
      "feedback (docs/calibration.md)");
  c->add_option("imu", f.imu, "IMU record (PSINS .imu, rinskit .csv or .bin)")->required();
  c->add_option("--scheme", f.scheme, "the record's rotation scheme, for the result (default: the header's)");
  c->add_option("--with", f.with, "optional states: nonlinearity,lever-arms,time-offset or all (default none)");
  c->add_option("--reference", f.reference,
                "triad that defines the IMU frame: gyro (eq. 13: E_g lower triangular, default) or accel (PSINS)");
  c->add_option("--lever-reference", f.lever_reference,
                "with lever-arms: the accelerometer at the reference point, x, y or z (default z)");
  c->add_option("--passes", f.passes, "at most this many passes (default 5)");
  c->add_option("--min-passes", f.min_passes, "at least this many passes (default 1)");
  c->add_option("--tolerance", f.tolerance,
                "stop when every correction of a pass is below this fraction of its 1 sigma (default 0.01)");
  add_site_flags(c, f.site);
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
}

}  // namespace rinskit::cli
