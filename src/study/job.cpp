#include "rinskit/study/job.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::study {
namespace {

// Fields of a spec, with errors that name the job and the key.
struct Spec {
  const Json& j;
  std::string origin;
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
    return t;
  }
  rotation::Scheme scheme(const char* key = "scheme") const {
    const std::string name = string(key);
    rotation::Scheme s = rotation::with_timing(io::load_scheme(name), timing());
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

Json observability_job(const Spec& sp) {
  const rotation::Scheme scheme = sp.scheme();
  pipeline::ObservabilitySettings c;
  const Spec site{sp.at("site"), sp.origin + " site"};
  c.site.latitude = site.number("latitude_deg") * units::deg;
  c.site.height = site.number("height_m", 0.0);
  if (site.j.contains("gravity_m_s2")) c.site.gravity = site.number("gravity_m_s2");
  if (site.j.contains("start")) {
    Mat3 C;
    if (!rotation::attitude_from_axes(site.string("start"), &C))
      site.fail("start", "expected the directions of IMU x, y, z, e.g. N,E,D");
    c.site.C_n_p0 = C;
  }
  c.site.sequences = static_cast<int>(sp.number("sequences", 0.0));
  c.covariance = sp.boolean("covariance", true);
  return pipeline::observability_json(c, pipeline::observe_scheme(scheme, c, sp.string("scheme")),
                                      sp.boolean("series", false));
}

Json navigation_job(const Spec& sp, const KeepGoing& keep_going) {
  const io::ResolvedRun run = io::resolve_run(pipeline::run_config_from_json(sp.at("run"), sp.origin));
  pipeline::SimulatedRunOptions o;
  if (sp.j.contains("options")) {
    const Spec op{sp.at("options"), sp.origin + " options"};
    o.output_interval = op.number("output_interval_s", o.output_interval);
    o.check_interval = op.number("check_interval_s", o.check_interval);
    o.align_time = op.number("align_time_s", o.align_time);
    o.coarse_time = op.number("coarse_time_s", o.coarse_time);
    o.samples_per_update = static_cast<int>(op.number("samples_per_update", o.samples_per_update));
  }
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
  const pipeline::SimulatedRunResult r = pipeline::run_simulation(run, o, sink, progress_of(keep_going));
  Json j = pipeline::simulated_run_json(run, r);
  j.erase("schema_version");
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

Json alignment_job(const Spec& sp) {
  const std::string path = sp.string("record");
  auto log = io::open_imu_log(path);
  if (!log->header().site) throw io::InputError(path, 0, "site", "the log states no position");
  const Spec w{sp.at("window"), sp.origin + " window"};
  pipeline::AlignWindowOptions o;
  o.start = w.number("start_s", o.start);
  o.length = w.number("length_s", o.length);
  o.coarse = w.number("coarse_s", o.coarse);
  const pipeline::WindowAlignment a =
      pipeline::align_window(*log, *log->header().site, o, pipeline::GimbalAttitude::of_log(log->header(), ""), path);
  Json j = pipeline::window_alignment_json(a, std::nullopt);
  j.erase("schema_version");
  j["record"] = std::filesystem::path(path).filename().string();
  j["window_start_s"] = o.start;
  return j;
}

// The system calibration of a simulated record (calib/calibration.hpp): the scheme after a
// static start, the true errors of an error model, the multi-pass calibration filter.
Json calibration_job(const Spec& sp, const KeepGoing& keep_going) {
  rotation::Scheme scheme = sp.scheme();
  scheme.start_after = sp.number("start_after_s", 120.0);
  const imu::ImuErrorModel truth = io::load_error_model(sp.string("errors"));
  const Spec site{sp.at("site"), sp.origin + " site"};
  imu::BaseMotion base;
  base.position = {site.number("latitude_deg") * units::deg, site.number("longitude_deg", 0.0) * units::deg,
                   site.number("height_m", 0.0)};
  const imu::RinsScenario scenario(base, scheme);
  imu::SimulatorOptions so;
  so.dt = 1.0 / sp.number("rate_hz", 100.0);
  so.noise = sp.boolean("noise", true);
  so.seed = static_cast<std::uint64_t>(sp.number("seed", 1.0));
  const double duration = sp.number("duration_s");
  if (!(duration > 0) || !(so.dt > 0)) sp.fail("duration_s", "expected a positive duration and rate");
  const std::int64_t n = std::llround(duration / so.dt);
  const calib::RecordOpener open = [&] { return std::make_unique<imu::SimulatedRecord>(scenario, truth, so, n); };
  const calib::RecordInfo info{"simulation of " + scheme.name, so.dt, 0.0};
  calib::CalibrationOptions o;
  o.site = base.position;
  o.curve_interval = sp.number("curve_interval_s", 60.0);
  if (keep_going)
    o.progress = [&](double) {
      if (!keep_going()) throw pipeline::Cancelled();
    };
  const calib::CalibrationResult r = calib::calibrate(open, info, o);
  const filter::LayoutVec x_true = calib::sensor_states(calib::in_layout_form(truth, r.layout.options()), r.layout);
  Json params = Json::array(), series = Json::object();
  double worst = 0.0;
  std::string worst_name;
  for (int i = r.layout.num_nav(); i < r.layout.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(r.layout, i);
    const std::string& name = r.layout.name(i);
    const double est = r.estimate(i) / u.si, sig = r.sigma(i) / u.si, tru = x_true(i) / u.si;
    params.push_back({{"name", name}, {"unit", u.name}, {"estimate", est}, {"sigma", sig}, {"truth", tru},
                      {"error", est - tru}});
    if (tru != 0.0 && std::abs(est - tru) / std::abs(tru) > worst) {
      worst = std::abs(est - tru) / std::abs(tru);
      worst_name = name;
    }
    Json e = Json::array(), s = Json::array();
    for (std::size_t k = 0; k < r.curves.t.size(); ++k) {
      e.push_back(r.curves.estimate[k](i) / u.si);
      s.push_back(r.curves.sigma[k](i) / u.si);
    }
    series[name] = {{"estimate", e}, {"sigma", s}, {"truth", tru}, {"unit", u.name}};
  }
  Json passes = Json::array();
  for (const auto& p : r.passes)
    passes.push_back({{"pass", p.pass}, {"correction", p.correction}, {"largest", p.largest},
                      {"measurements", p.measurements}, {"mean_nis", p.mean_nis}});
  return {{"scheme", scheme.name},
          {"errors", sp.string("errors")},
          {"duration_s", r.duration},
          {"static_start_s", {r.static_begin, r.static_end}},
          {"converged", r.converged},
          {"passes", passes},
          {"parameters", params},
          {"worst_error_percent", 100.0 * worst},
          {"worst_error_parameter", worst_name},
          {"series", {{"t_s", r.curves.t}, {"parameters", series}}}};
}

}  // namespace

std::vector<std::string> job_types() {
  return {"modulation", "misalignment", "observability", "navigation", "alignment", "calibration", "calibrate_navigate"};
}

Json run_job(const Json& spec, const KeepGoing& keep_going) {
  if (!spec.is_object()) throw io::InputError("job", 0, "", "expected a JSON object with \"id\" and \"type\"");
  const std::string id = spec.contains("id") && spec["id"].is_string() ? spec["id"].get<std::string>() : "?";
  const Spec sp{spec, "job " + id};
  const std::string type = sp.string("type");
  if (type == "modulation") return modulation_job(sp);
  if (type == "misalignment") return misalignment_job(sp);
  if (type == "observability") return observability_job(sp);
  if (type == "navigation") return navigation_job(sp, keep_going);
  if (type == "alignment") return alignment_job(sp);
  if (type == "calibration") return calibration_job(sp, keep_going);
  if (type == "calibrate_navigate")
    throw JobUnavailable(fmt::format(
        "job {}: navigating with a calibration's compensation is not available yet in the simulated run", id));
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
