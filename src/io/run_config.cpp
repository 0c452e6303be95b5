#include "rinskit/io/run_config.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/io/toml_util.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::io {
namespace {

// A scheme or error-model reference: a built-in name stays, a relative path is taken
// relative to the configuration file's folder.
std::string resolve_ref(const std::string& value, const char* kind, const std::string& origin) {
  if (find_builtin(kind, value) != nullptr) return value;
  const std::filesystem::path p(value);
  if (p.is_absolute() || origin.empty()) return value;
  const std::filesystem::path dir = std::filesystem::path(origin).parent_path();
  return (dir / p).lexically_normal().string();
}

void read_sway(const TomlDoc& doc, const toml::table& t, const char* key, imu::Sway* s) {
  const std::string prefix = std::string("sway.") + key + ".";
  const toml::table* a = doc.get_table(t, key, "sway.");
  if (a == nullptr) return;
  doc.check_keys(*a, {"amplitude", "period", "phase"}, prefix);
  s->amplitude = doc.require_quantity(*a, "amplitude", prefix, Dimension::kAngle);
  s->period = doc.require_quantity(*a, "period", prefix, Dimension::kTime);
  s->phase = doc.get_quantity(*a, "phase", prefix, Dimension::kAngle, 0.0);
  if (!(s->period > 0)) doc.fail(*a, "period", prefix, "must be positive");
}

}  // namespace

imu::BaseMotion RunConfig::default_base() {
  imu::BaseMotion b;
  b.position.lat = 34.0 * units::deg;
  return b;
}

void apply_run_config(const std::string& text, const std::string& origin, RunConfig* cfg) {
  TomlDoc doc(text, origin);
  const toml::table& root = doc.root();
  doc.check_keys(root,
                 {"scheme", "errors", "error_terms", "duration", "rate", "seed", "noise", "init", "site", "attitude",
                  "timing", "sway", "trajectory", "heading_isolation"},
                 "");
  cfg->origin = origin;
  if (root.contains("scheme")) cfg->scheme = resolve_ref(doc.get_string(root, "scheme", "", ""), "schemes", origin);
  if (root.contains("trajectory"))
    cfg->trajectory = resolve_ref(doc.get_string(root, "trajectory", "", ""), "trajectories", origin);
  cfg->heading_isolation = doc.get_bool(root, "heading_isolation", "", cfg->heading_isolation);
  if (root.contains("errors")) cfg->errors = resolve_ref(doc.get_string(root, "errors", "", ""), "errors", origin);
  if (const toml::node* n = root.get("error_terms")) {
    const toml::array* a = n->as_array();
    if (a == nullptr) doc.fail_at(*n, "error_terms", "expected an array of term names, e.g. [\"gyro.bias\"]");
    cfg->error_terms.clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      const std::string field = fmt::format("error_terms[{}]", i);
      if (!e.is_string()) doc.fail_at(e, field, "expected a term name in quotes");
      try {
        parse_error_term(std::string(e.as_string()->get()));
      } catch (const InputError& err) {
        doc.fail_at(e, field, err.what());
      }
      cfg->error_terms.emplace_back(e.as_string()->get());
    }
  }
  cfg->duration = doc.get_quantity(root, "duration", "", Dimension::kTime, cfg->duration);
  cfg->rate = doc.get_quantity(root, "rate", "", Dimension::kFrequency, cfg->rate);
  if (root.contains("seed")) {
    const toml::node* n = root.get("seed");
    if (!n->is_integer() || n->as_integer()->get() < 0)
      doc.fail(root, "seed", "", "expected a whole number >= 0 (not in quotes)");
    cfg->seed = static_cast<std::uint64_t>(n->as_integer()->get());
  }
  cfg->noise = doc.get_bool(root, "noise", "", cfg->noise);
  if (root.contains("init")) {
    cfg->init = doc.get_string(root, "init", "", "");
    if (cfg->init != "align" && cfg->init != "truth") doc.fail(root, "init", "", "expected \"align\" or \"truth\"");
  }
  if (const toml::table* s = doc.get_table(root, "site", "")) {
    doc.check_keys(*s, {"latitude", "longitude", "height"}, "site.");
    cfg->base.position.lat = doc.get_quantity(*s, "latitude", "site.", Dimension::kAngle, cfg->base.position.lat);
    cfg->base.position.lon = doc.get_quantity(*s, "longitude", "site.", Dimension::kAngle, cfg->base.position.lon);
    cfg->base.position.h = doc.get_quantity(*s, "height", "site.", Dimension::kLength, cfg->base.position.h);
    if (std::abs(cfg->base.position.lat) > 90.0 * units::deg)
      doc.fail(*s, "latitude", "site.", "must be within -90..90 deg");
  }
  if (const toml::table* a = doc.get_table(root, "attitude", "")) {
    doc.check_keys(*a, {"pitch", "roll", "heading"}, "attitude.");
    cfg->base.pitch = doc.get_quantity(*a, "pitch", "attitude.", Dimension::kAngle, cfg->base.pitch);
    cfg->base.roll = doc.get_quantity(*a, "roll", "attitude.", Dimension::kAngle, cfg->base.roll);
    cfg->base.heading = doc.get_quantity(*a, "heading", "attitude.", Dimension::kAngle, cfg->base.heading);
  }
  if (const toml::table* t = doc.get_table(root, "timing", "")) {
    doc.check_keys(*t, {"dwell", "turn_rate", "turn_acceleration", "start_after"}, "timing.");
    if (auto v = doc.find_quantity(*t, "start_after", "timing.", Dimension::kTime)) cfg->timing.start_after = *v;
    if (auto v = doc.find_quantity(*t, "dwell", "timing.", Dimension::kTime)) cfg->timing.dwell = *v;
    if (auto v = doc.find_quantity(*t, "turn_rate", "timing.", Dimension::kAngularRate)) cfg->timing.rate = *v;
    if (auto v = doc.find_quantity(*t, "turn_acceleration", "timing.", Dimension::kAngularAcceleration))
      cfg->timing.acceleration = *v;
  }
  if (const toml::table* s = doc.get_table(root, "sway", "")) {
    doc.check_keys(*s, {"pitch", "roll", "heading"}, "sway.");
    read_sway(doc, *s, "pitch", &cfg->base.sway_pitch);
    read_sway(doc, *s, "roll", &cfg->base.sway_roll);
    read_sway(doc, *s, "heading", &cfg->base.sway_heading);
  }
  if (!(cfg->duration > 0)) doc.fail(root, "duration", "", "must be positive");
  if (!(cfg->rate > 0)) doc.fail(root, "rate", "", "must be positive");
}

void load_run_config(const std::string& path, RunConfig* cfg) { apply_run_config(read_text_file(path), path, cfg); }

ResolvedRun resolve_run(const RunConfig& cfg, const rotation::Scheme* scheme, const imu::ImuErrorModel* errors) {
  const std::string where = cfg.origin.empty() ? "command line" : cfg.origin;
  if (!(cfg.rate > 0) || !std::isfinite(cfg.rate)) throw InputError(where, 0, "rate", "must be positive");
  if (!(cfg.duration > 0) || !std::isfinite(cfg.duration)) throw InputError(where, 0, "duration", "must be positive");
  ResolvedRun r;
  r.config = cfg;
  try {
    r.scheme = rotation::with_timing(scheme ? *scheme : load_scheme(cfg.scheme), cfg.timing);
    rotation::TurntableMotion check(r.scheme);  // validates the timing against the turntable
  } catch (const rotation::SchemeError& e) {
    // A timing override that the scheme's turntable rejects: name the override.
    const std::string& f = e.field();
    if ((f == "rate" && cfg.timing.rate) || (f == "acceleration" && cfg.timing.acceleration) ||
        (f == "dwell" && cfg.timing.dwell) || (f == "start_after" && cfg.timing.start_after)) {
      const char* name = f == "rate" ? "--turn-rate / timing.turn_rate"
                         : f == "acceleration" ? "--turn-acceleration / timing.turn_acceleration"
                         : f == "start_after"  ? "--start-after / timing.start_after"
                                               : "--dwell / timing.dwell";
      throw InputError(where, 0, name, fmt::format("scheme {}: {}", cfg.scheme, e.what()));
    }
    throw InputError(cfg.scheme, 0, e.step() >= 0 ? fmt::format("step {}.{}", e.step() + 1, f) : f, e.what());
  }
  if (cfg.heading_isolation) r.scheme.turntable.heading_isolation = true;
  if (!cfg.trajectory.empty()) {
    if (!cfg.base.is_static())
      throw InputError(where, 0, "sway", "a trajectory takes its sea-state motion from the trajectory file, not --sway-*");
    r.trajectory = load_trajectory(cfg.trajectory);
    if (cfg.duration > r.trajectory->duration() * (1.0 + 1e-12))
      throw InputError(where, 0, "duration",
                       fmt::format("{} s is longer than trajectory {} ({} s)", cfg.duration, cfg.trajectory,
                                   r.trajectory->duration()));
    try {
      imu::RinsScenario check(r.trajectory, r.scheme);  // heading isolation's geometry and limits
    } catch (const rotation::SchemeError& e) {
      throw InputError(cfg.scheme, 0, "turntable." + e.field(), fmt::format("trajectory {}: {}", cfg.trajectory, e.what()));
    }
  }
  r.errors = errors ? *errors : load_error_model(cfg.errors);
  if (!cfg.error_terms.empty()) {
    imu::ErrorMask only = 0;
    for (const std::string& t : cfg.error_terms) {
      try {
        only |= parse_error_term(t);
      } catch (const InputError& e) {
        throw InputError(where, 0, "error_terms", e.what());
      }
    }
    r.errors.mask &= only;
  }
  std::string why;
  if (!cfg.base.is_valid(&why)) throw InputError(where, 0, "site", why);
  r.simulator.dt = 1.0 / cfg.rate;
  r.simulator.seed = cfg.seed;
  r.simulator.noise = cfg.noise;
  const double n = std::round(cfg.duration * cfg.rate);
  if (n < 1 || n > 9e15) throw InputError(where, 0, "duration", "gives no samples at this rate");
  r.samples = static_cast<std::int64_t>(n);
  return r;
}

imu::RinsScenario ResolvedRun::scenario() const {
  if (trajectory) return imu::RinsScenario(trajectory, scheme);
  return imu::RinsScenario(config.base, scheme);
}

ImuHeader ResolvedRun::header() const {
  ImuHeader h;
  h.dt = simulator.dt;
  h.t0 = simulator.t0;
  h.site = config.base.position;
  h.att0 = Vec3(config.base.pitch, config.base.roll, -config.base.heading);
  if (trajectory) {
    const traj::VehicleState v = trajectory->at(simulator.t0);
    h.site = v.position;
    h.att0 = v.att;
    h.vel0_n = v.v_n;
  }
  h.scheme = config.scheme;
  h.has_gimbal = true;
  return h;
}

LogInfo ResolvedRun::info() const {
  LogInfo i;
  i.emplace_back("errors", config.errors);
  i.emplace_back("noise", config.noise ? "on" : "off");
  i.emplace_back("seed", fmt::format("{}", config.seed));
  if (!config.error_terms.empty()) {
    std::string list;
    for (const auto& t : config.error_terms) list += (list.empty() ? "" : ",") + t;
    i.emplace_back("error_terms", list);
  }
  i.emplace_back("duration", fmt::format("{} s", config.duration));
  if (!config.trajectory.empty()) i.emplace_back("trajectory", config.trajectory);
  if (scheme.turntable.heading_isolation) i.emplace_back("heading_isolation", "on");
  if (config.timing.dwell) i.emplace_back("dwell", fmt::format("{} s", *config.timing.dwell));
  if (config.timing.start_after) i.emplace_back("start_after", fmt::format("{} s", *config.timing.start_after));
  if (config.timing.rate) i.emplace_back("turn_rate", fmt::format("{} deg/s", *config.timing.rate / units::deg));
  if (config.timing.acceleration)
    i.emplace_back("turn_acceleration", fmt::format("{} deg/s^2", *config.timing.acceleration / units::deg));
  const imu::BaseMotion& b = config.base;
  const imu::Sway* s[] = {&b.sway_pitch, &b.sway_roll, &b.sway_heading};
  const char* names[] = {"sway_pitch", "sway_roll", "sway_heading"};
  for (int k = 0; k < 3; ++k)
    if (s[k]->active())
      i.emplace_back(names[k], fmt::format("{} deg, {} s, {} deg", s[k]->amplitude / units::deg, s[k]->period,
                                           s[k]->phase / units::deg));
  return i;
}

}  // namespace rinskit::io
