#include "rinskit/pipeline/inspection.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "rinskit/io/errors.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

using Json = nlohmann::ordered_json;

// The log with its time stamps taken as they are: gaps and backward steps are findings here,
// not errors (a tolerance of infinity accepts every stamp).
std::unique_ptr<io::ImuReader> open_unchecked(const std::string& path) {
  io::ImuReadOptions lenient;
  lenient.time_tolerance = std::numeric_limits<double>::infinity();
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".csv" && std::filesystem::exists(path)) return io::open_imu_csv(path, lenient);
  if (ext == ".bin" && std::filesystem::exists(path)) {
    io::BinReadOptions b;
    b.read = lenient;
    return io::open_imu_bin(path, b);
  }
  return io::open_imu_log(path);  // PSINS .imu: implicit time, nothing to relax
}

double deg(double rad) { return rad / units::deg; }
Json vec_deg(const Vec3& v) { return Json::array({deg(v.x()), deg(v.y()), deg(v.z())}); }

const char* fault_name(analysis::TimeFault::Kind k) {
  switch (k) {
    case analysis::TimeFault::Kind::kRepeated:
      return "repeated";
    case analysis::TimeFault::Kind::kBackward:
      return "backward";
    case analysis::TimeFault::Kind::kGap:
      break;
  }
  return "gap";
}

}  // namespace

LogInspection inspect_log(const std::string& path, const std::string& scheme,
                          const analysis::InspectionOptions& options) {
  std::optional<rotation::TurntableMotion> tm;
  if (!scheme.empty()) {
    try {
      tm.emplace(io::load_scheme(scheme));
    } catch (const rotation::SchemeError& e) {
      throw io::InputError(scheme, 0, "", e.what());
    }
  }
  std::unique_ptr<io::ImuReader> rd = open_unchecked(path);
  const io::ImuHeader& hd = rd->header();
  if (!(hd.dt > 0.0)) throw io::InputError(path, 0, "dt", "the log states no sampling interval");
  LogInspection out;
  out.record = path;
  out.format = hd.format;
  out.has_gimbal = hd.has_gimbal;
  analysis::RecordInspector ins(hd.dt, hd.format != "psins-imu", options);
  imu::ImuSample s;
  while (rd->next(s)) ins.push(s);
  out.result = ins.finish(tm ? &*tm : nullptr);
  return out;
}

Json inspection_json(const LogInspection& li) {
  const analysis::RecordInspection& r = li.result;
  Json j = document(io::documents::kInspection);
  j["record"] = std::filesystem::path(li.record).filename().string();
  j["format"] = li.format;
  j["sound"] = r.sound();
  j["samples"] = r.samples;
  j["dt_s"] = r.dt;
  j["rate_hz"] = 1.0 / r.dt;
  j["start_s"] = r.start;
  j["end_s"] = r.end;
  j["duration_s"] = r.duration();
  j["encoder_angles"] = li.has_gimbal;
  Json t;
  t["stamps"] = r.explicit_time ? "explicit" : "implicit (t = t0 + k*dt: gaps and order cannot be checked)";
  t["gaps"] = r.gaps;
  t["repeated"] = r.repeated;
  t["backward"] = r.backward;
  Json faults = Json::array();
  for (const analysis::TimeFault& f : r.time_faults) {
    Json x;
    x["kind"] = fault_name(f.kind);
    x["record"] = f.record;
    x["t_s"] = f.t;
    x["step_s"] = f.step;
    if (f.kind == analysis::TimeFault::Kind::kGap) x["missing_records"] = f.missing;
    faults.push_back(x);
  }
  t["faults"] = faults;
  j["time"] = t;
  j["peak_rate_deg_per_s"] = vec_deg(r.peak_rate);
  j["peak_specific_force_mps2"] = Json::array({r.peak_force.x(), r.peak_force.y(), r.peak_force.z()});
  Json sat = Json::array();
  for (const analysis::Saturation& s : r.saturation) {
    Json x;
    x["channel"] = analysis::channel_name(s.channel);
    x["first_record"] = s.first_record;
    x["records"] = s.length;
    x["t_s"] = s.t;
    if (s.channel < 3)
      x["value_deg_per_s"] = deg(s.value);
    else
      x["value_mps2"] = s.value;
    sat.push_back(x);
  }
  j["saturated_records"] = r.saturated_samples;
  j["saturation"] = sat;
  Json sp = Json::array();
  for (const analysis::Spike& s : r.spikes) {
    Json x;
    x["channel"] = analysis::channel_name(s.channel);
    x["record"] = s.record;
    x["t_s"] = s.t;
    if (s.channel < 3) {
      x["value_deg_per_s"] = deg(s.value);
      x["median_deg_per_s"] = deg(s.median);
    } else {
      x["value_mps2"] = s.value;
      x["median_mps2"] = s.median;
    }
    // Infinite when the block's MAD is zero (quantised or noise-free data): JSON has no inf.
    if (std::isfinite(s.sigmas))
      x["robust_sigmas"] = s.sigmas;
    else
      x["robust_sigmas"] = nullptr;
    sp.push_back(x);
  }
  j["spike_count"] = r.spike_count;
  j["spikes"] = sp;
  Json rests = Json::array();
  for (const imu::RestInterval& x : r.motion.rests) rests.push_back({{"start_s", x.start}, {"end_s", x.end}});
  j["rests"] = rests;
  Json turns = Json::array();
  for (const imu::Turn& x : r.motion.turns) {
    Json u;
    u["start_s"] = x.start;
    u["end_s"] = x.end;
    u["angle_deg"] = deg(x.angle());
    const Vec3 axis = x.angle() > 0.0 ? Vec3(x.rotation_p / x.angle()) : Vec3::Zero();
    u["axis_p"] = Json::array({axis.x(), axis.y(), axis.z()});
    u["rotation_p_deg"] = vec_deg(x.rotation_p);
    turns.push_back(u);
  }
  j["turns"] = turns;
  if (r.scheme_checked) {
    Json m;
    m["scheme"] = r.scheme;
    m["matched"] = r.matched;
    m["missing"] = r.missing;
    m["wrong"] = r.wrong;
    m["unexpected"] = r.unexpected;
    Json list = Json::array();
    for (const analysis::MoveCheck& c : r.moves) {
      Json x;
      x["status"] = analysis::status_name(c.status);
      if (c.step >= 0) {
        x["step"] = c.step + 1;  // 1-based, as `rinskit scheme show` numbers them
        x["period"] = c.period + 1;
        x["expected_rotation_p_deg"] = vec_deg(c.expected_p);
      }
      if (c.turn >= 0) {
        x["turn"] = c.turn + 1;
        x["found_rotation_p_deg"] = vec_deg(c.found_p);
      }
      if (c.step >= 0 && c.turn >= 0) {
        x["axis_error_deg"] = deg(c.axis_error);
        x["reversed"] = c.reversed;
        x["angle_error_deg"] = deg(c.angle_error);
        x["dwell_expected_s"] = c.dwell_expected;
        if (c.dwell_known) x["dwell_found_s"] = c.dwell_found;
      }
      if (!c.what.empty()) x["what"] = c.what;
      list.push_back(x);
    }
    m["moves"] = list;
    j["scheme"] = m;
  }
  return j;
}

}  // namespace rinskit::pipeline
