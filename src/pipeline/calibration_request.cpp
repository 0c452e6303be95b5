#include "rinskit/pipeline/calibration_request.hpp"

#include "rinskit/pipeline/log_navigation.hpp"

#include <fmt/format.h>

#include <chrono>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/gnss_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/request_reader.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::pipeline {
namespace {

// The keys, and which record they apply to.
enum class Applies { kBoth, kSimulation, kFile, kStudy };
struct Key {
  const char* name;
  Applies applies;
};
constexpr Key kKeys[] = {
    {"record", Applies::kFile},           {"scheme", Applies::kBoth},
    {"errors", Applies::kBoth},           {"timing", Applies::kSimulation},
    {"start_after_s", Applies::kSimulation}, {"duration_s", Applies::kSimulation},
    {"rate_hz", Applies::kSimulation},    {"noise", Applies::kSimulation},
    {"seed", Applies::kSimulation},       {"site", Applies::kBoth},
    {"gravity_m_s2", Applies::kBoth},     {"with", Applies::kBoth},
    {"reference", Applies::kBoth},        {"lever_reference", Applies::kBoth},
    {"max_passes", Applies::kBoth},       {"min_passes", Applies::kBoth},
    {"tolerance", Applies::kBoth},        {"align_start_s", Applies::kBoth},
    {"align_length_s", Applies::kBoth},   {"attitude", Applies::kSimulation},      {"rest_threshold_deg_h", Applies::kBoth},
    {"measure_rate_hz", Applies::kBoth},  {"measure_position", Applies::kBoth},
    {"measure_while_turning", Applies::kBoth}, {"velocity_noise_mps", Applies::kBoth},
    {"position_noise_m", Applies::kBoth}, {"noise_model", Applies::kBoth},
    {"propagation", Applies::kBoth},      {"samples_per_update", Applies::kBoth},
    {"curve_interval_s", Applies::kBoth}, {"runs", Applies::kSimulation},
    {"first_seed", Applies::kSimulation}, {"threads", Applies::kBoth}, {"seeds_per_covariance", Applies::kSimulation},
    {"gnss", Applies::kFile},             {"gnss_position_noise_m", Applies::kBoth},
    {"gnss_velocity_noise_mps", Applies::kBoth}, {"truth_file", Applies::kFile},
    {"trajectory", Applies::kSimulation},
    {"gyro_bias_random_walk_deg_h_per_sqrt_h", Applies::kBoth},
    {"accel_bias_random_walk_ug_per_sqrt_h", Applies::kBoth},
    {"gyro_matrix_random_walk_ppm_per_sqrt_h", Applies::kBoth},
    {"accel_matrix_random_walk_ppm_per_sqrt_h", Applies::kBoth},
    {"id", Applies::kStudy},              {"type", Applies::kStudy},
};

using Reader = RequestReader;

rotation::TimingOverride timing_from(const Reader& r) {
  rotation::TimingOverride t;
  if (!r.has("timing")) return t;
  const Json& tj = r.j.at("timing");
  if (!tj.is_object()) r.fail("timing", "expected an object");
  const Reader s{tj, r.origin, r.name};
  for (const auto& [k, v] : tj.items())
    if (k != "dwell_s" && k != "turn_rate_deg_s" && k != "turn_acceleration_deg_s2")
      r.fail("timing", fmt::format("unknown key '{}' (expected dwell_s, turn_rate_deg_s, turn_acceleration_deg_s2)", k));
  if (s.has("dwell_s")) t.dwell = s.number("dwell_s", 0.0);
  if (s.has("turn_rate_deg_s")) t.rate = s.number("turn_rate_deg_s", 0.0) * units::deg;
  if (s.has("turn_acceleration_deg_s2")) t.acceleration = s.number("turn_acceleration_deg_s2", 0.0) * units::deg;
  return t;
}

// The optional states a truth has (the terms that act in it).
filter::LayoutOptions optional_terms_of(const imu::ImuErrorModel& m) {
  const imu::ErrorMask a = m.active();
  filter::LayoutOptions o;
  o.nonlinearity = (a & imu::kAccelNonlinearity) != 0;
  o.lever_arms = (a & imu::kAccelLeverArm) != 0;
  o.time_offset = (a & imu::kAccelTimeOffset) != 0;
  return o;
}

// What the truth has that these states do not estimate: the estimates absorb it.
void note_unestimated(const imu::ImuErrorModel& truth, const filter::LayoutOptions& o, std::vector<std::string>* notes) {
  const imu::ErrorMask a = truth.active();
  std::vector<std::string> missing;
  if ((a & imu::kAccelNonlinearity) && !o.nonlinearity) missing.push_back("accel.nonlinearity (with nonlinearity)");
  if ((a & imu::kAccelLeverArm) && !o.lever_arms) missing.push_back("accel.lever_arm (with lever-arms)");
  if ((a & imu::kAccelTimeOffset) && !o.time_offset) missing.push_back("accel.time_offset (with time-offset)");
  if (a & imu::kGyroAsymmetry) missing.push_back("gyro.asymmetry (no state)");
  if (a & imu::kAccelAsymmetry) missing.push_back("accel.asymmetry (no state)");
  if (a & imu::kGyroQuantization) missing.push_back("gyro.quantization (no state)");
  if (a & imu::kAccelQuantization) missing.push_back("accel.quantization (no state)");
  if (missing.empty()) return;
  std::string list;
  for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
  notes->push_back(fmt::format(
      "the truth '{}' has terms the filter does not estimate: {}; the estimates absorb them, so their errors "
      "against the truth may exceed their 1 sigma",
      truth.name, list));
}

}  // namespace

const std::vector<std::string>& calibration_request_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> v;
    for (const Key& k : kKeys)
      if (k.applies != Applies::kStudy) v.emplace_back(k.name);
    return v;
  }();
  return keys;
}

void read_filter_options(const RequestReader& r, calib::CalibrationOptions* options) {
  calib::CalibrationOptions& o = *options;
  const std::string ref = r.string("reference", "gyro");
  if (ref == "gyro")
    o.states.reference = filter::ReferenceTriad::kGyro;
  else if (ref == "accel")
    o.states.reference = filter::ReferenceTriad::kAccel;
  else
    r.fail("reference", fmt::format("expected gyro or accel, got '{}'", ref));
  const std::string lever = r.string("lever_reference", "z");
  if (lever.size() != 1 || lever[0] < 'x' || lever[0] > 'z')
    r.fail("lever_reference", fmt::format("expected x, y or z (the accelerometer at the reference point), got '{}'", lever));
  o.states.lever_reference = lever[0] - 'x';

  o.max_passes = r.whole("max_passes", o.max_passes, 1, 20);
  o.min_passes = r.whole("min_passes", o.min_passes, 1, 20);
  if (o.min_passes > o.max_passes)
    r.fail("min_passes", fmt::format("expected at most {} (the most passes), got {}", o.max_passes, o.min_passes));
  o.tolerance = r.positive("tolerance", o.tolerance);
  o.static_begin = r.number("align_start_s", 0.0);
  if (o.static_begin < 0) r.fail("align_start_s", "must be >= 0 s");
  if (r.has("align_length_s")) {
    const double length = r.number("align_length_s", 0.0);
    if (!(length > 0)) r.fail("align_length_s", fmt::format("must be positive, got {} s", length));
    o.static_end = o.static_begin + length;
  }
  o.rest_threshold = r.positive("rest_threshold_deg_h", o.rest_threshold / units::deg_per_h) * units::deg_per_h;
  o.measurement_interval = 1.0 / r.positive("measure_rate_hz", 1.0 / o.measurement_interval);
  o.measure_position = r.boolean("measure_position", o.measure_position);
  o.measure_while_turning = r.boolean("measure_while_turning", o.measure_while_turning);
  o.velocity_noise = r.positive("velocity_noise_mps", o.velocity_noise);
  o.position_noise = r.positive("position_noise_m", o.position_noise);
  if (r.has("noise_model")) {
    // The filter's process noise: the random walks of an error model.
    o.noise = calib::filter_noise_of(io::load_error_model(r.string("noise_model", "")));
  }
  {
    // Random walks of the sensor states (continuous re-calibration; docs/aiding.md), over the
    // noise model's bias random walks.
    const double per_sqrt_h = 1.0 / 60.0;  // 1/√h in 1/√s
    const auto walk = [&](const char* key, double unit, double* out) {
      if (!r.has(key)) return;
      const double v = r.number(key, 0.0);
      if (!(v >= 0.0)) r.fail(key, fmt::format("must be >= 0, got {}", v));
      *out = v * unit * per_sqrt_h;
    };
    walk("gyro_bias_random_walk_deg_h_per_sqrt_h", units::deg_per_h, &o.noise.gyro_bias_rw);
    walk("accel_bias_random_walk_ug_per_sqrt_h", units::ug, &o.noise.accel_bias_rw);
    walk("gyro_matrix_random_walk_ppm_per_sqrt_h", units::ppm, &o.noise.gyro_matrix_rw);
    walk("accel_matrix_random_walk_ppm_per_sqrt_h", units::ppm, &o.noise.accel_matrix_rw);
  }
  const std::string prop = r.string("propagation", "fast");
  if (prop == "fast")
    o.propagation = calib::Propagation::kFast;
  else if (prop == "exact")
    o.propagation = calib::Propagation::kExact;
  else
    r.fail("propagation", fmt::format("expected fast or exact, got '{}'", prop));
  o.samples_per_update = r.whole("samples_per_update", o.samples_per_update, 1, 4);
  o.curve_interval = r.number("curve_interval_s", 0.0);
  if (!(o.curve_interval >= 0)) r.fail("curve_interval_s", "must be >= 0 s (0: no curves)");
}

CalibrationRequest calibration_request(const Json& j, const std::string& origin, const FieldName& name,
                                       const RequestObjects* objects) {
  const Reader r{j, origin, name};
  if (!j.is_object()) throw io::InputError(origin, 0, "", "expected an object (the calibration request)");
  const bool given_record = objects != nullptr && objects->open_record;
  const bool file = given_record || r.has("record");
  if (given_record && r.has("record")) r.fail("record", "a record object is given: the request names no file");
  const auto scheme_named = [&](const std::string& n) {
    return objects != nullptr && objects->scheme ? *objects->scheme : io::load_scheme(n);
  };
  const auto errors_named = [&](const std::string& n) {
    return objects != nullptr && objects->errors ? *objects->errors : io::load_error_model(n);
  };
  const bool has_errors = r.has("errors") || (objects != nullptr && objects->errors);
  for (const auto& [k, v] : j.items()) {
    const Key* key = nullptr;
    for (const Key& c : kKeys)
      if (k == c.name) key = &c;
    if (key == nullptr) r.fail(k, "unknown field of a calibration request (docs/calibration.md lists them)");
    if (v.is_null()) continue;
    if (file && key->applies == Applies::kSimulation)
      r.fail(k, "applies to a simulated record only, not to a recorded file");
    if (!file && key->applies == Applies::kFile && k != "record")
      r.fail(k, "applies to a recorded file only");
  }

  CalibrationRequest q;
  calib::CalibrationOptions& o = q.options;
  if (file) {
    if (given_record) {
      q.record = objects->record_name.empty() ? std::string("record") : objects->record_name;
      q.open_record = objects->open_record;
    } else {
      q.record = r.string("record", "");
      if (q.record.empty()) r.fail("record", "expected the path of a record");
      const std::string path = q.record;
      q.open_record = [path] { return io::open_imu_log(path); };
    }
    const std::unique_ptr<io::ImuReader> log = q.open_record();
    const io::ImuHeader& hd = log->header();
    if (r.has("site")) {
      o.site = site_from(r, hd.site.value_or(earth::Geodetic{}));
    } else if (hd.site) {
      o.site = *hd.site;
    } else {
      r.fail("site", fmt::format("{} states no site: give its latitude and longitude", q.record));
    }
    if (r.has("gravity_m_s2")) {
      o.gravity = r.positive("gravity_m_s2", 0.0);
      if (o.gravity < 9.7 || o.gravity > 9.9) r.fail("gravity_m_s2", fmt::format("expected 9.7 to 9.9 m/s^2, got {}", o.gravity));
    } else if (hd.gravity) {
      o.gravity = *hd.gravity;
      q.notes.push_back(fmt::format("gravity {:.7f} m/s^2, as the file states", o.gravity));
    }
    q.scheme = objects != nullptr && objects->scheme ? objects->scheme->name : r.string("scheme", hd.scheme);
    if (has_errors) q.truth = errors_named(r.string("errors", ""));
    // The file's name, not its path: a result must not depend on the folder it was made in.
    q.info = calib::RecordInfo{std::filesystem::path(q.record).filename().string(), hd.dt, hd.t0};
  } else {
    calib::SimulatedRecordSpec s;
    q.scheme = objects != nullptr && objects->scheme ? objects->scheme->name : r.string("scheme", "fan48");
    try {
      s.scheme = rotation::with_timing(scheme_named(q.scheme), timing_from(r));
      s.scheme.start_after = r.number("start_after_s", 300.0);
      rotation::validate(s.scheme);
      rotation::TurntableMotion check(s.scheme);
    } catch (const rotation::SchemeError& e) {
      r.fail(r.has("timing") ? "timing" : "scheme", fmt::format("scheme {}: {}", q.scheme, e.what()));
    }
    s.base.position = r.has("site") ? site_from(r, earth::Geodetic{34.0 * units::deg, 0.0, 0.0})
                                    : earth::Geodetic{34.0 * units::deg, 0.0, 0.0};
    double longest = std::numeric_limits<double>::infinity();  // the trajectory's length
    if (r.has("trajectory")) {
      // A moving base: where and how it starts is the trajectory's.
      for (const char* k : {"site", "attitude"})
        if (r.has(k)) r.fail(k, "a trajectory starts where and as its file says: give no site or attitude");
      q.trajectory = r.string("trajectory", "");
      if (q.trajectory.empty()) r.fail("trajectory", "expected a built-in trajectory's name or a trajectory file");
      try {
        s.trajectory = io::load_trajectory(q.trajectory);
      } catch (const io::InputError& e) {
        r.fail("trajectory", e.what());
      }
      try {
        imu::RinsScenario check(s.trajectory, s.scheme);
      } catch (const std::exception& e) {
        r.fail("trajectory", fmt::format("scheme {} on trajectory {}: {}", q.scheme, q.trajectory, e.what()));
      }
      const traj::VehicleState v0 = s.trajectory->at(0.0);
      s.base.position = v0.position;
      longest = s.trajectory->duration();
    }
    if (r.has("attitude")) {
      const Json& a = j.at("attitude");
      if (!a.is_object()) r.fail("attitude", "expected {pitch_deg, roll_deg, heading_deg}");
      for (const auto& [k, v] : a.items())
        if (k != "pitch_deg" && k != "roll_deg" && k != "heading_deg")
          r.fail("attitude", fmt::format("unknown key '{}' (expected pitch_deg, roll_deg, heading_deg)", k));
      const Reader att{a, origin, name};
      s.base.pitch = att.number("pitch_deg", 0.0) * units::deg;
      s.base.roll = att.number("roll_deg", 0.0) * units::deg;
      s.base.heading = att.number("heading_deg", 0.0) * units::deg;
      if (!(std::abs(s.base.pitch) < 90.0 * units::deg)) att.fail("pitch_deg", "must be within -90..90 deg");
    }
    s.errors = errors_named(r.string("errors", "fan2021-table7"));
    const double rate = r.positive("rate_hz", 100.0);
    if (rate > 100000) r.fail("rate_hz", "expected at most 100 kHz");
    s.simulator.dt = 1.0 / rate;
    s.simulator.noise = r.boolean("noise", true);
    const double seed = r.number("seed", 1.0);
    if (!(seed >= 0) || seed != std::floor(seed) || seed > 9.0e15) r.fail("seed", "expected a whole number >= 0");
    s.simulator.seed = static_cast<std::uint64_t>(seed);
    s.duration = r.number("duration_s", std::min(s.scheme.start_after + 3600.0, longest));
    if (s.duration > longest * (1.0 + 1e-12))
      r.fail("duration_s", fmt::format("{} s is longer than trajectory {} ({} s)", s.duration, q.trajectory, longest));
    if (!(s.duration > s.scheme.start_after))
      r.fail("duration_s", fmt::format("expected a record longer than its rest of {} s, got {} s", s.scheme.start_after,
                                       s.duration));
    if (s.duration / s.simulator.dt > 1e10) r.fail("duration_s", "more than 1e10 samples");
    o.site = s.base.position;
    if (r.has("gravity_m_s2")) {  // the filter's: the simulation's truth stays WGS-84
      o.gravity = r.positive("gravity_m_s2", 0.0);
      if (o.gravity < 9.7 || o.gravity > 9.9) r.fail("gravity_m_s2", fmt::format("expected 9.7 to 9.9 m/s^2, got {}", o.gravity));
      q.notes.push_back(fmt::format("the filter's gravity is {:.7f} m/s^2; the simulation's is WGS-84 normal gravity",
                                    o.gravity));
    }
    q.truth = s.errors;
    q.info = calib::simulated_record_info(s);
    q.simulation = s;
    const double first = r.number("first_seed", static_cast<double>(s.simulator.seed));
    if (!(first >= 0) || first != std::floor(first) || first > 9.0e15) r.fail("first_seed", "expected a whole number >= 0");
    q.first_seed = static_cast<std::uint64_t>(first);
    q.runs = r.whole("runs", 0, 0, 100000);
    if (s.trajectory && q.runs > 0)
      r.fail("runs", "a Monte Carlo of a calibration in service is not built: give one seed");
    q.seeds_per_covariance = r.whole("seeds_per_covariance", q.seeds_per_covariance, 1, 100000);
  }
  q.threads = r.whole("threads", 0, 0, 4096);

  // The states: as asked, or for a simulation what its truth has.
  if (r.has("with")) {
    try {
      io::parse_layout_options(r.string("with", ""), &o.states);
    } catch (const std::invalid_argument& e) {
      r.fail("with", e.what());
    }
  } else if (q.simulation) {
    o.states = optional_terms_of(*q.truth);
    const filter::LayoutOptions& t = o.states;
    if (t.nonlinearity || t.lever_arms || t.time_offset)
      q.notes.push_back(fmt::format("estimating {} as well: the truth '{}' has them (--with none, or with = \"\" in a "
                                    "request, estimates the 21 parameters of Table 7 only)",
                                    fmt::join(io::layout_option_names(t), ", "), q.truth->name));
  }
  read_filter_options(r, &o);
  if (q.truth) note_unestimated(*q.truth, o.states, &q.notes);
  if (r.has("gnss") || r.has("trajectory")) {
    // In service: the aided filter's 30 states (E_g lower triangular, K_a full, biases).
    q.in_service = true;
    q.gnss = r.string("gnss", "");
    if (file && q.gnss.empty()) r.fail("gnss", "expected the path of a GNSS fix file");
    q.gnss_position_noise = r.positive("gnss_position_noise_m", q.gnss_position_noise);
    q.gnss_velocity_noise = r.positive("gnss_velocity_noise_mps", q.gnss_velocity_noise);
    q.truth_file = r.string("truth_file", "");
    if (o.states.nonlinearity || o.states.lever_arms || o.states.time_offset)
      r.fail("with", "a calibration in service estimates the biases, scale factors and misalignments only");
    if (o.states.reference != filter::ReferenceTriad::kGyro)
      r.fail("reference", "a calibration in service takes the gyro triad as the IMU frame");
    if (o.curve_interval > 0) r.fail("curve_interval_s", "a calibration in service has no convergence curves yet");
    q.align_on_the_move = file ? q.truth_file.empty() : (r.has("align_start_s") || r.has("align_length_s"));
    if (q.align_on_the_move && !r.has("align_length_s")) o.static_end = o.static_begin + 600.0;
    if (file)
      q.notes.emplace_back("in service: the aided filter with the GNSS fixes of " + q.gnss +
                           " (one forward pass; docs/aiding.md)");
    else
      q.notes.emplace_back(fmt::format(
          "in service: trajectory {} simulated with GNSS fixes at 1 Hz (1 sigma {} m, {} m/s, seed {}), calibrated "
          "by the aided filter in one forward pass from {} (docs/aiding.md)",
          q.trajectory, q.gnss_position_noise, q.gnss_velocity_noise, traj::gnss_seed(q.simulation->simulator.seed),
          q.align_on_the_move ? "an alignment on the move" : "the simulation's truth at t = 0"));
  } else {
    for (const char* k : {"gnss_position_noise_m", "gnss_velocity_noise_mps", "truth_file"})
      if (r.has(k)) r.fail(k, "applies to a calibration in service (with GNSS fixes or a trajectory) only");
  }

  // The JSON form: the keys given, as given (a value converted to SI and back could move by an
  // ulp), and the defaults the request chose written out, so that the form read again is this
  // request and writes the same form.
  Json& f = q.form;
  f = Json::object();
  for (const auto& [k, v] : j.items())
    if (!v.is_null() && k != "id" && k != "type") f[k] = v;
  const auto fill = [&](const char* k, Json v) {
    if (!f.contains(k)) f[k] = std::move(v);
  };
  if (file) {
    if (given_record) f["record"] = q.record;  // the object's name: an object is not JSON
    if (!q.scheme.empty()) fill("scheme", q.scheme);
  } else {
    const calib::SimulatedRecordSpec& s = *q.simulation;
    fill("scheme", q.scheme);
    fill("errors", s.errors.name);
    fill("start_after_s", s.scheme.start_after);
    fill("duration_s", s.duration);
    fill("rate_hz", 1.0 / s.simulator.dt);
    fill("noise", s.simulator.noise);
    fill("seed", s.simulator.seed);
  }
  if (objects != nullptr && objects->scheme) f["scheme"] = objects->scheme->name;
  if (objects != nullptr && objects->errors) f["errors"] = objects->errors->name;
  if (!f.contains("with")) {
    std::string with;
    for (const std::string& n : io::layout_option_names(o.states)) with += (with.empty() ? "" : ",") + n;
    f["with"] = with;
  }
  fill("reference", r.string("reference", "gyro"));
  fill("lever_reference", r.string("lever_reference", "z"));
  fill("max_passes", o.max_passes);
  fill("min_passes", o.min_passes);
  fill("tolerance", o.tolerance);
  // In service the window's presence chooses an alignment on the move: not written unless given.
  if (!q.in_service) fill("align_start_s", o.static_begin);
  fill("rest_threshold_deg_h", o.rest_threshold / units::deg_per_h);
  fill("measure_rate_hz", 1.0 / o.measurement_interval);
  fill("measure_position", o.measure_position);
  fill("measure_while_turning", o.measure_while_turning);
  fill("velocity_noise_mps", o.velocity_noise);
  fill("position_noise_m", o.position_noise);
  fill("propagation", r.string("propagation", "fast"));
  fill("samples_per_update", o.samples_per_update);
  fill("curve_interval_s", o.curve_interval);
  if (q.runs > 0) fill("seeds_per_covariance", q.seeds_per_covariance);
  if (q.in_service) {
    fill("gnss_position_noise_m", q.gnss_position_noise);
    fill("gnss_velocity_noise_mps", q.gnss_velocity_noise);
  }
  return q;
}

Json calibration_request_json(const CalibrationRequest& q) { return q.form; }

calib::RecordOpener record_opener(const CalibrationRequest& q) {
  if (q.simulation) return calib::simulated_record(*q.simulation);
  const auto open = q.open_record;
  return [open] { return std::unique_ptr<imu::SampleSource>(open()); };
}

namespace {
// A simulated record as a log: the simulator's samples (with their encoder angles) and a header
// with the truth's start (site, body attitude, velocity), as `simulate --out` would write it.
class SimulatedReader final : public io::ImuReader {
 public:
  SimulatedReader(const calib::SimulatedRecordSpec& s, const std::string& scheme)
      : source_(calib::simulated_record(s)()), n_(std::llround(s.duration / s.simulator.dt)) {
    header_.format = "simulation";
    header_.dt = s.simulator.dt;
    header_.t0 = s.simulator.t0;
    const imu::RinsScenario sc = s.trajectory ? imu::RinsScenario(s.trajectory, s.scheme) : imu::RinsScenario(s.base, s.scheme);
    const imu::TruthState t0 = sc.at(s.simulator.t0);
    header_.site = t0.position;
    header_.att0 = m2a(t0.C_n_b);
    header_.vel0_n = t0.v_n;
    header_.scheme = scheme;
    header_.has_gimbal = true;
  }
  const io::ImuHeader& header() const override { return header_; }
  bool next(imu::ImuSample& out) override { return source_->next(out); }
  std::optional<std::int64_t> records() const override { return n_; }

 private:
  std::unique_ptr<imu::SampleSource> source_;
  std::int64_t n_;
  io::ImuHeader header_;
};

std::unique_ptr<io::ImuReader> simulated_reader(const calib::SimulatedRecordSpec& s, const std::string& scheme) {
  return std::make_unique<SimulatedReader>(s, scheme);
}

// A calibration in service: the record navigated aided by its fixes with the sensor states on,
// the estimates and 1σ at its end taken as the calibration.
calib::CalibrationResult calibrate_in_service(const CalibrationRequest& q, const std::function<bool()>& keep_going,
                                             const std::function<void(double)>& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  if (!q.simulation) {
    // A voyage must see its fixes: an outage of more than an hour leaves the sensor states to
    // the IMU alone. Said before any work, with where.
    io::GnssReader g(q.gnss);
    traj::GnssFix f;
    double last = std::numeric_limits<double>::quiet_NaN();
    while (g.next(&f)) {
      if (f.t - last > 3600.0)
        throw io::InputError(q.gnss, 0, "", fmt::format("no GNSS fix for {:.0f} s from t = {:.0f} s: a calibration "
                                                        "in service bridges outages of an hour at most",
                                                        f.t - last, last));
      last = f.t;
    }
  }
  const calib::CalibrationOptions& co = q.options;
  std::unique_ptr<io::ImuReader> log = q.simulation ? simulated_reader(*q.simulation, q.scheme) : q.open_record();
  const io::ImuHeader hd = log->header();
  const earth::Geodetic site = *co.site;
  const GimbalAttitude gimbal =
      q.simulation ? GimbalAttitude(q.simulation->scheme) : GimbalAttitude::of_log(hd, q.scheme);
  LogNavigationOptions o;
  o.init = q.align_on_the_move ? "gnss" : "truth";
  o.align.start = co.static_begin;
  o.align.length = co.static_end > co.static_begin ? co.static_end - co.static_begin : 600.0;
  o.align.samples_per_update = co.samples_per_update;
  o.vertical = nav::VerticalChannel::kFree;
  if (co.gravity > 0.0) o.gravity = co.gravity;
  LogAidingOptions& a = o.aiding;
  a.gnss = q.gnss;
  if (q.simulation) {
    // The simulation's fixes, as `simulate --gnss` draws them from the same seed.
    traj::GnssOptions g;
    g.position_noise = q.gnss_position_noise;
    g.velocity_noise = q.gnss_velocity_noise;
    g.seed = traj::gnss_seed(q.simulation->simulator.seed);
    a.gnss_fixes = traj::simulate_fixes(q.simulation->trajectory, g, hd.t0 + q.simulation->duration);
  }
  a.gnss_position_noise = q.gnss_position_noise;
  a.gnss_velocity_noise = q.gnss_velocity_noise;
  a.sensor_matrices = true;
  a.noise = co.noise;
  // The calibration's priors (bounds on an uncalibrated IMU, as on the bench).
  a.initial.gyro_bias = co.prior.gyro_bias;
  a.initial.accel_bias = co.prior.accel_bias;
  a.initial.gyro_matrix = std::max(co.prior.scale_factor, co.prior.misalignment);
  a.initial.accel_matrix = std::max(co.prior.scale_factor, co.prior.misalignment);
  std::unique_ptr<io::TruthCsvReader> truth;
  if (!q.truth_file.empty()) truth = std::make_unique<io::TruthCsvReader>(q.truth_file);
  ProgressFn pf;
  if (keep_going || progress)
    pf = [&](std::int64_t, std::int64_t) {
      if (keep_going && !keep_going()) return false;
      return true;
    };
  const LogNavigationResult nr = navigate_log(*log, q.simulation ? q.info.name : q.record, site, gimbal, truth.get(), o, {}, pf);
  if (progress) progress(1.0);
  calib::CalibrationResult r;
  r.layout = filter::StateLayout(co.states);
  const filter::StateLayout& L = r.layout;
  const LogAidingSummary& sm = *nr.aiding;
  if (static_cast<int>(sm.state_estimate.size()) != L.size())
    throw calib::CalibrationError("the in-service filter's states differ from the calibration's layout");
  r.estimate = filter::LayoutVec::Zero(L.size());
  r.sigma = filter::LayoutVec::Zero(L.size());
  r.covariance = filter::LayoutMat::Zero(L.size(), L.size());
  for (int i = 0; i < L.size(); ++i) {
    r.estimate(i) = sm.state_estimate[static_cast<size_t>(i)];
    r.sigma(i) = sm.state_sigma[static_cast<size_t>(i)];
    for (int k = 0; k < L.size(); ++k)
      r.covariance(i, k) = sm.state_covariance[static_cast<size_t>(i * L.size() + k)];
  }
  r.calibration = aid::error_model_of(sm.sensors);
  r.final_state = nr.final_state;
  r.converged = true;  // one forward pass: nothing to iterate
  r.static_begin = r.static_end = 0.0;
  r.duration = nr.duration;
  r.samples = static_cast<std::int64_t>(std::llround(nr.duration / q.info.dt));
  r.record = q.info;
  r.options = co;
  r.options.progress = nullptr;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return r;
}
}  // namespace

calib::CalibrationResult run_calibration(const CalibrationRequest& q, const std::function<bool()>& keep_going,
                                         const std::function<void(double)>& progress) {
  if (q.in_service) return calibrate_in_service(q, keep_going, progress);
  calib::CalibrationOptions o = q.options;
  if (keep_going || progress)
    o.progress = [keep_going, progress](double x) {
      if (keep_going && !keep_going()) throw Cancelled();
      if (progress) progress(x);
    };
  calib::CalibrationResult r = calib::calibrate(record_opener(q), q.info, o);
  r.options.progress = nullptr;  // the result outlives the callbacks
  return r;
}

std::vector<std::string> unobserved_states(const CalibrationRequest& q, const calib::CalibrationResult& r) {
  std::vector<std::string> out;
  if (!q.in_service) return out;
  const filter::StateLayout& L = r.layout;
  const calib::CalibrationOptions& co = q.options;
  // The priors calibrate_in_service starts from.
  const double matrix = std::max(co.prior.scale_factor, co.prior.misalignment);
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const std::string& n = L.name(i);
    const double prior = n.rfind("eps", 0) == 0 ? co.prior.gyro_bias : n.rfind("nabla", 0) == 0 ? co.prior.accel_bias : matrix;
    if (r.sigma(i) > 0.5 * prior) out.push_back(n);
  }
  return out;
}

Json calibration_document(const CalibrationRequest& q, const calib::CalibrationResult& r) {
  Json j = calibration_json(r, q.scheme, q.truth ? &*q.truth : nullptr);
  std::vector<std::string> notes = q.notes;
  if (q.in_service) {
    const std::vector<std::string> un = unobserved_states(q, r);
    j["unobserved"] = un;
    if (!un.empty())
      notes.push_back(fmt::format("the voyage did not observe {} (1 sigma above half the prior's): their estimates "
                                  "stay near the prior's zero; `rinskit observability SCHEME --trajectory` says which "
                                  "states a voyage sees",
                                  fmt::join(un, ", ")));
  }
  j["notes"] = notes;
  return j;
}

calib::MonteCarloResult run_calibration_monte_carlo(const CalibrationRequest& q,
                                                    const std::function<void(int, int)>& progress,
                                                    const std::function<bool()>& keep_going) {
  if (!q.simulation) throw io::InputError(q.record, 0, "runs", "a Monte Carlo needs a simulated record");
  if (q.runs < 2) throw io::InputError("calibration request", 0, "runs", "expected at least 2 runs");
  calib::MonteCarloOptions mc;
  mc.runs = q.runs;
  mc.first_seed = q.first_seed;
  mc.threads = q.threads;
  mc.seeds_per_covariance = q.seeds_per_covariance;
  mc.progress = progress;
  calib::CalibrationOptions o = q.options;
  if (keep_going)
    o.progress = [keep_going](double) {
      if (!keep_going()) throw Cancelled();
    };
  return calib::calibration_monte_carlo(*q.simulation, o, mc);
}

}  // namespace rinskit::pipeline
