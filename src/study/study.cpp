#include "rinskit/study/study.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/toml_util.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

#ifndef RINSKIT_DATA_DIR
#define RINSKIT_DATA_DIR ""
#endif

namespace rinskit::study {
namespace fs = std::filesystem;
using io::Dimension;

namespace {

// A scheme or error-model reference: a built-in name stays, a relative path is taken relative
// to the study file's folder.
std::string resolve_ref(const std::string& value, const char* kind, const std::string& origin) {
  if (io::find_builtin(kind, value) != nullptr) return value;
  const fs::path p(value);
  if (p.is_absolute() || origin.empty() || origin.rfind("builtin:", 0) == 0) return value;
  return (fs::path(origin).parent_path() / p).lexically_normal().string();
}

// A recording: relative to the study file's folder; for a built-in study, relative to the
// repository's data folder.
std::string resolve_record(const std::string& value, const std::string& origin) {
  const fs::path p(value);
  if (p.is_absolute()) return value;
  if (origin.rfind("builtin:", 0) == 0) return (fs::path(RINSKIT_DATA_DIR) / p).lexically_normal().string();
  return (fs::path(origin).parent_path() / p).lexically_normal().string();
}

std::vector<std::string> strings(const io::TomlDoc& doc, const toml::table& t, const char* key,
                                 const std::string& prefix) {
  std::vector<std::string> out;
  const toml::node* n = t.get(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr) doc.fail(t, key, prefix, "expected an array of strings, e.g. [\"fan48\"]");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (!e.is_string()) doc.fail_at(e, fmt::format("{}{}[{}]", prefix, key, i), "expected a string in quotes");
    out.emplace_back(e.as_string()->get());
  }
  return out;
}

double quantity_of(const io::TomlDoc& doc, const toml::node& e, const std::string& field, Dimension dim) {
  if (!e.is_string())
    doc.fail_at(e, field, fmt::format("expected a quantity with its unit in quotes ({})", io::accepted_units(dim)));
  try {
    return io::parse_quantity(e.as_string()->get(), dim);
  } catch (const io::QuantityError& err) {
    doc.fail_at(e, field, err.what());
  }
}

std::vector<double> quantities(const io::TomlDoc& doc, const toml::table& t, const char* key,
                               const std::string& prefix, Dimension dim) {
  std::vector<double> out;
  const toml::node* n = t.get(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr) doc.fail(t, key, prefix, "expected an array of quantities, e.g. [\"10 s\", \"30 s\"]");
  for (std::size_t i = 0; i < a->size(); ++i)
    out.push_back(quantity_of(doc, *a->get(i), fmt::format("{}{}[{}]", prefix, key, i), dim));
  return out;
}

// A quantity for all three axes ("0.01 deg/h") or one per axis (["0.01 deg/h", "0 deg/h", ...]).
Vec3 axes_quantity(const io::TomlDoc& doc, const toml::table& t, const char* key, const std::string& prefix,
                   Dimension dim, const Vec3& fallback) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  const std::string field = prefix + key;
  if (const toml::array* a = n->as_array()) {
    if (a->size() != 3) doc.fail_at(*n, field, "expected one quantity for all axes or three, one per axis (x, y, z)");
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v(k) = quantity_of(doc, *a->get(static_cast<std::size_t>(k)), fmt::format("{}[{}]", field, k), dim);
    return v;
  }
  return Vec3::Constant(quantity_of(doc, *n, field, dim));
}

int positive_int(const io::TomlDoc& doc, const toml::table& t, const char* key, const std::string& prefix,
                 int fallback) {
  const int v = doc.get_int(t, key, prefix, fallback);
  if (v < 1) doc.fail(t, key, prefix, "expected a whole number >= 1");
  // The plan holds a job per run: runs = 2e9 took all memory before any job ran (fuzz finding).
  constexpr int kMaxCount = 100000;
  if (v > kMaxCount) doc.fail(t, key, prefix, fmt::format("expected a whole number <= {}", kMaxCount));
  return v;
}

bool has(const StudyConfig& s, const char* section) {
  return std::find(s.sections.begin(), s.sections.end(), section) != s.sections.end();
}

// Job ids use the scheme's name without a folder or extension.
std::string short_name(const std::string& ref) {
  if (io::find_builtin("schemes", ref) != nullptr) return ref;
  return fs::path(ref).stem().string();
}

std::string quantity_tag(double seconds) {
  return std::abs(seconds - std::round(seconds)) < 1e-9 ? fmt::format("{}s", std::llround(seconds))
                                                        : fmt::format("{}s", seconds);
}

Json timing_json(const StudyConfig& s) {
  Json t = Json::object();
  if (s.dwell) t["dwell_s"] = *s.dwell;
  if (s.turn_rate) t["turn_rate_deg_s"] = *s.turn_rate / units::deg;
  if (s.turn_acceleration) t["turn_acceleration_deg_s2"] = *s.turn_acceleration / units::deg;
  return t;
}

io::RunConfig base_run(const StudyConfig& s, const std::string& scheme, bool quick) {
  io::RunConfig c;
  c.scheme = scheme;
  c.errors = s.errors;
  c.duration = quick ? std::min(s.quick_duration, s.duration) : s.duration;
  c.rate = s.rate;
  c.init = s.init;
  c.noise = false;
  c.base.position = {s.latitude, s.longitude, s.height};
  c.timing.dwell = s.dwell;
  c.timing.rate = s.turn_rate;
  c.timing.acceleration = s.turn_acceleration;
  return c;
}

std::vector<std::string> or_default(const std::vector<std::string>& v, const std::vector<std::string>& fallback,
                                    bool drop_none) {
  std::vector<std::string> out = v.empty() ? fallback : v;
  if (v.empty() && drop_none) out.erase(std::remove(out.begin(), out.end(), "none"), out.end());
  return out;
}

}  // namespace

std::vector<std::string> StudyConfig::builtin_names() { return io::builtin_names("studies"); }

StudyConfig parse_study(const std::string& text, const std::string& origin) {
  io::TomlDoc doc(text, origin);
  const toml::table& root = doc.root();
  doc.check_keys(root,
                 {"title", "schemes", "errors", "sections", "site", "timing", "navigation", "dwell_sweep",
                  "error_terms", "monte_carlo", "misalignment", "observability", "real_data", "noise",
                  "calibration", "calibration_monte_carlo", "calibrate_navigate", "recalibration", "psins_record",
                  "at_sea", "calibration_at_sea", "quick"},
                 "");
  StudyConfig s;
  s.origin = origin;
  s.name = origin.rfind("builtin:", 0) == 0 ? origin.substr(8) : fs::path(origin).stem().string();
  s.title = doc.get_string(root, "title", "", s.name);
  for (const std::string& n : strings(doc, root, "schemes", "")) s.schemes.push_back(resolve_ref(n, "schemes", origin));
  if (s.schemes.empty()) doc.fail(root, "schemes", "", "name at least one candidate scheme, e.g. schemes = [\"fan48\"]");
  if (root.contains("errors")) s.errors = resolve_ref(doc.get_string(root, "errors", "", ""), "errors", origin);
  const std::vector<std::string> secs = strings(doc, root, "sections", "");
  for (std::size_t i = 0; i < secs.size(); ++i) {
    bool known = false;
    for (const char* k : kSections) known = known || secs[i] == k;
    if (!known) {
      std::string list;
      for (const char* k : kSections) list += (list.empty() ? "" : ", ") + std::string(k);
      doc.fail_at(*root.get("sections")->as_array()->get(i), fmt::format("sections[{}]", i),
                  fmt::format("unknown section '{}'; expected one of: {}", secs[i], list));
    }
  }
  for (const char* k : kSections)
    if (secs.empty() || std::find(secs.begin(), secs.end(), k) != secs.end()) s.sections.emplace_back(k);
  if (secs.empty())
    for (const char* k : kOptInSections) s.sections.erase(std::remove(s.sections.begin(), s.sections.end(), k), s.sections.end());

  if (const toml::table* t = doc.get_table(root, "site", "")) {
    doc.check_keys(*t, {"latitude", "longitude", "height"}, "site.");
    s.latitude = doc.get_quantity(*t, "latitude", "site.", Dimension::kAngle, s.latitude);
    s.longitude = doc.get_quantity(*t, "longitude", "site.", Dimension::kAngle, s.longitude);
    s.height = doc.get_quantity(*t, "height", "site.", Dimension::kLength, s.height);
    if (std::abs(s.latitude) > 90.0 * units::deg) doc.fail(*t, "latitude", "site.", "must be within -90..90 deg");
  }
  if (const toml::table* t = doc.get_table(root, "timing", "")) {
    doc.check_keys(*t, {"dwell", "turn_rate", "turn_acceleration"}, "timing.");
    s.dwell = doc.find_quantity(*t, "dwell", "timing.", Dimension::kTime);
    s.turn_rate = doc.find_quantity(*t, "turn_rate", "timing.", Dimension::kAngularRate);
    s.turn_acceleration = doc.find_quantity(*t, "turn_acceleration", "timing.", Dimension::kAngularAcceleration);
  }
  if (const toml::table* t = doc.get_table(root, "navigation", "")) {
    const std::string p = "navigation.";
    doc.check_keys(*t, {"schemes", "duration", "rate", "init", "series_interval"}, p);
    for (const std::string& n : strings(doc, *t, "schemes", p))
      s.navigation_schemes.push_back(resolve_ref(n, "schemes", origin));
    s.duration = doc.get_quantity(*t, "duration", p, Dimension::kTime, s.duration);
    s.rate = doc.get_quantity(*t, "rate", p, Dimension::kFrequency, s.rate);
    s.init = doc.get_string(*t, "init", p, s.init);
    if (s.init != "truth" && s.init != "align") doc.fail(*t, "init", p, "expected \"truth\" or \"align\"");
    s.series_interval = doc.get_quantity(*t, "series_interval", p, Dimension::kTime, s.series_interval);
    if (!(s.duration > 0)) doc.fail(*t, "duration", p, "must be positive");
    if (!(s.rate > 0)) doc.fail(*t, "rate", p, "must be positive");
    if (!(s.series_interval > 0)) doc.fail(*t, "series_interval", p, "must be positive");
    const double n = s.series_interval * s.rate;
    if (std::abs(n - std::round(n)) > 1e-9 * n)
      doc.fail(*t, "series_interval", p, "must be a whole number of samples at the rate");
  }
  if (const toml::table* t = doc.get_table(root, "dwell_sweep", "")) {
    doc.check_keys(*t, {"schemes", "dwells"}, "dwell_sweep.");
    for (const std::string& n : strings(doc, *t, "schemes", "dwell_sweep."))
      s.dwell_schemes.push_back(resolve_ref(n, "schemes", origin));
    if (t->contains("dwells")) s.dwells = quantities(doc, *t, "dwells", "dwell_sweep.", Dimension::kTime);
    for (double d : s.dwells)
      if (!(d >= 0)) doc.fail(*t, "dwells", "dwell_sweep.", "dwells must be >= 0 s");
  }
  if (const toml::table* t = doc.get_table(root, "error_terms", "")) {
    doc.check_keys(*t, {"terms"}, "error_terms.");
    s.terms = strings(doc, *t, "terms", "error_terms.");
    for (std::size_t i = 0; i < s.terms.size(); ++i) {
      try {
        io::parse_error_term(s.terms[i]);
      } catch (const io::InputError& e) {
        doc.fail_at(*t->get("terms")->as_array()->get(i), fmt::format("error_terms.terms[{}]", i), e.what());
      }
    }
  }
  if (const toml::table* t = doc.get_table(root, "monte_carlo", "")) {
    const std::string p = "monte_carlo.";
    doc.check_keys(*t, {"schemes", "runs", "first_seed", "seeds_per_job"}, p);
    for (const std::string& n : strings(doc, *t, "schemes", p))
      s.monte_carlo_schemes.push_back(resolve_ref(n, "schemes", origin));
    s.runs = positive_int(doc, *t, "runs", p, s.runs);
    s.seeds_per_job = positive_int(doc, *t, "seeds_per_job", p, s.seeds_per_job);
    const int seed = doc.get_int(*t, "first_seed", p, static_cast<int>(s.first_seed));
    if (seed < 0) doc.fail(*t, "first_seed", p, "expected a whole number >= 0");
    s.first_seed = static_cast<std::uint64_t>(seed);
  }
  if (const toml::table* t = doc.get_table(root, "misalignment", "")) {
    const std::string p = "misalignment.";
    doc.check_keys(*t, {"duration", "interval", "gyro_misalignment"}, p);
    s.misalignment_duration = doc.get_quantity(*t, "duration", p, Dimension::kTime, s.misalignment_duration);
    s.misalignment_interval = doc.get_quantity(*t, "interval", p, Dimension::kTime, s.misalignment_interval);
    s.gyro_misalignment = doc.get_quantity(*t, "gyro_misalignment", p, Dimension::kAngle, s.gyro_misalignment);
    if (!(s.misalignment_interval > 0)) doc.fail(*t, "interval", p, "must be positive");
    if (!(s.misalignment_duration >= 0) || s.misalignment_duration / s.misalignment_interval > 1e6)
      doc.fail(*t, "duration", p, "must be >= 0 and at most a million intervals");
  }
  if (const toml::table* t = doc.get_table(root, "observability", "")) {
    doc.check_keys(*t, {"latitude", "gravity", "sequences"}, "observability.");
    s.observability_sequences = positive_int(doc, *t, "sequences", "observability.", s.observability_sequences);
    s.observability_latitude =
        doc.get_quantity(*t, "latitude", "observability.", Dimension::kAngle, s.observability_latitude);
    s.gravity = doc.find_quantity(*t, "gravity", "observability.", Dimension::kAcceleration);
    if (std::abs(s.observability_latitude) > 90.0 * units::deg)
      doc.fail(*t, "latitude", "observability.", "must be within -90..90 deg");
    if (s.gravity && !(*s.gravity > 0)) doc.fail(*t, "gravity", "observability.", "must be positive");
  }
  if (const toml::table* t = doc.get_table(root, "noise", "")) {
    const std::string p = "noise.";
    doc.check_keys(*t, {"points_per_decade", "rest_only"}, p);
    s.noise_points_per_decade = positive_int(doc, *t, "points_per_decade", p, s.noise_points_per_decade);
    s.noise_rest_only = doc.get_bool(*t, "rest_only", p, s.noise_rest_only);
  }
  if (const toml::table* t = doc.get_table(root, "real_data", "")) {
    const std::string p = "real_data.";
    doc.check_keys(*t, {"records", "windows", "optional"}, p);
    for (const std::string& r : strings(doc, *t, "records", p)) s.records.push_back(resolve_record(r, origin));
    s.records_optional = doc.get_bool(*t, "optional", p, false);
    if (const toml::node* n = t->get("windows")) {
      const toml::array* a = n->as_array();
      if (a == nullptr) doc.fail(*t, "windows", p, "expected an array of {start, length, coarse} tables");
      s.windows.clear();
      for (std::size_t i = 0; i < a->size(); ++i) {
        const std::string wp = fmt::format("{}windows[{}].", p, i);
        const toml::table* w = a->get(i)->as_table();
        if (w == nullptr) doc.fail_at(*a->get(i), wp, "expected a table {start = \"0 s\", length = \"5 min\"}");
        doc.check_keys(*w, {"start", "length", "coarse"}, wp);
        RecordWindow rw;
        rw.start = doc.get_quantity(*w, "start", wp, Dimension::kTime, rw.start);
        rw.length = doc.get_quantity(*w, "length", wp, Dimension::kTime, rw.length);
        rw.coarse = doc.get_quantity(*w, "coarse", wp, Dimension::kTime, rw.coarse);
        if (!(rw.start >= 0) || !(rw.coarse > 0) || !(rw.length >= rw.coarse))
          doc.fail_at(*a->get(i), wp, "expected start >= 0 and length >= coarse > 0");
        s.windows.push_back(rw);
      }
    }
  }
  if (const toml::table* t = doc.get_table(root, "calibration", "")) {
    const std::string p = "calibration.";
    doc.check_keys(*t, {"schemes", "errors", "static_start", "duration", "quick_duration", "durations",
                        "quick_durations", "duration_schemes"},
                   p);
    for (const std::string& n : strings(doc, *t, "schemes", p))
      s.calibration_schemes.push_back(resolve_ref(n, "schemes", origin));
    for (const std::string& n : strings(doc, *t, "duration_schemes", p))
      s.calibration_duration_schemes.push_back(resolve_ref(n, "schemes", origin));
    if (t->contains("errors")) s.calibration_errors = resolve_ref(doc.get_string(*t, "errors", p, ""), "errors", origin);
    s.calibration_static_start = doc.get_quantity(*t, "static_start", p, Dimension::kTime, s.calibration_static_start);
    if (!(s.calibration_static_start >= 30.0))
      doc.fail(*t, "static_start", p, "must be at least 30 s (the calibration aligns on it)");
    s.calibration_duration = doc.get_quantity(*t, "duration", p, Dimension::kTime, s.calibration_duration);
    s.quick_calibration_duration = doc.get_quantity(*t, "quick_duration", p, Dimension::kTime, s.quick_calibration_duration);
    if (!(s.calibration_duration > 0)) doc.fail(*t, "duration", p, "must be positive");
    if (!(s.quick_calibration_duration > 0)) doc.fail(*t, "quick_duration", p, "must be positive");
    for (const char* key : {"durations", "quick_durations"}) {
      if (!t->contains(key)) continue;
      std::vector<double> v = quantities(doc, *t, key, p, Dimension::kTime);
      for (double d : v)
        if (!(d > 0)) doc.fail(*t, key, p, "every duration must be positive");
      (std::string(key) == "durations" ? s.calibration_durations : s.quick_calibration_durations) = v;
    }
  }
  if (const toml::table* t = doc.get_table(root, "calibration_monte_carlo", "")) {
    const std::string p = "calibration_monte_carlo.";
    doc.check_keys(*t, {"schemes", "runs", "quick_runs"}, p);
    for (const std::string& n : strings(doc, *t, "schemes", p))
      s.calibration_mc_schemes.push_back(resolve_ref(n, "schemes", origin));
    s.calibration_mc_runs = positive_int(doc, *t, "runs", p, s.calibration_mc_runs);
    s.quick_calibration_mc_runs = positive_int(doc, *t, "quick_runs", p, s.quick_calibration_mc_runs);
    if (s.calibration_mc_runs < 2) doc.fail(*t, "runs", p, "expected at least 2 runs");
    if (s.quick_calibration_mc_runs < 2) doc.fail(*t, "quick_runs", p, "expected at least 2 runs");
  }
  if (const toml::table* t = doc.get_table(root, "recalibration", "")) {
    const std::string p = "recalibration.";
    doc.check_keys(*t, {"scheme", "duration", "quick_duration", "change_at", "quick_change_at", "delay", "window",
                        "quick_window", "gyro_bias_step", "gyro_scale_factor_step", "accel_bias_step",
                        "accel_scale_factor_step", "noise"},
                   p);
    s.recalibration_noise = doc.get_bool(*t, "noise", p, s.recalibration_noise);
    if (t->contains("scheme"))
      s.recalibration_scheme = resolve_ref(doc.get_string(*t, "scheme", p, ""), "schemes", origin);
    s.recalibration_duration = doc.get_quantity(*t, "duration", p, Dimension::kTime, s.recalibration_duration);
    s.quick_recalibration_duration =
        doc.get_quantity(*t, "quick_duration", p, Dimension::kTime, s.quick_recalibration_duration);
    s.recalibration_change_at = doc.get_quantity(*t, "change_at", p, Dimension::kTime, s.recalibration_change_at);
    s.quick_recalibration_change_at =
        doc.get_quantity(*t, "quick_change_at", p, Dimension::kTime, s.quick_recalibration_change_at);
    s.recalibration_delay = doc.get_quantity(*t, "delay", p, Dimension::kTime, s.recalibration_delay);
    s.recalibration_window = doc.get_quantity(*t, "window", p, Dimension::kTime, s.recalibration_window);
    s.quick_recalibration_window = doc.get_quantity(*t, "quick_window", p, Dimension::kTime, s.quick_recalibration_window);
    s.gyro_bias_step = axes_quantity(doc, *t, "gyro_bias_step", p, Dimension::kAngularRate, s.gyro_bias_step);
    s.gyro_scale_factor_step =
        axes_quantity(doc, *t, "gyro_scale_factor_step", p, Dimension::kRatio, s.gyro_scale_factor_step);
    s.accel_bias_step = axes_quantity(doc, *t, "accel_bias_step", p, Dimension::kAcceleration, s.accel_bias_step);
    s.accel_scale_factor_step =
        axes_quantity(doc, *t, "accel_scale_factor_step", p, Dimension::kRatio, s.accel_scale_factor_step);
    if (!(s.recalibration_change_at >= 0)) doc.fail(*t, "change_at", p, "must be >= 0 s");
    if (!(s.quick_recalibration_change_at >= 0)) doc.fail(*t, "quick_change_at", p, "must be >= 0 s");
    if (!(s.recalibration_delay >= 0)) doc.fail(*t, "delay", p, "must be >= 0 s");
    if (!(s.recalibration_window > 0) || !(s.quick_recalibration_window > 0))
      doc.fail(*t, "window", p, "must be positive");
    if (!(s.recalibration_change_at + s.recalibration_delay + s.recalibration_window < s.recalibration_duration))
      doc.fail(*t, "duration", p, "must be longer than change_at + delay + window");
    if (!(s.quick_recalibration_change_at + s.recalibration_delay + s.quick_recalibration_window <
          s.quick_recalibration_duration))
      doc.fail(*t, "quick_duration", p, "must be longer than quick_change_at + delay + quick_window");
  }
  if (const toml::table* t = doc.get_table(root, "psins_record", "")) {
    const std::string p = "psins_record.";
    doc.check_keys(*t, {"record", "latitude", "longitude", "height", "psins_time", "optional"}, p);
    if (t->contains("record")) s.psins_record = resolve_record(doc.get_string(*t, "record", p, ""), origin);
    s.psins_latitude = doc.get_quantity(*t, "latitude", p, Dimension::kAngle, s.psins_latitude);
    s.psins_longitude = doc.get_quantity(*t, "longitude", p, Dimension::kAngle, s.psins_longitude);
    s.psins_height = doc.get_quantity(*t, "height", p, Dimension::kLength, s.psins_height);
    s.psins_seconds = doc.get_quantity(*t, "psins_time", p, Dimension::kTime, s.psins_seconds);
    s.psins_optional = doc.get_bool(*t, "optional", p, false);
    if (std::abs(s.psins_latitude) > 90.0 * units::deg) doc.fail(*t, "latitude", p, "must be within -90..90 deg");
  }
  if (const toml::table* t = doc.get_table(root, "calibrate_navigate", "")) {
    doc.check_keys(*t, {"pairs", "navigation_noise"}, "calibrate_navigate.");
    s.calibrate_navigate_noise = doc.get_bool(*t, "navigation_noise", "calibrate_navigate.", s.calibrate_navigate_noise);
    if (const toml::node* n = t->get("pairs")) {
      const toml::array* a = n->as_array();
      if (a == nullptr) doc.fail(*t, "pairs", "calibrate_navigate.", "expected [[\"cal18\", \"fan48\"], ...]");
      s.calibrate_navigate.clear();
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::array* pr = a->get(i)->as_array();
        if (pr == nullptr || pr->size() != 2 || !pr->get(0)->is_string() || !pr->get(1)->is_string())
          doc.fail_at(*a->get(i), fmt::format("calibrate_navigate.pairs[{}]", i),
                      "expected a pair of scheme names [\"calibration scheme\", \"navigation scheme\"]");
        s.calibrate_navigate.emplace_back(resolve_ref(std::string(pr->get(0)->as_string()->get()), "schemes", origin),
                                          resolve_ref(std::string(pr->get(1)->as_string()->get()), "schemes", origin));
      }
    }
  }
  if (const toml::table* t = doc.get_table(root, "at_sea", "")) {
    const std::string p = "at_sea.";
    doc.check_keys(*t, {"schemes", "trajectory", "duration", "quick_duration", "rate", "modes", "outage_start",
                        "outage_length", "series_interval", "gnss_position_noise", "gnss_velocity_noise", "lever_arm",
                        "velocity_log_noise", "effect_bases", "effect_terms", "effect_scale_factor", "effect_asymmetry",
                        "effect_duration"},
                   p);
    if (t->contains("schemes")) {
      s.at_sea_schemes.clear();
      for (const std::string& n : strings(doc, *t, "schemes", p)) s.at_sea_schemes.push_back(resolve_ref(n, "schemes", origin));
      if (s.at_sea_schemes.empty()) doc.fail(*t, "schemes", p, "name at least one scheme");
    }
    if (t->contains("trajectory"))
      s.at_sea_trajectory = resolve_ref(doc.get_string(*t, "trajectory", p, ""), "trajectories", origin);
    s.at_sea_duration = doc.get_quantity(*t, "duration", p, Dimension::kTime, s.at_sea_duration);
    s.quick_at_sea_duration = doc.get_quantity(*t, "quick_duration", p, Dimension::kTime, s.quick_at_sea_duration);
    s.at_sea_rate = doc.get_quantity(*t, "rate", p, Dimension::kFrequency, s.at_sea_rate);
    s.at_sea_outage_start = doc.get_quantity(*t, "outage_start", p, Dimension::kTime, s.at_sea_outage_start);
    s.at_sea_outage_length = doc.get_quantity(*t, "outage_length", p, Dimension::kTime, s.at_sea_outage_length);
    s.at_sea_series_interval = doc.get_quantity(*t, "series_interval", p, Dimension::kTime, s.at_sea_series_interval);
    s.at_sea_gnss_position_noise =
        doc.get_quantity(*t, "gnss_position_noise", p, Dimension::kLength, s.at_sea_gnss_position_noise);
    s.at_sea_gnss_velocity_noise =
        doc.get_quantity(*t, "gnss_velocity_noise", p, Dimension::kVelocity, s.at_sea_gnss_velocity_noise);
    s.at_sea_velocity_log_noise =
        doc.get_quantity(*t, "velocity_log_noise", p, Dimension::kVelocity, s.at_sea_velocity_log_noise);
    if (t->contains("lever_arm")) {
      const toml::array* a = t->get("lever_arm")->as_array();
      if (a == nullptr || a->size() != 3)
        doc.fail(*t, "lever_arm", p, "expected three lengths, body x, y, z, e.g. [\"0 m\", \"2 m\", \"10 m\"]");
      s.at_sea_lever_arm = axes_quantity(doc, *t, "lever_arm", p, Dimension::kLength, s.at_sea_lever_arm);
    }
    if (t->contains("modes")) {
      s.at_sea_modes = strings(doc, *t, "modes", p);
      if (s.at_sea_modes.empty()) doc.fail(*t, "modes", p, "name at least one mode");
      for (std::size_t i = 0; i < s.at_sea_modes.size(); ++i) {
        const std::string& m = s.at_sea_modes[i];
        if (m != "inertial" && m != "damped" && m != "gnss")
          doc.fail_at(*t->get("modes")->as_array()->get(i), fmt::format("{}modes[{}]", p, i),
                      fmt::format("unknown mode '{}'; expected inertial, damped or gnss", m));
        for (std::size_t k = 0; k < i; ++k)
          if (s.at_sea_modes[k] == m)
            doc.fail_at(*t->get("modes")->as_array()->get(i), fmt::format("{}modes[{}]", p, i),
                        fmt::format("mode '{}' named twice", m));
      }
    }
    if (t->contains("effect_bases")) {
      s.at_sea_effect_bases = strings(doc, *t, "effect_bases", p);
      for (std::size_t i = 0; i < s.at_sea_effect_bases.size(); ++i) {
        const std::string& b = s.at_sea_effect_bases[i];
        if (b != "static" && b != "moored" && b != "voyage" && b != "voyage_isolated")
          doc.fail_at(*t->get("effect_bases")->as_array()->get(i), fmt::format("{}effect_bases[{}]", p, i),
                      fmt::format("unknown base '{}'; expected static, moored, voyage or voyage_isolated", b));
      }
    }
    if (t->contains("effect_terms")) {
      s.at_sea_effect_terms = strings(doc, *t, "effect_terms", p);
      for (std::size_t i = 0; i < s.at_sea_effect_terms.size(); ++i) {
        try {
          io::parse_error_term(s.at_sea_effect_terms[i]);
        } catch (const io::InputError& e) {
          doc.fail_at(*t->get("effect_terms")->as_array()->get(i), fmt::format("{}effect_terms[{}]", p, i), e.what());
        }
      }
    }
    s.at_sea_effect_scale_factor = doc.find_quantity(*t, "effect_scale_factor", p, Dimension::kRatio);
    s.at_sea_effect_asymmetry = doc.get_quantity(*t, "effect_asymmetry", p, Dimension::kRatio, s.at_sea_effect_asymmetry);
    s.at_sea_effect_duration = doc.find_quantity(*t, "effect_duration", p, Dimension::kTime);
    if (!(s.at_sea_duration > 0)) doc.fail(*t, "duration", p, "must be positive");
    if (!(s.quick_at_sea_duration > 0)) doc.fail(*t, "quick_duration", p, "must be positive");
    if (!(s.at_sea_rate > 0)) doc.fail(*t, "rate", p, "must be positive");
    if (!(s.at_sea_outage_start >= 0)) doc.fail(*t, "outage_start", p, "must be >= 0 s");
    if (!(s.at_sea_outage_length >= 0)) doc.fail(*t, "outage_length", p, "must be >= 0 s (0: no outage)");
    if (!(s.at_sea_outage_start + s.at_sea_outage_length <= s.at_sea_duration))
      doc.fail(*t, "outage_length", p, "the outage must end within the duration");
    if (!(s.at_sea_gnss_position_noise > 0)) doc.fail(*t, "gnss_position_noise", p, "must be positive");
    if (!(s.at_sea_gnss_velocity_noise > 0)) doc.fail(*t, "gnss_velocity_noise", p, "must be positive");
    if (!(s.at_sea_velocity_log_noise > 0)) doc.fail(*t, "velocity_log_noise", p, "must be positive");
    if (s.at_sea_effect_duration && !(*s.at_sea_effect_duration > 0)) doc.fail(*t, "effect_duration", p, "must be positive");
    const double n = s.at_sea_series_interval * s.at_sea_rate;
    if (!(s.at_sea_series_interval > 0) || std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
      doc.fail(*t, "series_interval", p, "must be a whole number of samples at the rate");
  }
  if (const toml::table* t = doc.get_table(root, "calibration_at_sea", "")) {
    const std::string p = "calibration_at_sea.";
    doc.check_keys(*t, {"schemes", "trajectory", "durations", "quick_durations", "rate", "gnss_position_noise",
                        "gnss_velocity_noise", "recalibration_scheme", "recalibration_duration",
                        "quick_recalibration_duration", "change_at", "coast", "gyro_bias_step",
                        "gyro_scale_factor_step", "accel_bias_step", "accel_scale_factor_step"},
                   p);
    if (t->contains("schemes")) {
      s.calibration_at_sea_schemes.clear();
      for (const std::string& n : strings(doc, *t, "schemes", p))
        s.calibration_at_sea_schemes.push_back(resolve_ref(n, "schemes", origin));
      if (s.calibration_at_sea_schemes.empty()) doc.fail(*t, "schemes", p, "name at least one scheme");
    }
    if (t->contains("trajectory"))
      s.calibration_at_sea_trajectory = resolve_ref(doc.get_string(*t, "trajectory", p, ""), "trajectories", origin);
    for (const char* key : {"durations", "quick_durations"}) {
      if (!t->contains(key)) continue;
      std::vector<double> v = quantities(doc, *t, key, p, Dimension::kTime);
      if (v.empty()) doc.fail(*t, key, p, "name at least one duration");
      for (double d : v)
        if (!(d > 0)) doc.fail(*t, key, p, "every duration must be positive");
      (std::string(key) == "durations" ? s.calibration_at_sea_durations : s.quick_calibration_at_sea_durations) = v;
    }
    s.calibration_at_sea_rate = doc.get_quantity(*t, "rate", p, Dimension::kFrequency, s.calibration_at_sea_rate);
    if (!(s.calibration_at_sea_rate > 0)) doc.fail(*t, "rate", p, "must be positive");
    s.calibration_at_sea_gnss_position_noise =
        doc.get_quantity(*t, "gnss_position_noise", p, Dimension::kLength, s.calibration_at_sea_gnss_position_noise);
    s.calibration_at_sea_gnss_velocity_noise =
        doc.get_quantity(*t, "gnss_velocity_noise", p, Dimension::kVelocity, s.calibration_at_sea_gnss_velocity_noise);
    if (!(s.calibration_at_sea_gnss_position_noise > 0)) doc.fail(*t, "gnss_position_noise", p, "must be positive");
    if (!(s.calibration_at_sea_gnss_velocity_noise > 0)) doc.fail(*t, "gnss_velocity_noise", p, "must be positive");
    if (t->contains("recalibration_scheme"))
      s.sea_recalibration_scheme = resolve_ref(doc.get_string(*t, "recalibration_scheme", p, ""), "schemes", origin);
    s.sea_recalibration_duration =
        doc.get_quantity(*t, "recalibration_duration", p, Dimension::kTime, s.sea_recalibration_duration);
    s.quick_sea_recalibration_duration =
        doc.get_quantity(*t, "quick_recalibration_duration", p, Dimension::kTime, s.quick_sea_recalibration_duration);
    s.sea_recalibration_change_at = doc.get_quantity(*t, "change_at", p, Dimension::kTime, s.sea_recalibration_change_at);
    s.sea_recalibration_coast = doc.get_quantity(*t, "coast", p, Dimension::kTime, s.sea_recalibration_coast);
    s.sea_gyro_bias_step = axes_quantity(doc, *t, "gyro_bias_step", p, Dimension::kAngularRate, s.sea_gyro_bias_step);
    s.sea_gyro_scale_factor_step =
        axes_quantity(doc, *t, "gyro_scale_factor_step", p, Dimension::kRatio, s.sea_gyro_scale_factor_step);
    s.sea_accel_bias_step = axes_quantity(doc, *t, "accel_bias_step", p, Dimension::kAcceleration, s.sea_accel_bias_step);
    s.sea_accel_scale_factor_step =
        axes_quantity(doc, *t, "accel_scale_factor_step", p, Dimension::kRatio, s.sea_accel_scale_factor_step);
    if (!(s.sea_recalibration_duration > 0)) doc.fail(*t, "recalibration_duration", p, "must be positive");
    if (!(s.quick_sea_recalibration_duration > 0)) doc.fail(*t, "quick_recalibration_duration", p, "must be positive");
    if (!(s.sea_recalibration_change_at >= 0) || !(s.sea_recalibration_change_at < s.sea_recalibration_duration))
      doc.fail(*t, "change_at", p, "must be within [0, recalibration_duration)");
    if (!(s.sea_recalibration_coast >= 0) ||
        !(s.sea_recalibration_coast <= s.sea_recalibration_duration - s.sea_recalibration_change_at) ||
        !(s.sea_recalibration_coast < s.sea_recalibration_duration))
      doc.fail(*t, "coast", p, "must be >= 0 s (0: none) and fit between change_at and the duration's end");
  }
  if (const toml::table* t = doc.get_table(root, "quick", "")) {
    doc.check_keys(*t, {"duration", "runs"}, "quick.");
    s.quick_duration = doc.get_quantity(*t, "duration", "quick.", Dimension::kTime, s.quick_duration);
    s.quick_runs = positive_int(doc, *t, "runs", "quick.", s.quick_runs);
    if (!(s.quick_duration > 0)) doc.fail(*t, "duration", "quick.", "must be positive");
  }
  return s;
}

StudyConfig load_study(const std::string& name_or_path) {
  const io::NamedText t = io::builtin_or_file("studies", name_or_path, "study");
  return parse_study(t.text, t.origin);
}

void check_study(const StudyConfig& s) {
  std::vector<std::string> all = s.schemes;
  for (const auto* v : {&s.navigation_schemes, &s.dwell_schemes, &s.monte_carlo_schemes, &s.calibration_schemes,
                        &s.calibration_duration_schemes, &s.calibration_mc_schemes})
    all.insert(all.end(), v->begin(), v->end());
  if (has(s, "recalibration")) all.push_back(s.recalibration_scheme);
  if (has(s, "at_sea")) {
    all.insert(all.end(), s.at_sea_schemes.begin(), s.at_sea_schemes.end());
    const std::vector<std::string> names = io::builtin_trajectory_names();
    if (std::find(names.begin(), names.end(), s.at_sea_trajectory) == names.end() && !fs::exists(s.at_sea_trajectory))
      throw io::InputError(s.origin, 0, "at_sea.trajectory",
                           fmt::format("'{}' is neither a built-in trajectory nor a file", s.at_sea_trajectory));
  }
  if (has(s, "calibration_at_sea")) {
    all.insert(all.end(), s.calibration_at_sea_schemes.begin(), s.calibration_at_sea_schemes.end());
    all.push_back(s.sea_recalibration_scheme);
    io::load_error_model(s.calibration_errors);
    const std::vector<std::string> names = io::builtin_trajectory_names();
    const std::string& tr = s.calibration_at_sea_trajectory;
    if (std::find(names.begin(), names.end(), tr) == names.end() && !fs::exists(tr))
      throw io::InputError(s.origin, 0, "calibration_at_sea.trajectory",
                           fmt::format("'{}' is neither a built-in trajectory nor a file", tr));
  }
  if (has(s, "calibrate_navigate"))
    for (const auto& [cal, nv] : s.calibrate_navigate) {
      all.push_back(cal);
      all.push_back(nv);
    }
  io::load_error_model(s.errors);
  for (const char* sec : {"calibration", "calibration_monte_carlo", "calibrate_navigate", "recalibration"})
    if (has(s, sec)) io::load_error_model(s.calibration_errors);
  for (const std::string& n : all) {
    io::RunConfig c = base_run(s, n, false);
    io::resolve_run(c);  // loads the scheme, checks the timing against its turntable
  }
  if (has(s, "dwell_sweep"))
    for (const std::string& n : or_default(s.dwell_schemes, or_default(s.navigation_schemes, s.schemes, false), true))
      for (double d : s.dwells) {
        io::RunConfig c = base_run(s, n, false);
        c.timing.dwell = d;
        io::resolve_run(c);
      }
  if (has(s, "psins_record") && !s.psins_record.empty() && !s.psins_optional)
    for (const char* f : {"imu.bin", "truth_psins.csv", "estimate_psins.csv"})
      if (!fs::exists(fs::path(s.psins_record) / f))
        throw io::InputError(s.origin, 0, "psins_record.record",
                             fmt::format("{}: no such file", (fs::path(s.psins_record) / f).string()));
  if ((has(s, "real_data") || has(s, "noise")) && !s.records_optional)
    for (const std::string& r : s.records)
      if (!fs::exists(r)) throw io::InputError(s.origin, 0, "real_data.records", fmt::format("{}: no such file", r));
}

std::vector<Json> plan_study(const StudyConfig& s, bool quick) {
  check_study(s);
  std::vector<Json> jobs;
  const Json timing = timing_json(s);
  const std::vector<std::string> nav = or_default(s.navigation_schemes, s.schemes, false);
  const imu::ImuErrorModel errors = io::load_error_model(s.errors);
  Json E = Json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) E.push_back(errors.gyro.E(i, j));
  if (has(s, "modulation")) {
    std::vector<std::string> schemes = s.schemes;
    if (has(s, "paper")) schemes.push_back("fan48-table3");
    for (const std::string& n : schemes)
      jobs.push_back({{"id", "modulation/" + short_name(n)},
                      {"type", "modulation"},
                      {"scheme", n},
                      {"timing", timing},
                      {"gyro_E", E},
                      {"latitude_deg", s.latitude / units::deg},
                      {"track_interval_s", 1.0}});
  }
  if (has(s, "misalignment")) {
    Json Em = Json::array();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Em.push_back(i == j ? 0.0 : s.gyro_misalignment);
    for (const std::string& n : s.schemes)
      if (short_name(n) != "none")
        jobs.push_back({{"id", "misalignment/" + short_name(n)},
                        {"type", "misalignment"},
                        {"scheme", n},
                        {"timing", timing},
                        {"E", Em},
                        {"duration_s", s.misalignment_duration},
                        {"interval_s", s.misalignment_interval}});
  }
  if (has(s, "observability")) {
    Json site = {{"latitude_deg", s.observability_latitude / units::deg}, {"height_m", 0.0}};
    if (s.gravity) site["gravity_m_s2"] = *s.gravity;
    for (const std::string& n : s.schemes)
      if (short_name(n) != "none")
        jobs.push_back({{"id", "observability/" + short_name(n)},
                        {"type", "observability"},
                        {"scheme", n},
                        {"timing", timing},
                        {"site", site},
                        {"sequences", s.observability_sequences},
                        {"covariance", true},
                        {"series", true}});
    if (has(s, "paper")) {
      // Table 5's conditions for the 48-sequence column: IMU x starting North (NOTES.md).
      Json start = site;
      start["start"] = "N,E,D";
      jobs.push_back({{"id", "paper/table5-fan48"},
                      {"type", "observability"},
                      {"scheme", "fan48"},
                      {"timing", Json::object()},
                      {"site", start},
                      {"sequences", 0},
                      {"covariance", false},
                      {"series", false}});
    }
  }
  auto nav_job = [&](const std::string& id, io::RunConfig c, bool series) {
    Json j = {{"id", id}, {"type", "navigation"}, {"run", pipeline::run_config_json(c)}};
    j["options"] = {{"output_interval_s", s.series_interval}, {"check_interval_s", 1.0}};
    j["series"] = series;
    jobs.push_back(j);
  };
  if (has(s, "navigation"))
    for (const std::string& n : nav) nav_job("navigation/" + short_name(n), base_run(s, n, quick), true);
  if (has(s, "dwell_sweep"))
    for (const std::string& n : or_default(s.dwell_schemes, nav, true))
      for (double d : s.dwells) {
        io::RunConfig c = base_run(s, n, quick);
        c.timing.dwell = d;
        nav_job(fmt::format("dwell/{}/{}", short_name(n), quantity_tag(d)), c, false);
      }
  if (has(s, "error_terms"))
    for (const std::string& n : nav)
      for (const std::string& t : s.terms) {
        io::RunConfig c = base_run(s, n, quick);
        c.error_terms = {t};
        nav_job(fmt::format("terms/{}/{}", short_name(n), t), c, false);
      }
  if (has(s, "monte_carlo")) {
    const int runs = quick ? std::min(s.quick_runs, s.runs) : s.runs;
    for (const std::string& n : or_default(s.monte_carlo_schemes, nav, true))
      for (int k = 0; k < runs; k += s.seeds_per_job) {
        io::RunConfig c = base_run(s, n, quick);
        c.noise = true;
        c.seed = s.first_seed + static_cast<std::uint64_t>(k);
        std::vector<std::uint64_t> seeds;
        for (int i = k; i < std::min(runs, k + s.seeds_per_job); ++i)
          seeds.push_back(s.first_seed + static_cast<std::uint64_t>(i));
        Json j = {{"id", fmt::format("monte_carlo/{}/seeds-{}-{}", short_name(n), seeds.front(), seeds.back())},
                  {"type", "navigation_monte_carlo"},
                  {"run", pipeline::run_config_json(c)},
                  {"seeds", seeds}};
        j["options"] = {{"output_interval_s", s.series_interval}, {"check_interval_s", 1.0}};
        jobs.push_back(j);
      }
  }
  if (has(s, "real_data"))
    for (const std::string& r : s.records) {
      if (!fs::exists(r)) continue;  // optional and absent (check_study)
      for (std::size_t w = 0; w < s.windows.size(); ++w)
        jobs.push_back({{"id", fmt::format("alignment/{}/window-{}", fs::path(r).stem().string(), w + 1)},
                        {"type", "alignment"},
                        {"record", r},
                        {"align_start_s", s.windows[w].start},
                        {"align_length_s", s.windows[w].length},
                        {"coarse_length_s", s.windows[w].coarse}});
    }
  if (has(s, "noise"))
    for (const std::string& r : s.records) {
      if (!fs::exists(r)) continue;  // optional and absent (check_study)
      jobs.push_back({{"id", "allan/" + fs::path(r).stem().string()},
                      {"type", "allan"},
                      {"record", r},
                      {"errors", s.errors},
                      {"points_per_decade", s.noise_points_per_decade},
                      {"rest_only", s.noise_rest_only}});
    }
  // The calibration records: each scheme after the static start, the true errors with noise,
  // the same seed for every scheme (the same noise).
  const double cal_duration = quick ? std::min(s.quick_calibration_duration, s.calibration_duration)
                                    : s.calibration_duration;
  const Json site = {{"latitude_deg", s.latitude / units::deg}, {"longitude_deg", s.longitude / units::deg},
                     {"height_m", s.height}};
  auto record = [&](const std::string& scheme, double duration) {
    return Json{{"scheme", scheme},
                {"timing", timing},
                {"errors", s.calibration_errors},
                {"site", site},
                {"start_after_s", s.calibration_static_start},
                {"duration_s", s.calibration_static_start + duration},
                {"rate_hz", s.rate},
                {"noise", true},
                {"seed", s.first_seed}};
  };
  const std::vector<std::string> cal_schemes = or_default(s.calibration_schemes, s.schemes, true);
  const std::vector<std::string> sweep_schemes = or_default(s.calibration_duration_schemes, cal_schemes, true);
  if (has(s, "calibration")) {
    for (const std::string& n : cal_schemes)
      if (short_name(n) != "none") {
        Json j = record(n, cal_duration);
        j["id"] = "calibration/" + short_name(n);
        j["type"] = "calibration";
        j["curve_interval_s"] = 60.0;
        jobs.push_back(j);
      }
    for (const std::string& n : sweep_schemes)
      for (double d : quick ? s.quick_calibration_durations : s.calibration_durations) {
        Json j = record(n, d);
        j["id"] = fmt::format("calibration_duration/{}/{}", short_name(n), quantity_tag(d));
        j["type"] = "calibration";
        jobs.push_back(j);
      }
    // Noise free (the --quick duration in every run: the recovery does not need more): every
    // injected parameter should come back within 1% (0.5% for fan48).
    for (const std::string& n : sweep_schemes) {
      Json j = record(n, std::min(s.quick_calibration_duration, s.calibration_duration));
      j["id"] = "calibration_noise_free/" + short_name(n);
      j["type"] = "calibration";
      j["noise"] = false;
      jobs.push_back(j);
    }
  }
  if (has(s, "calibration_monte_carlo"))
    for (const std::string& n : or_default(s.calibration_mc_schemes, sweep_schemes, true)) {
      Json j = record(n, cal_duration);
      j.erase("seed");
      j["id"] = "calibration_monte_carlo/" + short_name(n);
      j["type"] = "calibration_monte_carlo";
      j["runs"] = quick ? std::min(s.quick_calibration_mc_runs, s.calibration_mc_runs) : s.calibration_mc_runs;
      j["first_seed"] = s.first_seed;
      j["threads"] = 1;  // the study's pool runs the jobs in parallel
      jobs.push_back(j);
    }
  if (has(s, "calibrate_navigate"))
    for (const auto& [cal, nv] : s.calibrate_navigate) {
      io::RunConfig c = base_run(s, nv, quick);
      c.errors = s.calibration_errors;
      c.noise = s.calibrate_navigate_noise;
      c.seed = s.first_seed;
      c.init = "truth";
      jobs.push_back({{"id", fmt::format("calibrate_navigate/{}-{}", short_name(cal), short_name(nv))},
                      {"type", "calibrate_navigate"},
                      {"calibration", record(cal, cal_duration)},
                      {"run", pipeline::run_config_json(c)},
                      {"output_interval_s", s.series_interval},
                      {"series", true}});
    }
  if (has(s, "recalibration")) {
    const double change = quick ? s.quick_recalibration_change_at : s.recalibration_change_at;
    auto per_axis = [](const Vec3& v, double unit) { return Json{v.x() / unit, v.y() / unit, v.z() / unit}; };
    jobs.push_back({{"id", "recalibration/" + short_name(s.recalibration_scheme)},
                    {"type", "recalibration"},
                    {"scheme", s.recalibration_scheme},
                    {"timing", timing},
                    {"errors", s.calibration_errors},
                    {"site", site},
                    {"rate_hz", s.rate},
                    {"noise", s.recalibration_noise},
                    {"seed", s.first_seed},
                    {"step",
                     {{"gyro_bias_deg_h", per_axis(s.gyro_bias_step, units::deg_per_h)},
                      {"gyro_scale_factor_ppm", per_axis(s.gyro_scale_factor_step, units::ppm)},
                      {"accel_bias_ug", per_axis(s.accel_bias_step, units::ug)},
                      {"accel_scale_factor_ppm", per_axis(s.accel_scale_factor_step, units::ppm)}}},
                    {"change_at_s", change},
                    {"recalibrate_at_s", change + s.recalibration_delay},
                    {"window_s", quick ? s.quick_recalibration_window : s.recalibration_window},
                    {"duration_s", quick ? s.quick_recalibration_duration : s.recalibration_duration},
                    {"output_interval_s", s.series_interval},
                    {"series", true}});
  }
  if (has(s, "at_sea")) {
    // The voyage: each scheme with the error model and its noise, every mode on the same samples.
    // --quick shortens it, and the outage with it in proportion.
    const double dur = quick ? std::min(s.quick_at_sea_duration, s.at_sea_duration) : s.at_sea_duration;
    const double scale = dur / s.at_sea_duration;
    const Json gnss = {{"position_noise_m", s.at_sea_gnss_position_noise},
                       {"velocity_noise_mps", s.at_sea_gnss_velocity_noise},
                       {"lever_arm_body_m", {s.at_sea_lever_arm.x(), s.at_sea_lever_arm.y(), s.at_sea_lever_arm.z()}},
                       {"outage_start_s", s.at_sea_outage_start * scale},
                       {"outage_length_s", s.at_sea_outage_length * scale}};
    auto at_sea = [&](const std::string& id, const std::string& scheme, double duration) {
      return Json{{"id", id},
                  {"type", "at_sea"},
                  {"trajectory", s.at_sea_trajectory},
                  {"scheme", scheme},
                  {"timing", timing},
                  {"errors", s.errors},
                  {"noise", true},
                  {"seed", s.first_seed},
                  {"rate_hz", s.at_sea_rate},
                  {"duration_s", duration},
                  {"modes", s.at_sea_modes},
                  {"base", "voyage"},
                  {"heading_isolation", false},
                  {"gnss", gnss},
                  {"velocity_log_noise_mps", s.at_sea_velocity_log_noise},
                  {"series_interval_s", s.at_sea_series_interval},
                  {"series", true}};
    };
    for (const std::string& n : s.at_sea_schemes) jobs.push_back(at_sea("at_sea/" + short_name(n), n, dur));
    // The vehicle's motion on the modulation: only the gyro scale factor and asymmetry, no noise,
    // pure inertial, on each base; heading isolation only where the outer axis is vertical.
    const double edur = std::min(s.at_sea_effect_duration.value_or(s.at_sea_duration), dur);
    for (const std::string& n : s.at_sea_schemes) {
      const rotation::Scheme sch = io::load_scheme(n);
      const bool can_isolate = std::abs(std::abs(sch.turntable.outer_axis_b.z()) - 1.0) < 1e-12;
      for (const std::string& term : s.at_sea_effect_terms)
        for (const std::string& b : s.at_sea_effect_bases) {
          if (b == "voyage_isolated" && !can_isolate) continue;
          const std::string tag = term.rfind("gyro.", 0) == 0 ? term.substr(5) : term;
          Json j = at_sea(fmt::format("at_sea_effect/{}/{}/{}", short_name(n), tag, b), n, edur);
          j["noise"] = false;
          j["modes"] = {"inertial"};
          j["base"] = b == "voyage_isolated" ? "voyage" : b;
          j["heading_isolation"] = b == "voyage_isolated";
          j["error_terms"] = {term};
          if (s.at_sea_effect_scale_factor) j["gyro_scale_factor_ppm"] = *s.at_sea_effect_scale_factor / units::ppm;
          j["gyro_asymmetry_ppm"] = s.at_sea_effect_asymmetry / units::ppm;
          j.erase("gnss");
          j.erase("velocity_log_noise_mps");
          jobs.push_back(j);
        }
    }
  }
  if (has(s, "calibration_at_sea")) {
    // In service on the voyage and on the bench, the same scheme, length, errors, noise and seed:
    // the calibration section's record but for the base. The moving base's filter propagates
    // at the measurement rate, so the IMU's rate costs little at sea; both run at `rate`.
    for (const std::string& n : s.calibration_at_sea_schemes)
      for (double d : quick ? s.quick_calibration_at_sea_durations : s.calibration_at_sea_durations) {
        Json bench = record(n, d);
        bench["rate_hz"] = s.calibration_at_sea_rate;
        Json sea = bench;
        sea.erase("site");  // a trajectory starts where its file says
        sea["trajectory"] = s.calibration_at_sea_trajectory;
        sea["gnss_position_noise_m"] = s.calibration_at_sea_gnss_position_noise;
        sea["gnss_velocity_noise_mps"] = s.calibration_at_sea_gnss_velocity_noise;
        sea["id"] = fmt::format("calibration_at_sea/{}/{}", short_name(n), quantity_tag(d));
        sea["type"] = "calibration";
        bench["id"] = fmt::format("calibration_at_sea_bench/{}/{}", short_name(n), quantity_tag(d));
        bench["type"] = "calibration";
        jobs.push_back(sea);
        jobs.push_back(bench);
      }
    // Continuous re-calibration at sea: --quick shortens the voyage, the step and the coast with it.
    const double dur = quick ? std::min(s.quick_sea_recalibration_duration, s.sea_recalibration_duration)
                             : s.sea_recalibration_duration;
    const double scale = dur / s.sea_recalibration_duration;
    auto per_axis = [](const Vec3& v, double unit) { return Json{v.x() / unit, v.y() / unit, v.z() / unit}; };
    jobs.push_back({{"id", "sea_recalibration/" + short_name(s.sea_recalibration_scheme)},
                    {"type", "sea_recalibration"},
                    {"trajectory", s.calibration_at_sea_trajectory},
                    {"scheme", s.sea_recalibration_scheme},
                    {"timing", timing},
                    {"errors", s.calibration_errors},
                    {"rate_hz", s.calibration_at_sea_rate},
                    {"noise", true},
                    {"seed", s.first_seed},
                    {"step",
                     {{"gyro_bias_deg_h", per_axis(s.sea_gyro_bias_step, units::deg_per_h)},
                      {"gyro_scale_factor_ppm", per_axis(s.sea_gyro_scale_factor_step, units::ppm)},
                      {"accel_bias_ug", per_axis(s.sea_accel_bias_step, units::ug)},
                      {"accel_scale_factor_ppm", per_axis(s.sea_accel_scale_factor_step, units::ppm)}}},
                    {"change_at_s", s.sea_recalibration_change_at * scale},
                    {"coast_at_s", s.sea_recalibration_coast > 0 ? dur - s.sea_recalibration_coast * scale : 0.0},
                    {"duration_s", dur},
                    {"gnss_position_noise_m", s.calibration_at_sea_gnss_position_noise},
                    {"gnss_velocity_noise_mps", s.calibration_at_sea_gnss_velocity_noise},
                    {"output_interval_s", 60.0},
                    {"series", true},
                    {"series_points", 400}});
  }
  if (has(s, "psins_record") && !s.psins_record.empty() && fs::exists(fs::path(s.psins_record) / "imu.bin")) {
    const fs::path dir(s.psins_record);
    jobs.push_back({{"id", "psins_record/" + dir.filename().string()},
                    {"type", "psins_record"},
                    {"record", (dir / "imu.bin").string()},
                    {"truth_csv", (dir / "truth_psins.csv").string()},
                    {"estimate_csv", (dir / "estimate_psins.csv").string()},
                    {"site", {{"latitude_deg", s.psins_latitude / units::deg},
                              {"longitude_deg", s.psins_longitude / units::deg},
                              {"height_m", s.psins_height}}},
                    {"with", "all"},
                    {"reference", "accel"},
                    {"min_passes", 5},
                    {"max_passes", 5},
                    {"psins_seconds", s.psins_seconds}});
  }
  return jobs;
}

Json study_document(const StudyConfig& s, bool quick) {
  Json j = pipeline::document(io::documents::kStudy);
  j.update(study_json(s, quick));
  return j;
}

Json study_json(const StudyConfig& s, bool quick) {
  Json j;
  j["name"] = s.name;
  j["title"] = s.title;
  j["origin"] = s.origin;
  j["quick"] = quick;
  j["schemes"] = s.schemes;
  j["errors"] = s.errors;
  j["sections"] = s.sections;
  j["site"] = {{"latitude_deg", s.latitude / units::deg}, {"longitude_deg", s.longitude / units::deg},
               {"height_m", s.height}};
  j["timing"] = timing_json(s);
  j["navigation"] = {{"duration_s", quick ? std::min(s.quick_duration, s.duration) : s.duration},
                     {"rate_hz", s.rate},
                     {"init", s.init},
                     {"series_interval_s", s.series_interval}};
  j["monte_carlo"] = {{"runs", quick ? std::min(s.quick_runs, s.runs) : s.runs},
                      {"first_seed", s.first_seed},
                      {"seeds_per_job", s.seeds_per_job}};
  j["observability"] = {{"latitude_deg", s.observability_latitude / units::deg},
                        {"sequences", s.observability_sequences},
                        {"gravity_m_s2", s.gravity ? Json(*s.gravity) : Json(nullptr)}};
  j["calibration"] = {
      {"errors", s.calibration_errors},
      {"static_start_s", s.calibration_static_start},
      {"duration_s", quick ? std::min(s.quick_calibration_duration, s.calibration_duration) : s.calibration_duration},
      {"durations_s", quick ? s.quick_calibration_durations : s.calibration_durations},
      {"seed", s.first_seed},
      {"monte_carlo_runs",
       quick ? std::min(s.quick_calibration_mc_runs, s.calibration_mc_runs) : s.calibration_mc_runs}};
  j["noise"] = {{"points_per_decade", s.noise_points_per_decade}, {"rest_only", s.noise_rest_only}};
  if (!s.psins_record.empty()) j["psins_record"] = {{"psins_seconds", s.psins_seconds}};
  if (has(s, "at_sea")) {
    const double dur = quick ? std::min(s.quick_at_sea_duration, s.at_sea_duration) : s.at_sea_duration;
    const double scale = dur / s.at_sea_duration;
    Json schemes = Json::array();
    for (const std::string& n : s.at_sea_schemes) schemes.push_back(short_name(n));
    j["at_sea"] = {{"schemes", schemes},
                   {"trajectory", s.at_sea_trajectory},
                   {"duration_s", dur},
                   {"rate_hz", s.at_sea_rate},
                   {"modes", s.at_sea_modes},
                   {"outage_start_s", s.at_sea_outage_start * scale},
                   {"outage_length_s", s.at_sea_outage_length * scale},
                   {"series_interval_s", s.at_sea_series_interval},
                   {"effect_bases", s.at_sea_effect_bases},
                   {"effect_terms", s.at_sea_effect_terms},
                   {"effect_duration_s", std::min(s.at_sea_effect_duration.value_or(s.at_sea_duration), dur)},
                   {"effect_asymmetry_ppm", s.at_sea_effect_asymmetry / units::ppm},
                   {"effect_scale_factor_ppm", s.at_sea_effect_scale_factor ? Json(*s.at_sea_effect_scale_factor / units::ppm)
                                                                            : Json(nullptr)}};
  }
  if (has(s, "calibration_at_sea")) {
    Json schemes = Json::array();
    for (const std::string& n : s.calibration_at_sea_schemes) schemes.push_back(short_name(n));
    const double dur = quick ? std::min(s.quick_sea_recalibration_duration, s.sea_recalibration_duration)
                             : s.sea_recalibration_duration;
    const double scale = dur / s.sea_recalibration_duration;
    j["calibration_at_sea"] = {
        {"schemes", schemes},
        {"trajectory", s.calibration_at_sea_trajectory},
        {"durations_s", quick ? s.quick_calibration_at_sea_durations : s.calibration_at_sea_durations},
        {"rate_hz", s.calibration_at_sea_rate},
        {"errors", s.calibration_errors},
        {"static_start_s", s.calibration_static_start},
        {"gnss_position_noise_m", s.calibration_at_sea_gnss_position_noise},
        {"gnss_velocity_noise_mps", s.calibration_at_sea_gnss_velocity_noise},
        {"recalibration",
         {{"scheme", short_name(s.sea_recalibration_scheme)},
          {"duration_s", dur},
          {"change_at_s", s.sea_recalibration_change_at * scale},
          {"coast_at_s", s.sea_recalibration_coast > 0 ? Json(dur - s.sea_recalibration_coast * scale) : Json(nullptr)}}}};
  }
  return j;
}

}  // namespace rinskit::study
