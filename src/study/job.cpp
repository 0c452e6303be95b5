#include "rinskit/study/job.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/psins_calibration.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/noise/noise_fit.hpp"
#include "rinskit/pipeline/allan_run.hpp"
#include "rinskit/pipeline/at_sea.hpp"
#include "rinskit/pipeline/calibration_experiments.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/record_request.hpp"
#include "rinskit/pipeline/run_request.hpp"
#include "rinskit/pipeline/observability_request.hpp"
#include "rinskit/pipeline/recalibration_request.hpp"
#include "rinskit/pipeline/sea_recalibration.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::study {
namespace {

// Fields of a spec, with errors that name the job and the key.
struct Spec {
  const Json& j;
  std::string origin;
  const JobInputs* in = nullptr;  // objects standing for names (run_job_with), or none
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw io::InputError(origin, 0, key, what);
  }
  const Json& at(const char* key) const {
    if (!j.contains(key)) fail(key, "missing");
    return j.at(key);
  }
  std::string string(const char* key) const {
    const Json& v = at(key);
    if (!v.is_string()) fail(key, "expected a string");
    return v.get<std::string>();
  }
  double number(const char* key) const {
    const Json& v = at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "expected a finite number");
    return v.get<double>();
  }
  double number(const char* key, double fallback) const { return j.contains(key) ? number(key) : fallback; }
  bool boolean(const char* key, bool fallback) const {
    if (!j.contains(key)) return fallback;
    if (!j.at(key).is_boolean()) fail(key, "expected true or false");
    return j.at(key).get<bool>();
  }
  Mat3 mat3(const char* key) const {
    const Json& v = at(key);
    if (!v.is_array() || v.size() != 9) fail(key, "expected 9 numbers, row-major");
    Mat3 M;
    for (int k = 0; k < 9; ++k) {
      if (!v[static_cast<size_t>(k)].is_number()) fail(key, "expected 9 numbers, row-major");
      M(k / 3, k % 3) = v[static_cast<size_t>(k)].get<double>();
    }
    return M;
  }
  rotation::TimingOverride timing() const {
    rotation::TimingOverride t;
    if (!j.contains("timing")) return t;
    const Spec s{at("timing"), origin + " timing"};
    if (!s.j.is_object()) fail("timing", "expected an object");
    if (s.j.contains("dwell_s")) t.dwell = s.number("dwell_s");
    if (s.j.contains("turn_rate_deg_s")) t.rate = s.number("turn_rate_deg_s") * units::deg;
    if (s.j.contains("turn_acceleration_deg_s2")) t.acceleration = s.number("turn_acceleration_deg_s2") * units::deg;
    if (s.j.contains("start_after_s")) t.start_after = s.number("start_after_s");
    return t;
  }
  // The objects handed in, as the calibration request takes them (nullptr: none).
  const pipeline::RequestObjects* objects() const {
    if (in == nullptr) return nullptr;
    if (!objects_) {
      pipeline::RequestObjects o;
      o.scheme = in->scheme;
      o.errors = in->errors;
      if (in->record) {
        o.record_name = in->record->name;
        o.open_record = in->record->open;
      }
      objects_ = std::make_shared<pipeline::RequestObjects>(std::move(o));
    }
    return objects_.get();
  }
  mutable std::shared_ptr<pipeline::RequestObjects> objects_{};  // built on first use
  bool has_scheme() const { return (in && in->scheme) || j.contains("scheme"); }
  std::string scheme_name() const { return in && in->scheme ? in->scheme->name : string("scheme"); }
  bool has_errors() const { return (in && in->errors) || j.contains("errors"); }
  imu::ImuErrorModel errors() const { return in && in->errors ? *in->errors : io::load_error_model(string("errors")); }
  bool has_record() const { return (in && in->record) || j.contains("record"); }
  // The record: the object handed in, or the file "record" names.
  RecordSource record() const {
    if (in && in->record) return *in->record;
    const std::string path = string("record");
    return {path, [path] { return io::open_imu_log(path); }};
  }
  rotation::Scheme scheme(const char* key = "scheme") const {
    const bool given = in && in->scheme && std::string(key) == "scheme";
    const std::string name = given ? in->scheme->name : string(key);
    rotation::Scheme s = rotation::with_timing(given ? *in->scheme : io::load_scheme(name), timing());
    try {
      rotation::validate(s);
      rotation::TurntableMotion check(s);
    } catch (const rotation::SchemeError& e) {
      throw io::InputError(origin, 0, "timing", fmt::format("scheme {}: {}", name, e.what()));
    }
    return s;
  }
};

pipeline::ProgressFn progress_of(const KeepGoing& keep_going) {
  if (!keep_going) return {};
  return [keep_going](std::int64_t, std::int64_t) { return keep_going(); };
}

Json modulation_job(const Spec& sp) {
  const rotation::Scheme scheme = sp.scheme();
  const analysis::ModulationReport r = analysis::analyze_modulation(scheme);
  Json j = pipeline::modulation_json(r, scheme);
  // The sawtooth velocity errors with this IMU's gyro matrix: δv = (row · e)·g·T_S.
  const Vec9 e = analysis::e_vector(sp.mat3("gyro_E"));
  const double g = earth::normal_gravity(sp.number("latitude_deg", 0.0) * units::deg, 0.0);
  Json east = Json::array(), north = Json::array();
  double peak_e = 0, peak_n = 0;
  for (size_t k = 0; k < r.sawtooth_east.size(); ++k) {
    const double ve = r.sawtooth_east[k].dot(e) * g * r.ts, vn = r.sawtooth_north[k].dot(e) * g * r.ts;
    east.push_back(ve);
    north.push_back(vn);
    peak_e = std::max(peak_e, std::abs(ve));
    peak_n = std::max(peak_n, std::abs(vn));
  }
  int held = 0;
  for (const auto& p : r.principles) held += p.holds ? 1 : 0;
  j["sawtooth_mps"] = {{"east", east},
                       {"north", north},
                       {"mean_east", r.sawtooth_east_mean.dot(e) * g * r.ts},
                       {"mean_north", r.sawtooth_north_mean.dot(e) * g * r.ts},
                       {"peak_east", peak_e},
                       {"peak_north", peak_n},
                       {"note", "dv after each dwell for the study's gyro E, rotations instantaneous (Table 3)"}};
  j["principles_held"] = held;
  // The drift vector's direction C_n_p·(1,1,1)/√3 over one period (Fig. 2: the cube's corners).
  const rotation::TurntableMotion tm(scheme);
  const double step = sp.number("track_interval_s", 1.0);
  if (!(step > 0)) sp.fail("track_interval_s", "must be positive");
  Json t = Json::array(), x = Json::array(), y = Json::array(), z = Json::array();
  const Vec3 d = Vec3::Ones() / std::sqrt(3.0);
  const long n = std::lround(std::floor(tm.period() / step));
  for (long k = 0; k <= n; ++k) {
    const double tk = static_cast<double>(k) * step;
    const Vec3 v = tm.at(tk).C_b_p * d;
    t.push_back(tk);
    x.push_back(v.x());
    y.push_back(v.y());
    z.push_back(v.z());
  }
  j["drift_track"] = {{"t_s", t}, {"E", x}, {"N", y}, {"U", z},
                      {"note", "C_n_p*(1,1,1)/sqrt(3), n = b level heading North"}};
  return j;
}

Json misalignment_job(const Spec& sp) {
  const rotation::Scheme scheme = sp.scheme();
  analysis::MisalignmentOptions o;
  o.E = sp.mat3("E");
  o.duration = sp.number("duration_s");
  o.interval = sp.number("interval_s");
  if (!(o.interval > 0) || !(o.duration >= 0) || o.duration / o.interval > 1e7)
    sp.fail("interval_s", "expected interval > 0, duration >= 0 and at most 1e7 points");
  const auto series = analysis::misalignment_series(rotation::TurntableMotion(scheme), o);
  Json t = Json::array(), pe = Json::array(), pn = Json::array(), pu = Json::array();
  double max_n = 0, mean_n = 0;
  for (const auto& s : series) {
    t.push_back(s.t);
    pe.push_back(s.phi_n.x() / units::arcsec);
    pn.push_back(s.phi_n.y() / units::arcsec);
    pu.push_back(s.phi_n.z() / units::arcsec);
    max_n = std::max(max_n, std::abs(s.phi_n.y()));
    mean_n += s.phi_n.y();
  }
  if (!series.empty()) mean_n /= static_cast<double>(series.size());
  return {{"scheme", scheme.name},
          {"sign", "paper's (eq. 5)"},
          {"max_abs_phi_N_arcsec", max_n / units::arcsec},
          {"mean_phi_N_arcsec", mean_n / units::arcsec},
          {"series", {{"t_s", t}, {"phi_E_arcsec", pe}, {"phi_N_arcsec", pn}, {"phi_U_arcsec", pu}}}};
}

// The observability request (pipeline/observability_request.hpp) is the spec, less "id" and "type".
Json observability_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::ObservabilityRequest q = pipeline::observability_request(sp.j, sp.origin, {}, sp.objects());
  return pipeline::observability_document(q, keep_going);
}

// A simulated run: the spec is the run request (pipeline/run_request.hpp) with "series".
Json navigation_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::RunRequest q = pipeline::run_request(sp.j, sp.origin, {}, sp.objects());
  const io::ResolvedRun& run = q.run;
  const bool with_series = sp.boolean("series", false);
  std::vector<double> cols[11];
  pipeline::EpochSink sink;
  if (with_series)
    sink = [&](const pipeline::NavEpoch& e) {
      const double v[11] = {e.t,         e.dpos_enu.x(), e.dpos_enu.y(), e.dpos_enu.z(),
                            std::hypot(e.dpos_enu.x(), e.dpos_enu.y()), e.dv_n.x(), e.dv_n.y(), e.dv_n.z(),
                            e.phi.x() / units::arcsec, e.phi.y() / units::arcsec, e.phi.z() / units::arcsec};
      for (int i = 0; i < 11; ++i) cols[i].push_back(v[i]);
    };
  const pipeline::SimulatedRunResult r = pipeline::run_request_simulation(q, sink, progress_of(keep_going));
  Json j = pipeline::simulated_run_json(run, r);
  j = pipeline::embedded(std::move(j));
  j.erase("command");
  if (with_series) {
    static const char* names[11] = {"t_s",         "dE_m",        "dN_m",         "dU_m",
                                    "horizontal_m", "dvE_mps",     "dvN_mps",      "dvU_mps",
                                    "phiE_arcsec", "phiN_arcsec", "phiU_arcsec"};
    Json s = Json::object();
    for (int i = 0; i < 11; ++i) s[names[i]] = cols[i];
    j["series"] = s;
  }
  return j;
}

// A navigation Monte Carlo: the run request (as a navigation job's, without "series") over the
// seeds "seeds" (whole numbers; the run's own "seed" is not used), run side by side on one truth
// (pipeline::run_simulation_seeds). Its result: `rinskit run --monte-carlo`'s document without
// its header and "command": "seeds", "statistics" and "runs", run k a navigation job's result
// (without the series) of seed seeds[k], bit for bit.
Json navigation_monte_carlo_job(const Spec& sp, const KeepGoing& keep_going) {
  if (!sp.j.contains("seeds") || !sp.j["seeds"].is_array() || sp.j["seeds"].empty())
    sp.fail("seeds", "expected an array of one or more whole numbers >= 0");
  std::vector<std::uint64_t> seeds;
  for (const Json& v : sp.j["seeds"]) {
    if (!v.is_number() || !(v.get<double>() >= 0) || v.get<double>() != std::floor(v.get<double>()) ||
        v.get<double>() > 9.0e15)
      sp.fail("seeds", fmt::format("expected whole numbers >= 0, got {}", v.dump()));
    seeds.push_back(v.get<std::uint64_t>());
  }
  Json request = sp.j;
  request.erase("seeds");
  const pipeline::RunRequest q = pipeline::run_request(request, sp.origin, {}, sp.objects());
  const std::vector<pipeline::SimulatedRunResult> r =
      pipeline::run_request_simulation_seeds(q, seeds, {}, progress_of(keep_going));
  Json j = pipeline::embedded(pipeline::run_monte_carlo_json(q.run, seeds, r));
  j.erase("command");
  return j;
}

// The alignment of a recorded log: the spec is the alignment request (pipeline/record_request.hpp),
// less "id" and "type"; the result its document without the header and the request (the spec).
Json alignment_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::AlignmentRequest q = pipeline::alignment_request(sp.j, sp.origin, {}, sp.objects());
  Json j = pipeline::embedded(pipeline::alignment_document(q, pipeline::run_alignment(q, progress_of(keep_going))));
  j.erase("request");
  return j;
}

// The navigation of a recorded log: the spec is the navigation request, the result its
// document without the header and the request.
Json log_navigation_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::NavigationRequest q = pipeline::navigation_request(sp.j, sp.origin, {}, sp.objects());
  Json j = pipeline::embedded(pipeline::navigation_document(q, pipeline::run_navigation(q, {}, progress_of(keep_going))));
  j.erase("request");
  return j;
}

// The noise of a real recording (docs/noise.md): its Allan deviation and the fitted terms
// (pipeline/allan_run.hpp), and each channel's white-noise term (gyro ARW, accelerometer VRW)
// beside the reference error model's ("errors", default fan2021-table6: Table 6's 0.002
// deg/sqrt(h) and rinskit's 5 ug/sqrt(Hz)). "record"; every other key but "id", "type" and
// "errors" is an Allan request option (allan_request_json's keys, e.g. points_per_decade).
Json allan_job(const Spec& sp) {
  const std::string path = sp.string("record");
  const std::string errors = sp.j.contains("errors") ? sp.string("errors") : "fan2021-table6";
  Json options = sp.j;
  for (const char* k : {"id", "type", "record", "errors"}) options.erase(k);
  const pipeline::AllanRequest request = pipeline::allan_request_from_json(options, sp.origin);
  const imu::ImuErrorModel reference = io::load_error_model(errors);
  const pipeline::AllanAnalysis a = pipeline::analyse_allan_log(path, request);
  Json j = pipeline::embedded(pipeline::allan_json(a));  // no wall time: a.seconds is not in it
  const std::string record = std::filesystem::path(path).filename().string();
  j["source"] = record;  // not the path: the result is the same wherever the study runs
  j["record"] = record;
  Json channels = Json::array();
  for (int ch = 0; ch < noise::kChannels; ++ch) {
    const bool gyro = ch < 3;
    const Json& c = j[noise::channel_name(ch)];
    const char* key = noise::term_key(noise::kRandomWalk, gyro);
    const double ref = gyro ? reference.gyro.angle_random_walk(ch) / units::deg_per_sqrt_h
                            : reference.accel.velocity_random_walk(ch - 3) / units::ug_per_sqrt_hz;
    const Json& fitted = c["fit"][key];
    Json identifiable = Json::array();
    for (const auto& [term, t] : c["fit"].items())
      if (!t.is_null()) identifiable.push_back(term);
    Json row = {{"channel", noise::channel_name(ch)},
                {"term", key},
                {"unit", gyro ? "deg/sqrt(h)" : "ug/sqrt(Hz)"},
                {"fitted", fitted},
                {"reference", ref},
                {"ratio", !fitted.is_null() && ref > 0 ? Json(fitted["value"].get<double>() / ref) : Json(nullptr)},
                {"identifiable", identifiable},
                {"rms_residual", c["fit_rms_residual"]},
                {"poor_fit", c["fit_rms_residual"].get<double>() > noise::kPoorFitResidual}};
    if (fitted.is_null()) row["not_identified_because"] = c["fit_notes"][key];
    if (c.contains("fit_status")) row["fit_status"] = c["fit_status"];
    channels.push_back(row);
  }
  j["comparison"] = {{"reference_errors", reference.name},
                     {"poor_fit_residual", noise::kPoorFitResidual},
                     {"channels", channels}};
  return j;
}

// ---- Calibration jobs (calib/calibration.hpp, calib/monte_carlo.hpp,
// pipeline/calibration_experiments.hpp): the library's pipelines and JSON, without wall times.

// results.json holds no times (a study resumed gives the same file as one run straight
// through): the calibration JSON's wall time and the seconds of each pass go.
void drop_times(Json* j) {
  if (j->is_object()) {
    j->erase("wall_time_s");
    if (j->contains("passes") && (*j)["passes"].is_array())
      for (Json& p : (*j)["passes"])
        if (p.is_object()) p.erase("seconds");
    for (auto& [k, v] : j->items()) drop_times(&v);
  } else if (j->is_array()) {
    for (Json& v : *j) drop_times(&v);
  }
}

Json without_times(Json j) {
  drop_times(&j);
  return j;
}

// The convergence curves of the last pass (Fig. 8): each sensor state's estimate and 1σ.
Json curves_json(const calib::CalibrationResult& r, const Json& truth) {
  Json params = Json::object();
  for (int i = r.layout.num_nav(); i < r.layout.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(r.layout, i);
    Json e = Json::array(), s = Json::array();
    for (std::size_t k = 0; k < r.curves.t.size(); ++k) {
      e.push_back(r.curves.estimate[k](i) / u.si);
      s.push_back(r.curves.sigma[k](i) / u.si);
    }
    Json p = {{"estimate", e}, {"sigma", s}};
    if (truth.contains(r.layout.name(i))) p["truth"] = truth.at(r.layout.name(i));
    p["unit"] = u.name;
    params[r.layout.name(i)] = p;
  }
  return {{"t_s", r.curves.t}, {"parameters", params}};
}

// Table 7, Fig. 8 and the 1σ against duration, and the calibration of a recorded file: the
// calibration request (pipeline/calibration_request.hpp) is the spec, less "id" and "type".
Json calibration_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::CalibrationRequest q = pipeline::calibration_request(sp.j, sp.origin, {}, sp.objects());
  const calib::CalibrationResult r = pipeline::run_calibration(q, keep_going);
  Json j = without_times(pipeline::calibration_document(q, r));
  if (q.options.curve_interval > 0) j["series"] = curves_json(r, j.contains("truth") ? j["truth"] : Json::object());
  return j;
}

// The Monte Carlo of a calibration over seeds first_seed … first_seed + runs − 1.
Json calibration_monte_carlo_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::CalibrationRequest q = pipeline::calibration_request(sp.j, sp.origin, {}, sp.objects());
  if (q.runs < 2) sp.fail("runs", "expected 2 to 100000 runs");
  Json j = without_times(pipeline::monte_carlo_json(pipeline::run_calibration_monte_carlo(q, {}, keep_going)));
  j["scheme"] = q.scheme;
  j["truth_errors"] = q.truth->name;
  j["duration_s"] = q.simulation->duration;
  j["static_start_s"] = q.simulation->scheme.start_after;
  j["first_seed"] = q.first_seed;
  return j;
}

// The paper's experiments (a)-(c): calibrate a simulated record ("calibration": the record
// and options as a calibration job's), compensate, navigate "run" with and without it.
Json calibrate_navigate_job(const Spec& sp, const KeepGoing& keep_going) {
  const Spec cs{sp.at("calibration"), sp.origin + " calibration"};
  if (!cs.j.is_object()) sp.fail("calibration", "expected an object (the calibration record and options)");
  const pipeline::CalibrationRequest q = pipeline::calibration_request(cs.j, cs.origin);
  if (!q.simulation) cs.fail("record", "the calibration of an experiment is simulated: give no record");
  const calib::SimulatedRecordSpec& rec = *q.simulation;
  calib::CalibrationOptions o = q.options;
  if (keep_going)
    o.progress = [keep_going](double) {
      if (!keep_going()) throw pipeline::Cancelled();
    };
  const io::ResolvedRun run = io::resolve_run(pipeline::run_config_from_json(sp.at("run"), sp.origin));
  pipeline::SimulatedRunOptions so;
  so.output_interval = sp.number("output_interval_s", 100.0);
  if (!(so.output_interval >= run.simulator.dt)) sp.fail("output_interval_s", "must be at least one sample");
  const pipeline::CalibrateNavigateResult r =
      pipeline::calibrate_then_navigate(rec, o, run, so, progress_of(keep_going));
  Json j = pipeline::calibrate_navigate_json(r, run, rec.scheme.name, sp.boolean("series", true));
  drop_times(&j);
  j = pipeline::embedded(std::move(j));
  j["navigation"].erase("command");
  j["calibration"] = without_times(pipeline::embedded(pipeline::calibration_json(r.calibration, rec.scheme.name, &rec.errors)));
  j["navigation_scheme"] = run.scheme.name;
  return j;
}

Vec3 vec3_of(const Spec& sp, const char* key, double unit) {
  if (!sp.j.contains(key)) return Vec3::Zero();
  const Json& v = sp.j.at(key);
  if (!v.is_array() || v.size() != 3) sp.fail(key, "expected 3 numbers (x, y, z)");
  Vec3 x;
  for (int k = 0; k < 3; ++k) {
    if (!v[static_cast<size_t>(k)].is_number()) sp.fail(key, "expected 3 numbers (x, y, z)");
    x(k) = v[static_cast<size_t>(k)].get<double>() * unit;
  }
  return x;
}

// The IMU's errors after the spec's "step" (pipeline::after_the_step).
imu::ImuErrorModel after_the_step(const Spec& sp, const imu::ImuErrorModel& before) {
  return pipeline::after_the_step(sp.at("step"), before, sp.origin);
}

// The point of a unified scheme: the IMU's errors step while the scheme runs; the system
// re-calibrates on a window of the same running scheme. The re-calibration request
// (pipeline/recalibration_request.hpp) is the spec, less "id" and "type".
Json recalibration_job(const Spec& sp, const KeepGoing& keep_going) {
  const pipeline::RecalibrationRequest q = pipeline::recalibration_request(sp.j, sp.origin, {}, sp.objects());
  const pipeline::RecalibrationSpec& s = q.spec;
  const pipeline::RecalibrationResult r = pipeline::run_recalibration(q, progress_of(keep_going), keep_going);
  Json j = pipeline::recalibration_document(q, r);
  drop_times(&j);
  j = pipeline::embedded(std::move(j));
  j["errors"] = s.before.name;
  if (sp.j.contains("step"))
    j["step"] = sp.at("step");
  else
    j["errors_after"] = sp.string("errors_after");
  j["recalibration"] = without_times(pipeline::embedded(pipeline::calibration_json(r.recalibration, s.scheme.name, &s.after)));
  return j;
}

// The worst error of each group of parameters, in its unit (calib::group_errors).
Json group_errors_json(const calib::GroupErrors& g) {
  return {{"gyro_scale_factor_ppm", g.gyro_scale_factor / units::ppm},
          {"gyro_misalignment_arcsec", g.gyro_misalignment / units::arcsec},
          {"accel_scale_factor_ppm", g.accel_scale_factor / units::ppm},
          {"accel_misalignment_arcsec", g.accel_misalignment / units::arcsec},
          {"gyro_bias_deg_h", g.gyro_bias / units::deg_per_h},
          {"accel_bias_ug", g.accel_bias / units::ug},
          {"nonlinearity_ug_g2", g.nonlinearity / units::ug_per_g2},
          {"lever_arm_cm", g.lever_arm / units::cm},
          {"time_offset_ms", g.time_offset / 1e-3}};
}

// A record made by another tool (data/recordings/psins-fan48/): calibrated by rinskit, and
// each group's worst error beside the other tool's own estimate's, against the errors it
// applied. "record", "truth_csv" (what PSINS applied), "estimate_csv" (what PSINS estimated),
// "site", and the calibration options.
Json psins_record_job(const Spec& sp, const KeepGoing& keep_going) {
  const std::string path = sp.string("record");
  const imu::ImuErrorModel truth = io::load_psins_clbt_csv(sp.string("truth_csv"), io::PsinsClbtKind::kAppliedErrors);
  const imu::ImuErrorModel theirs = io::load_psins_clbt_csv(sp.string("estimate_csv"), io::PsinsClbtKind::kCompensation);
  Json request = sp.j;
  for (const char* k : {"truth_csv", "estimate_csv", "psins_seconds"}) request.erase(k);
  pipeline::CalibrationRequest q = pipeline::calibration_request(request, sp.origin);
  q.truth = truth;
  q.scheme = "fan48";
  const calib::CalibrationResult r = pipeline::run_calibration(q, keep_going);
  Json j = without_times(pipeline::calibration_document(q, r));
  j["record"] = std::filesystem::path(path).parent_path().filename().string() + "/" +
                std::filesystem::path(path).filename().string();
  j["group_errors"] = {{"rinskit", group_errors_json(calib::group_errors(r.calibration, truth, q.options.states))},
                       {"psins", group_errors_json(calib::group_errors(theirs, truth, q.options.states))}};
  return j;
}

// At sea (pipeline/at_sea.hpp): "trajectory", "scheme", "timing", "errors" (optionally only
// "error_terms", with "gyro_scale_factor_ppm" and "gyro_asymmetry_ppm" replacing the model's on
// all axes), "noise", "seed", "rate_hz", "duration_s", "modes", "base", "heading_isolation",
// "gnss" {position_noise_m, velocity_noise_mps, lever_arm_body_m [x, y, z], outage_start_s,
// outage_length_s}, "velocity_log_noise_mps", "series_interval_s", "series".
Json at_sea_job(const Spec& sp, const KeepGoing& keep_going) {
  pipeline::AtSeaOptions o;
  o.trajectory = sp.string("trajectory");
  o.scheme = sp.scheme();
  o.heading_isolation = sp.boolean("heading_isolation", false);
  o.errors = sp.errors();
  Json terms = Json::array();
  if (sp.j.contains("error_terms")) {
    const Json& a = sp.at("error_terms");
    if (!a.is_array()) sp.fail("error_terms", "expected an array of term names");
    imu::ErrorMask mask = 0;
    for (const Json& t : a) {
      if (!t.is_string()) sp.fail("error_terms", "expected an array of term names");
      try {
        mask |= io::parse_error_term(t.get<std::string>());
      } catch (const io::InputError& e) {
        sp.fail("error_terms", e.what());
      }
      terms.push_back(t);
    }
    o.errors.mask = mask;
  }
  if (sp.j.contains("gyro_scale_factor_ppm"))
    o.errors.gyro.E.diagonal().setConstant(sp.number("gyro_scale_factor_ppm") * units::ppm);
  if (sp.j.contains("gyro_asymmetry_ppm")) o.errors.gyro.asymmetry.setConstant(sp.number("gyro_asymmetry_ppm") * units::ppm);
  o.noise = sp.boolean("noise", true);
  const double seed = sp.number("seed", 1.0);
  if (!(seed >= 0) || seed != std::floor(seed)) sp.fail("seed", "expected a whole number >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.rate = sp.number("rate_hz", o.rate);
  o.duration = sp.number("duration_s");
  if (sp.j.contains("modes")) {
    const Json& a = sp.at("modes");
    if (!a.is_array()) sp.fail("modes", "expected an array of \"inertial\", \"damped\", \"gnss\"");
    o.modes.clear();
    for (const Json& m : a) {
      pipeline::AtSeaMode mode;
      if (!m.is_string() || !pipeline::parse_at_sea_mode(m.get<std::string>(), &mode))
        sp.fail("modes", fmt::format("unknown mode {}; expected inertial, damped or gnss", m.dump()));
      o.modes.push_back(mode);
    }
  }
  if (sp.j.contains("base") && !pipeline::parse_at_sea_base(sp.string("base"), &o.base))
    sp.fail("base", fmt::format("unknown base '{}'; expected voyage, static or moored", sp.string("base")));
  if (sp.j.contains("gnss")) {
    const Spec g{sp.at("gnss"), sp.origin + " gnss"};
    if (!g.j.is_object()) sp.fail("gnss", "expected an object");
    o.gnss_position_noise = g.number("position_noise_m", o.gnss_position_noise);
    o.gnss_velocity_noise = g.number("velocity_noise_mps", o.gnss_velocity_noise);
    if (g.j.contains("lever_arm_body_m")) o.lever_arm_b = vec3_of(g, "lever_arm_body_m", 1.0);
    o.outage_start = g.number("outage_start_s", o.outage_start);
    o.outage_length = g.number("outage_length_s", o.outage_length);
  }
  o.velocity_log_noise = sp.number("velocity_log_noise_mps", o.velocity_log_noise);
  o.series_interval = sp.number("series_interval_s", o.series_interval);
  pipeline::AtSeaResult r;
  try {
    r = pipeline::run_at_sea(o, progress_of(keep_going));
  } catch (const std::invalid_argument& e) {
    sp.fail("", e.what());
  } catch (const rotation::SchemeError& e) {
    sp.fail("heading_isolation", e.what());
  }
  Json j = pipeline::embedded(pipeline::at_sea_json(o, r, sp.boolean("series", true)));
  if (!terms.empty()) {
    j["error_terms"] = terms;
    j["gyro_scale_factor_ppm"] = o.errors.gyro.E(0, 0) / units::ppm;
    j["gyro_asymmetry_ppm"] = o.errors.gyro.asymmetry(0) / units::ppm;
  }
  return j;
}

// Continuous re-calibration at sea (pipeline/sea_recalibration.hpp): "trajectory", "scheme",
// "timing", "errors" (the IMU before the step; the lab calibrated its deterministic part
// exactly), "step" (as recalibration's), "rate_hz", "noise", "seed", "change_at_s",
// "coast_at_s" (0: never), "duration_s", "gnss_position_noise_m", "gnss_velocity_noise_mps",
// the sensor states' random walks under the calibration request's names (default 0.02 deg/h,
// 20 ug, 20 ppm per sqrt(h): a step of that order within an hour or two), the prior 1σ of what
// the lab left ("prior_gyro_bias_deg_h", "prior_accel_bias_ug", "prior_matrix_ppm"),
// "with_constant", "output_interval_s", "series", "series_points".
Json sea_recalibration_job(const Spec& sp, const KeepGoing& keep_going) {
  pipeline::SeaRecalibrationSpec s;
  const std::string trajectory = sp.string("trajectory");
  try {
    s.trajectory = io::load_trajectory(trajectory);
  } catch (const std::exception& e) {
    sp.fail("trajectory", e.what());
  }
  s.scheme = sp.scheme();
  const double rate = sp.number("rate_hz", 20.0);
  if (!(rate > 0) || rate > 100000) sp.fail("rate_hz", "expected a rate in (0, 100 kHz]");
  s.simulator.dt = 1.0 / rate;
  s.simulator.noise = sp.boolean("noise", true);
  const double seed = sp.number("seed", 1.0);
  if (!(seed >= 0) || seed != std::floor(seed) || seed > 9.0e15) sp.fail("seed", "expected a whole number >= 0");
  s.simulator.seed = static_cast<std::uint64_t>(seed);
  s.before = sp.errors();
  if (!s.simulator.noise) s.before.mask &= ~imu::kRandomTerms;
  s.lab = s.before;
  s.lab.mask &= ~imu::kRandomTerms;
  s.after = after_the_step(sp, s.before);
  s.change_at = sp.number("change_at_s");
  s.coast_at = sp.number("coast_at_s", 0.0);
  s.duration = sp.number("duration_s");
  s.gnss_position_noise = sp.number("gnss_position_noise_m", s.gnss_position_noise);
  if (!(s.gnss_position_noise > 0)) sp.fail("gnss_position_noise_m", "must be > 0 m");
  s.gnss_velocity_noise = sp.number("gnss_velocity_noise_mps", s.gnss_velocity_noise);
  if (!(s.gnss_velocity_noise > 0)) sp.fail("gnss_velocity_noise_mps", "must be > 0 m/s");
  s.noise = calib::filter_noise_of(s.before);
  auto walk = [&](const char* key, double fallback, double unit) {
    const double v = sp.number(key, fallback);
    if (!(v >= 0)) sp.fail(key, "must be >= 0");
    return v * unit / 60.0;  // per √h → per √s
  };
  s.noise.gyro_bias_rw = walk("gyro_bias_random_walk_deg_h_per_sqrt_h", 0.02, units::deg_per_h);
  s.noise.accel_bias_rw = walk("accel_bias_random_walk_ug_per_sqrt_h", 20.0, units::ug);
  s.noise.gyro_matrix_rw = walk("gyro_matrix_random_walk_ppm_per_sqrt_h", 20.0, units::ppm);
  s.noise.accel_matrix_rw = walk("accel_matrix_random_walk_ppm_per_sqrt_h", 20.0, units::ppm);
  auto prior = [&](const char* key, double fallback, double unit) {
    const double v = sp.number(key, fallback / unit);
    if (!(v > 0)) sp.fail(key, "must be > 0");
    return v * unit;
  };
  s.prior_gyro_bias = prior("prior_gyro_bias_deg_h", s.prior_gyro_bias, units::deg_per_h);
  s.prior_accel_bias = prior("prior_accel_bias_ug", s.prior_accel_bias, units::ug);
  s.prior_matrix = prior("prior_matrix_ppm", s.prior_matrix, units::ppm);
  s.with_constant = sp.boolean("with_constant", true);
  s.output_interval = sp.number("output_interval_s", s.output_interval);
  const double points = sp.number("series_points", 500.0);
  if (!(points >= 2) || points > 1e6 || points != std::floor(points)) sp.fail("series_points", "expected 2 to 1e6");
  pipeline::SeaRecalibrationResult r;
  try {
    r = pipeline::sea_recalibration(s, progress_of(keep_going));
  } catch (const std::invalid_argument& e) {
    sp.fail("duration_s", e.what());
  }
  Json j = pipeline::embedded(pipeline::sea_recalibration_json(s, r, s.before.name, sp.boolean("series", true),
                                                               static_cast<int>(points)));
  j["trajectory"] = trajectory;
  j["step"] = sp.at("step");
  return j;
}

}  // namespace

std::vector<std::string> job_types() {
  return {"modulation",  "misalignment",        "observability",      "navigation",    "alignment",
          "navigation_monte_carlo", "allan", "calibration", "calibration_monte_carlo", "calibrate_navigate", "recalibration", "psins_record", "at_sea",
          "sea_recalibration", "log_navigation"};
}

Json run_job(const Json& spec, const KeepGoing& keep_going) { return run_job_with(spec, JobInputs{}, keep_going); }

Json run_job_with(const Json& spec, const JobInputs& inputs, const KeepGoing& keep_going) {
  if (!spec.is_object()) throw io::InputError("job", 0, "", "expected a JSON object with \"id\" and \"type\"");
  const std::string id = spec.contains("id") && spec["id"].is_string() ? spec["id"].get<std::string>() : "?";
  const Spec sp{spec, "job " + id, &inputs};
  const std::string type = sp.string("type");
  if (type == "modulation") return modulation_job(sp);
  if (type == "misalignment") return misalignment_job(sp);
  if (type == "observability") return observability_job(sp, keep_going);
  if (type == "navigation") return navigation_job(sp, keep_going);
  if (type == "navigation_monte_carlo") return navigation_monte_carlo_job(sp, keep_going);
  if (type == "alignment") return alignment_job(sp, keep_going);
  if (type == "log_navigation") return log_navigation_job(sp, keep_going);
  if (type == "allan") return allan_job(sp);
  if (type == "calibration") return calibration_job(sp, keep_going);
  if (type == "calibration_monte_carlo") return calibration_monte_carlo_job(sp, keep_going);
  if (type == "calibrate_navigate") return calibrate_navigate_job(sp, keep_going);
  if (type == "recalibration") return recalibration_job(sp, keep_going);
  if (type == "psins_record") return psins_record_job(sp, keep_going);
  if (type == "at_sea") return at_sea_job(sp, keep_going);
  if (type == "sea_recalibration") return sea_recalibration_job(sp, keep_going);
  std::string list;
  for (const auto& t : job_types()) list += (list.empty() ? "" : ", ") + t;
  sp.fail("type", fmt::format("unknown job type '{}'; expected one of: {}", type, list));
}

std::string run_job_text(const std::string& spec_text) {
  Json spec;
  try {
    spec = Json::parse(spec_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw io::InputError("job", 0, "", fmt::format("not valid JSON: {}", e.what()));
  }
  return run_job(spec).dump();
}

}  // namespace rinskit::study
