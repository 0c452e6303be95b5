#include "rinskit/pipeline/recalibration_request.hpp"

#include <fmt/format.h>

#include <cmath>

#include "rinskit/pipeline/request_reader.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {


constexpr std::initializer_list<const char*> kKeys = {
    "scheme", "timing", "errors", "errors_after", "step", "calibration_before", "site", "attitude", "rate_hz",
    "noise", "seed", "duration_s", "change_at_s", "recalibrate_at_s", "window_s", "output_interval_s", "series",
    "with", "reference", "max_passes", "min_passes", "tolerance", "curve_interval_s", "gravity_m_s2",
    "align_start_s", "align_length_s", "rest_threshold_deg_h", "measure_rate_hz", "measure_position",
    "measure_while_turning", "velocity_noise_mps", "position_noise_m", "noise_model", "propagation",
    "samples_per_update"};

constexpr std::initializer_list<const char*> kStepKeys = {"gyro_bias_deg_h", "gyro_scale_factor_ppm", "accel_bias_ug",
                                                          "accel_scale_factor_ppm"};

Vec3 vec3_of(const RequestReader& r, const char* key, double unit) {
  if (!r.has(key)) return Vec3::Zero();
  const Json& v = r.j.at(key);
  if (!v.is_array() || v.size() != 3) r.fail(key, "expected 3 numbers (x, y, z)");
  Vec3 x;
  for (int k = 0; k < 3; ++k) {
    const Json& e = v[static_cast<size_t>(k)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) r.fail(key, "expected 3 finite numbers (x, y, z)");
    x(k) = e.get<double>() * unit;
  }
  return x;
}

}  // namespace

imu::ImuErrorModel after_the_step(const Json& step, const imu::ImuErrorModel& before, const std::string& origin,
                                  const FieldName& name) {
  const RequestReader top{Json::object(), origin, name, ""};
  if (!step.is_object()) top.fail("step", "expected an object");
  const std::string where = origin + " step";  // the step's keys by their own names, as a study job's
  const RequestReader s{step, where, name, ""};
  for (const auto& [k, v] : step.items()) {
    bool known = false;
    for (const char* a : kStepKeys) known = known || k == a;
    if (!known)
      s.fail(k, "unknown step (expected gyro_bias_deg_h, gyro_scale_factor_ppm, accel_bias_ug, accel_scale_factor_ppm)");
  }
  imu::ImuErrorModel after = before;
  after.name = before.name + " after the step";
  after.gyro.bias += vec3_of(s, "gyro_bias_deg_h", units::deg_per_h);
  after.gyro.E.diagonal() += vec3_of(s, "gyro_scale_factor_ppm", units::ppm);
  after.accel.bias += vec3_of(s, "accel_bias_ug", units::ug);
  after.accel.K.diagonal() += vec3_of(s, "accel_scale_factor_ppm", units::ppm);
  return after;
}

RecalibrationRequest recalibration_request(const Json& j, const std::string& origin, const FieldName& name,
                                           const RequestObjects* objects) {
  if (!j.is_object()) throw io::InputError(origin, 0, "", "expected an object (the re-calibration request)");
  const RequestReader r{j, origin, name, ""};
  r.only(kKeys, "a re-calibration request (docs/calibration.md lists them)");
  RecalibrationRequest q;
  Json& form = q.form;
  form = Json::object();

  // The simulated run: as a run configuration, resolved as `rinskit simulate` resolves one.
  io::RunConfig cfg;
  cfg.origin = origin;
  cfg.scheme = objects != nullptr && objects->scheme ? objects->scheme->name : r.string("scheme", "fan48");
  cfg.errors = objects != nullptr && objects->errors ? objects->errors->name : r.string("errors", "fan2021-table7");
  form["scheme"] = cfg.scheme;
  form["errors"] = cfg.errors;
  Json timing = Json::object();
  if (r.has("timing")) {
    const RequestReader t = r.object("timing", {"dwell_s", "turn_rate_deg_s", "turn_acceleration_deg_s2", "start_after_s"});
    if (t.has("dwell_s")) cfg.timing.dwell = (timing["dwell_s"] = t.number("dwell_s", 0.0)).get<double>();
    if (t.has("turn_rate_deg_s"))
      cfg.timing.rate = (timing["turn_rate_deg_s"] = t.number("turn_rate_deg_s", 0.0)).get<double>() * units::deg;
    if (t.has("turn_acceleration_deg_s2"))
      cfg.timing.acceleration =
          (timing["turn_acceleration_deg_s2"] = t.number("turn_acceleration_deg_s2", 0.0)).get<double>() * units::deg;
    if (t.has("start_after_s")) cfg.timing.start_after = (timing["start_after_s"] = t.number("start_after_s", 0.0)).get<double>();
  }
  form["timing"] = timing;
  {
    double lat = 34.0, lon = 0.0, h = 0.0;
    if (r.has("site")) {
      const RequestReader s = r.object("site", {"latitude_deg", "longitude_deg", "height_m"});
      lat = s.number("latitude_deg", lat);
      lon = s.number("longitude_deg", lon);
      h = s.number("height_m", h);
      if (!(std::abs(lat) <= 90.0)) s.fail("latitude_deg", fmt::format("must be within -90..90 deg, got {}", lat));
      if (!(std::abs(lon) <= 360.0)) s.fail("longitude_deg", fmt::format("must be within -360..360 deg, got {}", lon));
      if (!(std::abs(h) <= 1e5)) s.fail("height_m", fmt::format("must be within ±100 km, got {} m", h));
    }
    cfg.base.position = earth::Geodetic{lat * units::deg, lon * units::deg, h};
    form["site"] = {{"latitude_deg", lat}, {"longitude_deg", lon}, {"height_m", h}};
    double pitch = 0.0, roll = 0.0, heading = 0.0;
    if (r.has("attitude")) {
      const RequestReader a = r.object("attitude", {"pitch_deg", "roll_deg", "heading_deg"});
      pitch = a.number("pitch_deg", pitch);
      roll = a.number("roll_deg", roll);
      heading = a.number("heading_deg", heading);
      if (!(std::abs(pitch) < 90.0)) a.fail("pitch_deg", fmt::format("must be within -90..90 deg, got {}", pitch));
    }
    cfg.base.pitch = pitch * units::deg;
    cfg.base.roll = roll * units::deg;
    cfg.base.heading = heading * units::deg;
    form["attitude"] = {{"pitch_deg", pitch}, {"roll_deg", roll}, {"heading_deg", heading}};
  }
  cfg.rate = r.positive("rate_hz", 100.0);
  if (cfg.rate > 100000) r.fail("rate_hz", "expected at most 100 kHz");
  form["rate_hz"] = cfg.rate;
  cfg.noise = r.boolean("noise", true);
  form["noise"] = cfg.noise;
  const double seed = r.number("seed", 1.0);
  if (!(seed >= 0) || seed != std::floor(seed) || seed > 9.0e15) r.fail("seed", "expected a whole number >= 0");
  cfg.seed = static_cast<std::uint64_t>(seed);
  form["seed"] = seed;
  cfg.duration = r.positive("duration_s", 3.0 * units::day);
  form["duration_s"] = cfg.duration;
  const io::ResolvedRun run = io::resolve_run(cfg, objects != nullptr && objects->scheme ? &*objects->scheme : nullptr,
                                              objects != nullptr && objects->errors ? &*objects->errors : nullptr);
  const calib::SimulatedRecordSpec rec = record_spec(run);

  RecalibrationSpec& s = q.spec;
  s.scheme = rec.scheme;
  s.base = rec.base;
  s.simulator = rec.simulator;
  s.before = rec.errors;
  if (!cfg.noise) s.before.mask &= ~imu::kRandomTerms;

  // The errors after the change: a file's, or the errors plus a step.
  if (r.has("errors_after") == r.has("step"))
    r.fail("errors_after", "give the IMU's errors after the change: errors_after (an error model or calibration "
                           "file) or step (the errors plus a step), one of them");
  if (r.has("errors_after")) {
    const std::string after = r.string("errors_after", "");
    s.after = io::load_calibration(after).errors;
    form["errors_after"] = after;
  } else {
    s.after = after_the_step(j.at("step"), s.before, origin, name);
    form["step"] = j.at("step");
  }
  if (r.has("calibration_before")) {
    const std::string before = r.string("calibration_before", "");
    s.initial_calibration = io::load_calibration(before).errors;
    form["calibration_before"] = before;
  } else {
    s.initial_calibration = s.before;  // the system knew its IMU before the change
  }
  if (!cfg.noise) {
    s.after.mask &= ~imu::kRandomTerms;
    s.initial_calibration.mask &= ~imu::kRandomTerms;
  }

  // The times.
  s.duration = cfg.duration;
  s.change_at = r.number("change_at_s", 86400.0);
  if (!(s.change_at >= 0)) r.fail("change_at_s", fmt::format("must be >= 0 s, got {}", s.change_at));
  s.recalibrate_at = r.number("recalibrate_at_s", s.change_at + 3600.0);
  if (!(s.recalibrate_at >= s.change_at))
    r.fail("recalibrate_at_s", fmt::format("expected {} <= {}, got {} s before {} s", r.field("change_at_s"),
                                           r.field("recalibrate_at_s"), s.recalibrate_at, s.change_at));
  s.window = r.positive("window_s", 7200.0);
  if (!(s.recalibrate_at + s.window < s.duration))
    r.fail("recalibrate_at_s", fmt::format("expected {} + {} < {}, got {} s + {} s >= {} s", r.field("recalibrate_at_s"),
                                           r.field("window_s"), r.field("duration_s"), s.recalibrate_at, s.window,
                                           s.duration));
  s.output_interval = r.number("output_interval_s", 100.0);
  if (!(s.output_interval >= s.simulator.dt))
    r.fail("output_interval_s", fmt::format("must be at least one sample ({} s), got {} s", s.simulator.dt,
                                            s.output_interval));
  form["change_at_s"] = s.change_at;
  form["recalibrate_at_s"] = s.recalibrate_at;
  form["window_s"] = s.window;
  form["output_interval_s"] = s.output_interval;
  q.series = r.boolean("series", true);
  form["series"] = q.series;

  // The re-calibration's filter (the calibration request's keys).
  calib::CalibrationOptions& o = s.calibration;
  o.site = cfg.base.position;
  const std::string with = r.string("with", "");
  try {
    io::parse_layout_options(with, &o.states);
  } catch (const std::invalid_argument& e) {
    r.fail("with", e.what());
  }
  form["with"] = with;
  if (r.has("gravity_m_s2")) {
    o.gravity = r.at_least_zero("gravity_m_s2", 0.0);  // 0: normal gravity
    form["gravity_m_s2"] = o.gravity;
  }
  o.max_passes = 3;  // the experiment's default (the calibration's is 5)
  read_filter_options(r, &o);
  // The form: the filter's keys with the values they resolved to (the noise model by name).
  form["reference"] = r.string("reference", "gyro");
  form["max_passes"] = o.max_passes;
  form["min_passes"] = o.min_passes;
  form["tolerance"] = o.tolerance;
  form["curve_interval_s"] = o.curve_interval;
  form["align_start_s"] = o.static_begin;
  if (r.has("align_length_s")) form["align_length_s"] = r.number("align_length_s", 0.0);
  form["rest_threshold_deg_h"] = r.number("rest_threshold_deg_h", o.rest_threshold / units::deg_per_h);
  form["measure_rate_hz"] = r.number("measure_rate_hz", 1.0 / o.measurement_interval);
  form["measure_position"] = o.measure_position;
  form["measure_while_turning"] = o.measure_while_turning;
  form["velocity_noise_mps"] = o.velocity_noise;
  form["position_noise_m"] = o.position_noise;
  if (r.has("noise_model")) form["noise_model"] = r.string("noise_model", "");
  form["propagation"] = r.string("propagation", "fast");
  form["samples_per_update"] = o.samples_per_update;
  return q;
}

Json recalibration_request_json(const RecalibrationRequest& r) { return r.form; }

RecalibrationResult run_recalibration(const RecalibrationRequest& r, const ProgressFn& progress,
                                      const std::function<bool()>& keep_going) {
  RecalibrationSpec s = r.spec;
  if (keep_going)
    s.calibration.progress = [keep_going](double) {
      if (!keep_going()) throw Cancelled();
    };
  return recalibration(s, progress);
}

Json recalibration_document(const RecalibrationRequest& r, const RecalibrationResult& result) {
  return recalibration_json(result, r.spec, r.series);
}

}  // namespace rinskit::pipeline
