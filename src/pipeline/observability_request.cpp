#include "rinskit/pipeline/observability_request.hpp"

#include <fmt/format.h>

#include <cmath>

#include "rinskit/pipeline/request_reader.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::pipeline {
namespace {


constexpr std::initializer_list<const char*> kKeys = {
    "scheme",           "timing",           "site",                "sequences",          "measure",
    "rank_tolerance",   "som_rotation_step_s", "covariance",       "update_interval_s",  "velocity_noise_mps",
    "position_noise_m", "gyro_arw_rad_sqrt_s", "accel_vrw_m_s_sqrt_s", "cov_rotation_step_s", "settle_band",
    "sigma0_si",        "series",           "trajectory",          "heading_isolation",  "duration_s",
    "rate_hz",          "gnss_rate_hz",     "gnss_position_noise_m", "gnss_velocity_noise_mps"};

// The keys of the static base's analysis, and of the voyage's.
constexpr std::initializer_list<const char*> kStaticKeys = {
    "site",   "sequences", "measure",    "rank_tolerance",      "som_rotation_step_s", "covariance", "update_interval_s",
    "velocity_noise_mps", "position_noise_m", "cov_rotation_step_s", "settle_band", "sigma0_si", "series"};
constexpr std::initializer_list<const char*> kVoyageKeys = {
    "heading_isolation", "duration_s", "rate_hz", "gnss_rate_hz", "gnss_position_noise_m", "gnss_velocity_noise_mps"};

filter::Measurement measure_of(const RequestReader& r) {
  const std::string m = r.string("measure", "both");
  if (m == "velocity") return filter::Measurement::kVelocity;
  if (m == "position") return filter::Measurement::kPosition;
  if (m == "both") return filter::Measurement::kBoth;
  r.fail("measure", fmt::format("expected velocity, position or both, got '{}'", m));
}

}  // namespace

ObservabilityStateUnit observability_state_unit(int i, double lat) {
  if (i < filter::kVel) return {io::Dimension::kAngle, "arcsec", units::arcsec};
  if (i < filter::kPos) return {io::Dimension::kVelocity, "m/s", 1.0};
  if (i == filter::kLat) return {io::Dimension::kLength, "m", 1.0 / earth::meridian_radius(lat)};
  if (i == filter::kLon) return {io::Dimension::kLength, "m", 1.0 / (earth::prime_vertical_radius(lat) * std::cos(lat))};
  if (i == filter::kHeight) return {io::Dimension::kLength, "m", 1.0};
  if (i < filter::kAccelBias) return {io::Dimension::kAngularRate, "deg/h", units::deg_per_h};
  if (i < filter::kGyroMatrix) return {io::Dimension::kAcceleration, "ug", units::ug};
  const std::string_view n = filter::kStateNames[static_cast<size_t>(i)];
  if (n.substr(0, 2) == "dS") return {io::Dimension::kRatio, "ppm", units::ppm};
  return {io::Dimension::kAngle, "arcsec", units::arcsec};  // a misalignment ratio, shown as an angle
}

ObservabilityRequest observability_request(const Json& j, const std::string& origin, const FieldName& name,
                                           const RequestObjects* objects) {
  if (!j.is_object()) throw io::InputError(origin, 0, "", "expected an object (the observability request)");
  const RequestReader r{j, origin, name, ""};
  r.only(kKeys, "an observability request (docs/observability.md lists them)");
  ObservabilityRequest q;
  ObservabilitySettings& c = q.settings;

  // The scheme, its timing replaced.
  const bool given = objects != nullptr && objects->scheme;
  if (!given && !r.has("scheme")) r.fail("scheme", "missing: a built-in scheme's name or a scheme file");
  q.scheme_name = given ? objects->scheme->name : r.string("scheme", "");  // an object stands for the key
  if (r.has("timing")) {
    const RequestReader t = r.object("timing", {"dwell_s", "turn_rate_deg_s", "turn_acceleration_deg_s2", "start_after_s"});
    if (t.has("dwell_s")) q.timing.dwell = t.number("dwell_s", 0.0);
    if (t.has("turn_rate_deg_s")) q.timing.rate = t.number("turn_rate_deg_s", 0.0) * units::deg;
    if (t.has("turn_acceleration_deg_s2")) q.timing.acceleration = t.number("turn_acceleration_deg_s2", 0.0) * units::deg;
    if (t.has("start_after_s")) q.timing.start_after = t.number("start_after_s", 0.0);
  }
  rotation::Scheme named;
  if (!given) {
    try {
      named = io::load_scheme(q.scheme_name);
    } catch (const io::InputError& e) {  // the file's own message, under the request's field
      r.fail("scheme", e.what());
    }
  }
  try {
    q.scheme = rotation::with_timing(given ? *objects->scheme : named, q.timing);
    rotation::validate(q.scheme);
    rotation::TurntableMotion check(q.scheme);
  } catch (const rotation::SchemeError& e) {
    r.fail(r.has("timing") ? "timing" : "scheme", fmt::format("scheme {}: {}", q.scheme_name, e.what()));
  }

  if (r.has("trajectory")) {
    // On a moving base: the voyage's keys; the static base's are errors naming the key (a
    // site's, the first of its own).
    for (const char* k : kStaticKeys) {
      if (!r.has(k)) continue;
      const std::string key = std::string(k) == "site" && j.at(k).is_object() && !j.at(k).empty()
                                  ? "site." + j.at(k).begin().key()
                                  : std::string(k);
      r.fail(key, "applies to the static-base analysis, not with a trajectory");
    }
    VoyageObservabilityOptions& o = q.voyage.emplace();
    o.trajectory = r.string("trajectory", "");
    if (o.trajectory.empty()) r.fail("trajectory", "expected a built-in trajectory's name or a trajectory file");
    o.scheme = q.scheme;
    // Each message names the key (a caller's name for it may differ).
    const auto positive = [&r](const char* key, double fallback) {
      const double v = r.number(key, fallback);
      if (!(v > 0)) r.fail(key, fmt::format("{} must be positive, got {}", key, v));
      return v;
    };
    o.heading_isolation = r.boolean("heading_isolation", o.heading_isolation);
    o.duration = positive("duration_s", o.duration);
    o.rate = positive("rate_hz", o.rate);
    o.gnss_rate = positive("gnss_rate_hz", o.gnss_rate);
    if (o.gnss_rate > o.rate / 2.0)
      r.fail("gnss_rate_hz", fmt::format("expected at most half {} ({} Hz), got {} Hz", r.field("rate_hz"), o.rate / 2.0,
                                         o.gnss_rate));
    o.gnss_position_noise = positive("gnss_position_noise_m", o.gnss_position_noise);
    o.gnss_velocity_noise = positive("gnss_velocity_noise_mps", o.gnss_velocity_noise);
    o.noise.gyro_arw = r.at_least_zero("gyro_arw_rad_sqrt_s", o.noise.gyro_arw);
    o.noise.accel_vrw = r.at_least_zero("accel_vrw_m_s_sqrt_s", o.noise.accel_vrw);
    std::shared_ptr<const traj::Trajectory> tr;
    try {
      tr = io::load_trajectory(o.trajectory);
    } catch (const io::InputError& e) {
      r.fail("trajectory", e.what());
    }
    if (o.duration > tr->duration() + 1e-6)
      r.fail("duration_s", fmt::format("{} s is longer than the trajectory {} ({} s)", o.duration, o.trajectory,
                                       tr->duration()));
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      r.fail("trajectory", e.what());
    }
    return q;
  }
  for (const char* k : kVoyageKeys)
    if (r.has(k)) r.fail(k, "applies with a trajectory only (the analysis on a moving base)");

  // The site.
  if (r.has("site")) {
    const RequestReader s = r.object("site", {"latitude_deg", "height_m", "gravity_m_s2", "start"});
    c.site.latitude = s.number("latitude_deg", c.site.latitude / units::deg) * units::deg;
    if (!(std::abs(c.site.latitude) <= 90.0 * units::deg))
      s.fail("latitude_deg", fmt::format("expected a latitude in [-90, 90] deg, got {}", c.site.latitude / units::deg));
    c.site.height = s.number("height_m", c.site.height);
    if (!(std::abs(c.site.height) <= 1e5)) s.fail("height_m", fmt::format("must be within ±100 km, got {} m", c.site.height));
    if (s.has("gravity_m_s2")) c.site.gravity = s.positive("gravity_m_s2", 0.0);
    q.start = s.string("start", "");
    if (s.has("start")) {
      Mat3 C;
      if (!rotation::attitude_from_axes(q.start, &C))
        s.fail("start", fmt::format("expected the directions of IMU x, y, z as a right-handed set of E, N, U, W, S, D, "
                                    "for example N,E,D; got '{}'",
                                    q.start));
      c.site.C_n_p0 = C;
    }
  }
  c.site.sequences = static_cast<int>(r.whole("sequences", 0, 0, 1000000));

  // The stripped observability matrix.
  c.som.measure = c.cov.measure = measure_of(r);
  c.som.rank_rel_tol = r.number("rank_tolerance", c.som.rank_rel_tol);
  if (!(c.som.rank_rel_tol > 0.0 && c.som.rank_rel_tol < 1.0))
    r.fail("rank_tolerance", fmt::format("expected a ratio in (0, 1), got {}", c.som.rank_rel_tol));
  c.som.rotation_step = r.at_least_zero("som_rotation_step_s", c.som.rotation_step);

  // The covariance analysis.
  c.covariance = r.boolean("covariance", true);
  c.cov.update_interval = r.positive("update_interval_s", c.cov.update_interval);
  c.cov.sigma_velocity = r.positive("velocity_noise_mps", c.cov.sigma_velocity);
  c.cov.sigma_position = r.positive("position_noise_m", c.cov.sigma_position);
  c.cov.noise.gyro_arw = r.at_least_zero("gyro_arw_rad_sqrt_s", c.cov.noise.gyro_arw);
  c.cov.noise.accel_vrw = r.at_least_zero("accel_vrw_m_s_sqrt_s", c.cov.noise.accel_vrw);
  c.cov.rotation_step = r.at_least_zero("cov_rotation_step_s", c.cov.rotation_step);
  c.cov.settle_band = r.number("settle_band", c.cov.settle_band);
  if (!(c.cov.settle_band > 0.0 && c.cov.settle_band < 1.0))
    r.fail("settle_band", fmt::format("expected a ratio in (0, 1), got {}", c.cov.settle_band));
  filter::StateVec s0 = analysis::default_initial_sigma(c.site.latitude);
  if (r.has("sigma0_si")) {
    const Json& o = j.at("sigma0_si");
    if (!o.is_object()) r.fail("sigma0_si", "expected an object {STATE: initial sigma in SI}, e.g. {\"eps_x\": 4.8e-7}");
    const RequestReader s{o, origin, name, "sigma0_si."};
    for (const auto& [k, v] : o.items()) {
      const int i = filter::state_index(k);
      if (i < 0) s.fail(k, "unknown state (expected a state name such as eps_x or dSgx)");
      const double x = s.positive(k.c_str(), 0.0);
      // Position errors are given as lengths and held in radians for dL, dlambda.
      const ObservabilityStateUnit u = observability_state_unit(i, c.site.latitude);
      s0(i) = (i == filter::kLat || i == filter::kLon) ? x * u.factor : x;
      q.sigma0.emplace_back(k, x);
    }
  }
  c.cov.sigma0 = s0;
  q.series = r.boolean("series", false);
  return q;
}

Json observability_request_json(const ObservabilityRequest& q) {
  const ObservabilitySettings& c = q.settings;
  Json timing = Json::object();
  if (q.timing.dwell) timing["dwell_s"] = *q.timing.dwell;
  if (q.timing.rate) timing["turn_rate_deg_s"] = *q.timing.rate / units::deg;
  if (q.timing.acceleration) timing["turn_acceleration_deg_s2"] = *q.timing.acceleration / units::deg;
  if (q.timing.start_after) timing["start_after_s"] = *q.timing.start_after;
  if (q.voyage) {
    const VoyageObservabilityOptions& o = *q.voyage;
    return {{"scheme", q.scheme_name},
            {"timing", timing},
            {"trajectory", o.trajectory},
            {"heading_isolation", o.heading_isolation},
            {"duration_s", o.duration},
            {"rate_hz", o.rate},
            {"gnss_rate_hz", o.gnss_rate},
            {"gnss_position_noise_m", o.gnss_position_noise},
            {"gnss_velocity_noise_mps", o.gnss_velocity_noise},
            {"gyro_arw_rad_sqrt_s", o.noise.gyro_arw},
            {"accel_vrw_m_s_sqrt_s", o.noise.accel_vrw}};
  }
  Json site = {{"latitude_deg", c.site.latitude / units::deg}, {"height_m", c.site.height}};
  if (c.site.gravity) site["gravity_m_s2"] = *c.site.gravity;
  if (!q.start.empty()) site["start"] = q.start;
  Json sigma0 = Json::object();
  for (const auto& [k, v] : q.sigma0) sigma0[k] = v;
  return {{"scheme", q.scheme_name},
          {"timing", timing},
          {"site", site},
          {"sequences", c.site.sequences},
          {"measure", measure_name(c.som.measure)},
          {"rank_tolerance", c.som.rank_rel_tol},
          {"som_rotation_step_s", c.som.rotation_step},
          {"covariance", c.covariance},
          {"update_interval_s", c.cov.update_interval},
          {"velocity_noise_mps", c.cov.sigma_velocity},
          {"position_noise_m", c.cov.sigma_position},
          {"gyro_arw_rad_sqrt_s", c.cov.noise.gyro_arw},
          {"accel_vrw_m_s_sqrt_s", c.cov.noise.accel_vrw},
          {"cov_rotation_step_s", c.cov.rotation_step},
          {"settle_band", c.cov.settle_band},
          {"sigma0_si", sigma0},
          {"series", q.series}};
}

ObservabilityReport run_observability(const ObservabilityRequest& q, const std::function<bool()>& keep_going) {
  if (q.voyage)
    throw io::InputError(q.scheme_name, 0, "trajectory", "a voyage's analysis: observe_voyage, or observability_document");
  ObservabilitySettings c = q.settings;
  c.cov.keep_going = keep_going;
  return observe_scheme(q.scheme, c, q.scheme_name);
}

Json observability_document(const ObservabilityRequest& q, const std::function<bool()>& keep_going) {
  if (q.voyage) {
    ProgressFn progress;
    if (keep_going) progress = [keep_going](std::int64_t, std::int64_t) { return keep_going(); };
    return voyage_observability_json(*q.voyage, observe_voyage(*q.voyage, progress));
  }
  return observability_json(q.settings, run_observability(q, keep_going), q.series);
}

}  // namespace rinskit::pipeline
