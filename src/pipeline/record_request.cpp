#include "rinskit/pipeline/record_request.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <utility>

#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

// The keys both requests have; the navigation request's own; the study's.
const std::vector<const char*> kLogKeys = {"record", "scheme", "calibration", "site", "gravity_m_s2", "truth",
                                           "align_start_s", "align_length_s", "coarse_length_s",
                                           "samples_per_update"};
const std::vector<const char*> kNavigationKeys = {"init", "output_interval_s"};
// The aiding keys (apply_aiding_request's), less gravity_m_s2 which both requests read.
const std::vector<const char*> kAidingKeys = {"gnss",          "gnss_position_noise_m", "gnss_velocity_noise_mps",
                                              "velocity_log",  "velocity_log_noise_mps", "velocity_log_states",
                                              "sensor_matrices", "damping",            "damping_ratio",
                                              "smooth",        "filter_interval_s",     "noise_model",
                                              "vertical",      "zero_velocity_s",       "zero_velocity_noise_mps"};
const std::vector<const char*> kStudyKeys = {"id", "type"};

bool in(const std::vector<const char*>& keys, const std::string& k) {
  for (const char* c : keys)
    if (k == c) return true;
  return false;
}

// The library's option names (AlignWindowOptions, LogNavigationOptions) as the request's keys.
std::string request_key(const std::string& option) {
  static const std::pair<const char*, const char*> kMap[] = {
      {"start", "align_start_s"},
      {"length", "align_length_s"},
      {"coarse", "coarse_length_s"},
      {"output_interval", "output_interval_s"},
      {"gravity", "gravity_m_s2"},
      {"gnss_position_noise", "gnss_position_noise_m"},
      {"gnss_velocity_noise", "gnss_velocity_noise_mps"},
      {"velocity_log_noise", "velocity_log_noise_mps"},
      {"filter_interval", "filter_interval_s"},
      {"zero_velocity_noise", "zero_velocity_noise_mps"},
      {"zero_velocity", "zero_velocity_s"},
  };
  for (const auto& [o, k] : kMap)
    if (option == o) return k;
  return option;
}

// Run f, a library option's error named as the request's field.
template <typename F>
auto naming_fields(const LogRequest& r, F&& f) -> decltype(f()) {
  return naming_option_fields(r.origin, r.name, request_key, std::forward<F>(f));
}

// The shared part of both requests.
void read_log_request(const Json& j, const std::string& origin, const FieldName& name,
                      const RequestObjects* objects, LogRequest* q) {
  const RequestReader r{j, origin, name};
  q->origin = origin;
  q->name = name;
  const bool given_record = objects != nullptr && objects->open_record;
  if (given_record && r.has("record")) r.fail("record", "a record object is given: the request names no file");
  std::function<std::unique_ptr<io::ImuReader>()> open_raw;
  if (given_record) {
    q->record_object = true;
    q->record = objects->record_name.empty() ? std::string("record") : objects->record_name;
    open_raw = objects->open_record;
  } else {
    q->record = r.string("record", "");
    if (q->record.empty()) r.fail("record", "expected the path of an IMU log");
    const std::string path = q->record;
    open_raw = [path] { return io::open_imu_log(path); };
  }
  q->calibration = r.string("calibration", "");
  if (!q->calibration.empty()) {
    const imu::ImuErrorModel errors = io::load_calibration(q->calibration).errors;
    const std::string rec = q->record;
    q->open_record = [open_raw, errors, rec] { return io::compensated(open_raw(), errors, rec); };
  } else {
    q->open_record = open_raw;
  }
  const std::unique_ptr<io::ImuReader> log = q->open_record();
  const io::ImuHeader& hd = log->header();

  if (r.has("site")) {
    q->site_given = site_from(r, hd.site.value_or(earth::Geodetic{}));
    q->site = *q->site_given;
    if (hd.site) q->notes.push_back("the site given replaces the one the log states");
  } else if (hd.site) {
    q->site = *hd.site;
  } else {
    r.fail("site", fmt::format("{} states no position: give its latitude and longitude", q->record));
  }
  if (r.has("gravity_m_s2")) {
    q->gravity_given = r.positive("gravity_m_s2", 0.0);
    if (*q->gravity_given < 9.7 || *q->gravity_given > 9.9)
      r.fail("gravity_m_s2", fmt::format("expected 9.7 to 9.9 m/s^2, got {}", *q->gravity_given));
    q->gravity = q->gravity_given;
  } else if (hd.gravity) {
    q->gravity = *hd.gravity;
    q->notes.push_back(fmt::format("gravity {:.7f} m/s^2, as the log states", *q->gravity));
  }

  q->scheme = r.string("scheme", "");
  if (objects != nullptr && objects->scheme) {
    if (r.has("scheme")) r.fail("scheme", "a Scheme object is given: the request names no scheme");
    q->scheme_object = objects->scheme;
    q->scheme = objects->scheme->name;
    q->gimbal = hd.has_gimbal ? GimbalAttitude(*objects->scheme) : GimbalAttitude();
  } else {
    try {
      // A scheme named is loaded even for a log without encoder angles: a wrong name is an error.
      if (!q->scheme.empty()) io::load_scheme(q->scheme);
      q->gimbal = GimbalAttitude::of_log(hd, q->scheme);
    } catch (const std::exception& e) {
      r.fail("scheme", e.what());
    }
  }
  q->truth = r.string("truth", "");

  AlignWindowOptions& w = q->window;
  w.start = r.number("align_start_s", w.start);
  if (r.has("align_length_s")) {
    w.length = r.number("align_length_s", w.length);
    w.shorten_to_rest = false;  // a length given: a turn inside it is an error
    q->align_length_given = true;
  }
  w.coarse = r.number("coarse_length_s", w.coarse);
  w.samples_per_update = r.whole("samples_per_update", w.samples_per_update, 1, 4);
  if (q->gravity) w.gravity_offset = *q->gravity - earth::normal_gravity(q->site.lat, q->site.h);
}

void check_keys(const Json& j, const std::string& origin, const FieldName& name, bool navigation) {
  const RequestReader r{j, origin, name};
  if (!j.is_object())
    throw io::InputError(origin, 0, "", navigation ? "expected an object (the navigation request)"
                                                   : "expected an object (the alignment request)");
  for (const auto& [k, v] : j.items()) {
    if (in(kLogKeys, k) || in(kStudyKeys, k)) continue;
    const bool nav_key = in(kNavigationKeys, k) || in(kAidingKeys, k);
    if (nav_key && navigation) continue;
    if (nav_key) r.fail(k, "applies to a navigation, not to an alignment");
    r.fail(k, navigation ? "unknown field of a navigation request (docs/navigation.md lists them)"
                         : "unknown field of an alignment request (docs/alignment.md lists them)");
  }
}

Json log_request_json(const LogRequest& q) {
  Json j = Json::object();
  j["record"] = q.record;
  if (!q.scheme.empty()) j["scheme"] = q.scheme;
  if (!q.calibration.empty()) j["calibration"] = q.calibration;
  if (q.site_given) j["site"] = site_json(*q.site_given);
  if (q.gravity_given) j["gravity_m_s2"] = *q.gravity_given;
  if (!q.truth.empty()) j["truth"] = q.truth;
  j["align_start_s"] = q.window.start;
  if (q.align_length_given) j["align_length_s"] = q.window.length;
  j["coarse_length_s"] = q.window.coarse;
  j["samples_per_update"] = q.window.samples_per_update;
  return j;
}

std::string file_name(const LogRequest& q) {
  return q.record_object ? q.record : std::filesystem::path(q.record).filename().string();
}

}  // namespace

AlignmentRequest alignment_request(const Json& j, const std::string& origin, const FieldName& name,
                                   const RequestObjects* objects) {
  check_keys(j, origin, name, false);
  AlignmentRequest q;
  read_log_request(j, origin, name, objects, &q);
  naming_fields(q, [&] { q.window.validate(); });
  return q;
}

NavigationRequest navigation_request(const Json& j, const std::string& origin, const FieldName& name,
                                     const RequestObjects* objects) {
  check_keys(j, origin, name, true);
  NavigationRequest q;
  const RequestReader r{j, origin, name};
  LogNavigationOptions& o = q.options;
  o.init = r.string("init", o.init);  // checked before the log is opened
  if (o.init != "align" && o.init != "truth" && o.init != "gnss")
    r.fail("init", fmt::format("expected 'align', 'truth' or 'gnss', got '{}'", o.init));
  read_log_request(j, origin, name, objects, &q);
  o.output_interval = r.number("output_interval_s", o.output_interval);
  o.align = q.window;
  Json aiding = Json::object();
  for (const auto& [k, v] : j.items())
    if (in(kAidingKeys, k) && !v.is_null()) aiding[k] = v;
  q.noise_model = r.string("noise_model", "");
  q.vertical = r.string("vertical", "");
  try {
    apply_aiding_request(aiding, origin, &o);
  } catch (const io::InputError& e) {
    // apply_aiding_request names the request's key; the caller may spell it otherwise.
    if (!name || e.file() != origin) throw;
    const std::string what = e.what();
    const std::string tag = "field '" + e.field() + "': ";
    const auto at = what.find(tag);
    r.fail(e.field(), at == std::string::npos ? what : what.substr(at + tag.size()));
  }
  o.gravity = q.gravity;
  naming_fields(q, [&] { o.validate(); });
  return q;
}

Json alignment_request_json(const AlignmentRequest& r) { return log_request_json(r); }

Json navigation_request_json(const NavigationRequest& q) {
  Json j = log_request_json(q);
  const LogNavigationOptions& o = q.options;
  const LogAidingOptions& a = o.aiding;
  j["init"] = o.init;
  j["output_interval_s"] = o.output_interval;
  if (!a.gnss.empty()) j["gnss"] = a.gnss;
  j["gnss_position_noise_m"] = a.gnss_position_noise;
  j["gnss_velocity_noise_mps"] = a.gnss_velocity_noise;
  if (!a.velocity_log.empty()) j["velocity_log"] = a.velocity_log;
  j["velocity_log_noise_mps"] = a.velocity_log_noise;
  j["velocity_log_states"] = a.velocity_log_states;
  j["sensor_matrices"] = a.sensor_matrices;
  j["damping"] = a.damping;
  j["damping_ratio"] = a.damping_options.damping_ratio;
  j["smooth"] = a.smooth;
  j["filter_interval_s"] = a.filter_interval;
  if (!q.noise_model.empty()) j["noise_model"] = q.noise_model;
  j["vertical"] = vertical_channel_name(o.vertical);
  if (!a.zero_velocity.empty()) {
    Json z = Json::array();
    for (const auto& [t0, t1] : a.zero_velocity) z.push_back({t0, t1});
    j["zero_velocity_s"] = z;
  }
  j["zero_velocity_noise_mps"] = a.zero_velocity_noise;
  return j;
}

AlignmentRun run_alignment(const AlignmentRequest& q, const ProgressFn& progress) {
  AlignmentRun out;
  const std::unique_ptr<io::ImuReader> log = q.open_record();
  out.alignment = naming_fields(q, [&] { return align_window(*log, q.site, q.window, q.gimbal, q.record, progress); });
  if (!q.truth.empty()) {
    // In simulation: the error against the truth's body attitude at the window end.
    io::TruthCsvReader tr(q.truth);
    io::TruthRecord row;
    bool found = false;
    const double dt = log->header().dt;
    while (tr.next(row))
      if (std::abs(row.t - out.alignment.t_end) <= 0.5 * dt) {
        found = true;
        break;
      }
    if (!found || !row.C_n_b)
      throw io::InputError(q.truth, 0, "", fmt::format("no body attitude at the window end, t = {} s", out.alignment.t_end));
    out.error = alignment_error(out.alignment.result, *row.C_n_b);
  }
  return out;
}

Json alignment_document(const AlignmentRequest& q, const AlignmentRun& run) {
  Json j = window_alignment_json(run.alignment, run.error);
  j["record"] = file_name(q);
  j["window_start_s"] = q.window.start;
  if (!q.notes.empty()) j["notes"] = q.notes;
  j["request"] = alignment_request_json(q);
  return j;
}

LogNavigationResult run_navigation(const NavigationRequest& q, const EpochSink& sink, const ProgressFn& progress) {
  const std::unique_ptr<io::ImuReader> log = q.open_record();
  std::unique_ptr<io::TruthCsvReader> truth;
  if (!q.truth.empty()) truth = std::make_unique<io::TruthCsvReader>(q.truth);
  return naming_fields(
      q, [&] { return navigate_log(*log, q.record, q.site, q.gimbal, truth.get(), q.options, sink, progress); });
}

Json navigation_document(const NavigationRequest& q, const LogNavigationResult& result) {
  Json j = log_navigation_json(result);
  j["record"] = file_name(q);
  if (!q.notes.empty()) j["notes"] = q.notes;
  j["request"] = navigation_request_json(q);
  return j;
}

}  // namespace rinskit::pipeline
