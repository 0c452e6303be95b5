#include "rinskit/pipeline/json.hpp"

#include "rinskit/io/calibration_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "rinskit/analysis/modulation_symbolic.hpp"
#include "rinskit/filter/state_layout.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/version.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::pipeline {
namespace {

double deg(double rad) { return rad / units::deg; }

constexpr const char* kAxes = "xyz";

// ---- modulation helpers ----
std::string axis_name(const Vec3& v, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(v(j)) - 1.0) < 1e-9) return fmt::format("{}{}", v(j) > 0 ? '+' : '-', names[j]);
  return fmt::format("({:.4f},{:.4f},{:.4f})", v(0), v(1), v(2));
}

/// Table 2's form: unsigned axis letter with a signed angle, e.g. "-90 N", "+90 X".
std::string table2_text(const Vec3& axis, double angle, const char* names) {
  const std::string a = axis_name(axis, names);
  if (a[0] == '+' || a[0] == '-') {
    const double sgn = a[0] == '-' ? -1.0 : 1.0;
    return fmt::format("{:+.0f} {}", sgn * angle / units::deg, a.substr(1));
  }
  return fmt::format("{:+.4g} {}", angle / units::deg, a);
}

Json json_mat(const Mat3x9& M) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r) {
    Json row = Json::array();
    for (int c = 0; c < 9; ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}
Json json_mat(const Mat3& M) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r) a.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return a;
}
Json json_vec(const Vec9& v) {
  Json a = Json::array();
  for (int c = 0; c < 9; ++c) a.push_back(v(c));
  return a;
}
Json json_symbolic(const Mat3x9& M) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r) a.push_back(analysis::symbolic_combination(M.row(r).transpose()));
  return a;
}

Json by_state(const filter::StateVec& v) {
  Json j = Json::object();
  for (int i = 0; i < filter::kNumStates; ++i) j[std::string(filter::kStateNames[static_cast<size_t>(i)])] = v(i);
  return j;
}

// ---- reading JSON with messages that name the key ----
class Reader {
 public:
  Reader(const Json& j, std::string origin, std::string prefix = "")
      : j_(j), origin_(std::move(origin)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) throw io::InputError(origin_, 0, prefix_.empty() ? "" : prefix_, "expected a JSON object");
  }
  bool has(const char* k) const { return j_.contains(k) && !j_.at(k).is_null(); }
  [[noreturn]] void fail(const char* k, const std::string& what) const {
    throw io::InputError(origin_, 0, prefix_ + k, what);
  }
  double number(const char* k, double fallback) const {
    if (!has(k)) return fallback;
    const Json& v = j_.at(k);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(k, "expected a finite number");
    return v.get<double>();
  }
  std::optional<double> opt_number(const char* k) const {
    if (!has(k)) return std::nullopt;
    return number(k, 0.0);
  }
  std::string string(const char* k, const std::string& fallback) const {
    if (!has(k)) return fallback;
    if (!j_.at(k).is_string()) fail(k, "expected a string");
    return j_.at(k).get<std::string>();
  }
  bool boolean(const char* k, bool fallback) const {
    if (!has(k)) return fallback;
    if (!j_.at(k).is_boolean()) fail(k, "expected true or false");
    return j_.at(k).get<bool>();
  }
  std::uint64_t uint(const char* k, std::uint64_t fallback) const {
    if (!has(k)) return fallback;
    const Json& v = j_.at(k);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
      fail(k, "expected a whole number >= 0");
    return v.get<std::uint64_t>();
  }
  /// Refuse a key not in `keys`.
  void only(std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : j_.items()) {
      bool known = false;
      for (const char* c : keys) known = known || k == c;
      if (!known) throw io::InputError(origin_, 0, prefix_ + k, "unknown field of a run configuration (docs/simulation.md)");
    }
  }
  Reader child(const char* k) const {
    if (!has(k)) return Reader(empty(), origin_, prefix_ + k + ".");
    return Reader(j_.at(k), origin_, prefix_ + k + ".");
  }
  const Json& raw(const char* k) const { return j_.at(k); }

 private:
  static const Json& empty() {
    static const Json e = Json::object();
    return e;
  }
  const Json& j_;
  std::string origin_, prefix_;
};

Json sway_json(const imu::Sway& s) {
  return {{"amplitude_deg", deg(s.amplitude)}, {"period_s", s.period}, {"phase_deg", deg(s.phase)}};
}
imu::Sway sway_from(const Reader& r) {
  imu::Sway s;
  s.amplitude = r.number("amplitude_deg", 0.0) * units::deg;
  s.period = r.number("period_s", 0.0);
  s.phase = r.number("phase_deg", 0.0) * units::deg;
  return s;
}

}  // namespace

Json enu_json(const Vec3& v, double unit) { return {{"E", v.x() / unit}, {"N", v.y() / unit}, {"U", v.z() / unit}}; }

Json error_statistics_json(const ErrorStatistics& s) {
  return {{"max_abs_velocity_error_mps", enu_json(s.max_abs_dv)},
          {"max_horizontal_position_error_m", s.max_horizontal},
          {"max_horizontal_position_error_nmi", s.max_horizontal / units::nmi},
          {"final_horizontal_position_error_m", s.final_horizontal},
          {"max_attitude_error_arcsec", s.max_att / units::arcsec},
          {"max_abs_misalignment_arcsec", enu_json(s.max_abs_phi, units::arcsec)},
          {"comparisons", s.compared}};
}

Json run_alignment_json(const RunAlignment& a) {
  const nav::AlignmentResult& ar = a.result;
  return {{"duration_s", a.duration},
          {"pitch_deg", deg(ar.att.x())},
          {"roll_deg", deg(ar.att.y())},
          {"heading_deg", deg(yaw_to_heading(ar.att.z()))},
          {"sigma_pitch_deg", deg(ar.sigma_att.x())},
          {"sigma_roll_deg", deg(ar.sigma_att.y())},
          {"sigma_heading_deg", deg(ar.sigma_att.z())},
          {"error_pitch_arcsec", a.error.x() / units::arcsec},
          {"error_roll_arcsec", a.error.y() / units::arcsec},
          {"error_heading_arcsec", a.error.z() / units::arcsec},
          {"misalignment_arcsec", enu_json(a.phi, units::arcsec)}};
}

Json simulated_run_json(const io::ResolvedRun& run, const SimulatedRunResult& r) {
  const io::RunConfig& cfg = run.config;
  Json j = document(io::documents::kRun);
  j.update(Json{{"command", "run"},
            {"scheme", run.scheme.name},
            {"errors", cfg.errors},
            {"error_terms", cfg.error_terms},
            {"seed", cfg.seed},
            {"noise", cfg.noise},
            {"init", cfg.init},
            {"rate_hz", cfg.rate},
            {"samples", run.samples},
            {"latitude_deg", deg(cfg.base.position.lat)},
            {"duration_s", r.duration},
            {"check_rate_hz", r.check_rate}});
  j.update(error_statistics_json(r.stats));
  j["alignment"] = r.alignment ? run_alignment_json(*r.alignment) : Json(nullptr);
  return j;
}

Moments moments(const std::vector<double>& v) {
  Moments m;
  m.n = v.size();
  if (v.empty()) return m;
  m.min = *std::min_element(v.begin(), v.end());
  m.max = *std::max_element(v.begin(), v.end());
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  double s2 = 0;
  for (double x : v) s2 += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(s2 / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

Json moments_json(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const Moments m = moments(v);
  return {{"mean", m.mean}, {"sd", m.sd}, {"min", m.min}, {"max", m.max}, {"n", m.n}, {"values", v}};
}

Json run_monte_carlo_json(const io::ResolvedRun& run, const std::vector<std::uint64_t>& seeds,
                          const std::vector<SimulatedRunResult>& results) {
  if (seeds.size() != results.size() || seeds.empty())
    throw std::invalid_argument("run_monte_carlo_json: one result per seed, at least one");
  Json j = simulated_run_json(run, results.front());
  Json doc = document(io::documents::kRunMonteCarlo);
  for (const char* k : {"command", "scheme", "errors", "error_terms", "noise", "init", "rate_hz", "samples",
                        "latitude_deg", "duration_s", "check_rate_hz"})
    doc[k] = j[k];
  doc["seeds"] = seeds;
  Json runs = Json::array();
  std::vector<double> pos, fin, att, v[3];
  io::ResolvedRun one = run;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    one.config.seed = seeds[k];
    Json r = embedded(simulated_run_json(one, results[k]));
    r.erase("command");
    runs.push_back(std::move(r));
    const ErrorStatistics& st = results[k].stats;
    pos.push_back(st.max_horizontal / units::nmi);
    fin.push_back(st.final_horizontal);
    att.push_back(st.max_att / units::arcsec);
    for (int c = 0; c < 3; ++c) v[c].push_back(st.max_abs_dv(c));
  }
  doc["runs"] = std::move(runs);
  doc["statistics"] = {{"max_horizontal_position_error_nmi", moments_json(pos)},
                       {"final_horizontal_position_error_m", moments_json(fin)},
                       {"max_attitude_error_arcsec", moments_json(att)},
                       {"max_abs_velocity_error_mps",
                        {{"E", moments_json(v[0])}, {"N", moments_json(v[1])}, {"U", moments_json(v[2])}}}};
  return doc;
}

Json simulation_json(const io::ResolvedRun& run, std::uint32_t active, double scheme_period,
                     const SimulationOutputs& outs) {
  const io::RunConfig& cfg = run.config;
  Json j = document(io::documents::kSimulation);
  j["command"] = "simulate";
  j["scheme"] = cfg.scheme;
  j["scheme_period_s"] = scheme_period;
  j["errors"] = cfg.errors;
  j["noise"] = cfg.noise;
  std::vector<std::string> terms;  // the error terms that act in this run
  for (std::uint32_t b = 1; b != 0 && b <= imu::kAllTerms; b <<= 1)
    if (active & b) terms.emplace_back(imu::term_name(static_cast<imu::ErrorTerm>(b)));
  j["error_terms"] = terms;
  j["seed"] = cfg.seed;
  j["samples"] = run.samples;
  j["duration_s"] = static_cast<double>(run.samples) * run.simulator.dt;
  j["rate_hz"] = cfg.rate;
  j["dt_s"] = run.simulator.dt;
  j["latitude_deg"] = deg(cfg.base.position.lat);
  j["longitude_deg"] = deg(cfg.base.position.lon);
  j["height_m"] = cfg.base.position.h;
  j["heading_deg"] = deg(cfg.base.heading);
  j["swaying"] = !cfg.base.is_static();
  j["trajectory"] = cfg.trajectory;
  j["heading_isolation"] = run.scheme.turntable.heading_isolation;
  j["out"] = outs.out;
  j["truth"] = outs.truth;
  j["truth_every_samples"] = outs.truth_every_samples;
  j["wall_time_s"] = outs.wall_time;
  j["ns_per_sample"] = outs.wall_time * 1e9 / static_cast<double>(std::max<std::int64_t>(1, run.samples));
  return j;
}

Json window_alignment_json(const WindowAlignment& a, const std::optional<Vec3>& err) {
  const nav::AlignmentResult& r = a.result;
  Json j = document(io::documents::kAlignment);
  j["pitch_deg"] = deg(r.att.x());
  j["roll_deg"] = deg(r.att.y());
  j["heading_deg"] = deg(yaw_to_heading(r.att.z()));
  j["yaw_deg"] = deg(r.att.z());
  j["sigma_pitch_deg"] = deg(r.sigma_att.x());
  j["sigma_roll_deg"] = deg(r.sigma_att.y());
  j["sigma_heading_deg"] = deg(r.sigma_att.z());
  j["gyro_bias_deg_per_h"] = {r.gyro_bias_p.x() / units::deg_per_h, r.gyro_bias_p.y() / units::deg_per_h,
                              r.gyro_bias_p.z() / units::deg_per_h};
  j["sigma_gyro_bias_deg_per_h"] = {r.sigma_gyro_bias.x() / units::deg_per_h, r.sigma_gyro_bias.y() / units::deg_per_h,
                                    r.sigma_gyro_bias.z() / units::deg_per_h};
  j["accel_bias_ug"] = {r.accel_bias_p.x() / units::ug, r.accel_bias_p.y() / units::ug, r.accel_bias_p.z() / units::ug};
  j["sigma_accel_bias_ug"] = {r.sigma_accel_bias.x() / units::ug, r.sigma_accel_bias.y() / units::ug,
                              r.sigma_accel_bias.z() / units::ug};
  j["window_end_s"] = a.t_end;
  if (err) {
    j["error_pitch_deg"] = deg(err->x());
    j["error_roll_deg"] = deg(err->y());
    j["error_heading_deg"] = deg(err->z());
  }
  j["fine_duration_s"] = r.duration;
  if (a.shortened_at) {
    // The default window ended at the rest's end (the IMU turns inside it, no encoder angles).
    j["window_shortened_at_s"] = *a.shortened_at;
    j["turn_start_s"] = a.turn_start;
    j["note"] = a.note;
  }
  return j;
}

Json log_navigation_json(const LogNavigationResult& r) {
  Json j = document(io::documents::kNavigation);
  j.update(error_statistics_json(r.stats));
  j["duration_s"] = r.duration;
  j["reference"] = r.against_truth ? "truth file" : "static start (position, zero velocity, initial body attitude)";
  j["init"] = r.init;
  j["samples_per_update"] = r.samples_per_update;
  j["vertical_channel"] = vertical_channel_name(r.vertical);
  const nav::NavState& fs = r.final_state;
  j["final"] = {{"lat_deg", deg(fs.pos.lat)}, {"lon_deg", deg(fs.pos.lon)}, {"h_m", fs.pos.h},
                {"vE_mps", fs.v_n.x()},       {"vN_mps", fs.v_n.y()},       {"vU_mps", fs.v_n.z()}};
  if (r.alignment) j["alignment"] = embedded(window_alignment_json(*r.alignment, std::nullopt));
  j["gravity_m_s2"] = r.gravity;
  if (r.motion_alignment) {
    const MotionAlignmentSummary& m = *r.motion_alignment;
    j["motion_alignment"] = {{"t_start_s", m.t_start},
                             {"t_end_s", m.t_end},
                             {"fixes", m.pairs},
                             {"heading_conditioning", m.conditioning},
                             {"residual_mps", m.residual},
                             {"sigma_arcsec", {m.sigma.x() / units::arcsec, m.sigma.y() / units::arcsec,
                                               m.sigma.z() / units::arcsec}},
                             {"pitch_deg", m.att.x() / units::deg},
                             {"roll_deg", m.att.y() / units::deg},
                             {"heading_deg", yaw_to_heading(m.att.z()) / units::deg}};
  }
  if (r.aiding) {
    const LogAidingSummary& a = *r.aiding;
    Json x;
    x["mode"] = a.damping ? "damping" : "filter";
    x["smoothed"] = a.smoothed;
    x["gnss_fixes"] = a.gnss_fixes;
    x["velocity_log_samples"] = a.velocity_log_samples;
    x["zero_velocity_updates"] = a.zero_velocity_updates;
    x["longest_gnss_gap_s"] = a.longest_gnss_gap;
    x["longest_gnss_gap_start_s"] = a.longest_gnss_gap_start;
    if (!a.damping) {
      x["updates"] = a.updates;
      x["rejected"] = a.rejected;
      x["states"] = a.states;
      const aid::SensorEstimate& e = a.sensors;
      auto v3 = [](const Vec3& v, double unit) { return Json::array({v.x() / unit, v.y() / unit, v.z() / unit}); };
      x["gyro_bias_deg_h"] = v3(e.gyro_bias, units::deg_per_h);
      x["accel_bias_ug"] = v3(e.accel_bias, units::ug);
      x["gyro_matrix_ppm"] = Json::array();
      x["accel_matrix_ppm"] = Json::array();
      for (int r0 = 0; r0 < 3; ++r0) {
        x["gyro_matrix_ppm"].push_back(v3(Vec3(e.gyro_matrix.row(r0).transpose()), 1e-6));
        x["accel_matrix_ppm"].push_back(v3(Vec3(e.accel_matrix.row(r0).transpose()), 1e-6));
      }
      x["velocity_log_scale_ppm"] = e.velocity_log_scale / 1e-6;
      x["velocity_log_misalignment_deg"] = v3(e.velocity_log_misalignment, units::deg);
      // Every state's estimate and 1σ by its name, in the unit `rinskit calibrate` uses.
      if (!a.state_estimate.empty()) {
        filter::LayoutOptions lo;
        lo.matrices = std::find(a.states.begin(), a.states.end(), "dSgx") != a.states.end();
        const filter::StateLayout base(lo);
        Json est = Json::object(), sig = Json::object(), unit = Json::object();
        for (std::size_t i = 9; i < a.states.size(); ++i) {
          const std::string& n = a.states[i];
          const int bi = base.index(n);
          std::string u;
          double si = 1.0;
          if (bi >= 0) {
            const calib::StateUnit su = calib::state_unit(base, bi);
            u = su.name;
            si = su.si;
          } else if (n == "dvl_scale") {
            u = "ppm";
            si = 1e-6;
          } else {
            u = "deg";
            si = units::deg;
          }
          est[n] = a.state_estimate[i] / si;
          sig[n] = a.state_sigma[i] / si;
          unit[n] = u;
        }
        x["estimates"] = est;
        x["sigma"] = sig;
        x["units"] = unit;
      }
      x["final_sigma"] = {{"position_enu_m", v3(Vec3(a.sigma.segment<3>(6)), 1.0)},
                          {"velocity_enu_mps", v3(Vec3(a.sigma.segment<3>(3)), 1.0)},
                          {"attitude_enu_arcsec", v3(Vec3(a.sigma.segment<3>(0)), units::arcsec)}};
      if (a.smoothed) {
        x["smoother_epochs"] = a.smoother_epochs;
        x["smoother_bytes_per_epoch"] = a.smoother_bytes_per_epoch;
        x["forward"] = error_statistics_json(a.forward);
      }
    }
    j["aiding"] = x;
  }
  return j;
}

Json modulation_json(const analysis::ModulationReport& r, const rotation::Scheme& s) {
  Json j = document(io::documents::kModulation);
  j["scheme"] = s.name;
  j["description"] = s.description;
  j["source"] = s.source;
  j["convention"] =
      "delta_phi = integral of C_n_p*E*w_np_p dt (paper's sign, eq. 5; phi_dot = -C_n_p*dw in "
      "rinskit's convention); n = b level, heading North; Earth rate ignored; "
      "E elements row-major E11,E12,...,E33";
  j["e_elements"] = {"E11", "E12", "E13", "E21", "E22", "E23", "E31", "E32", "E33"};
  j["period_s"] = r.period;
  j["closes"] = r.closes;
  j["ts_s"] = r.ts;
  j["finite_rate"] = r.finite_rate;
  Json seqs = Json::array();
  for (const auto& q : r.sequences) {
    Json e;
    e["index"] = q.index;
    e["axis_imu"] = axis_name(q.axis_p, "xyz");
    e["axis_nav"] = axis_name(q.axis_n, "ENU");
    e["angle_deg"] = q.angle / units::deg;
    e["table2_imu"] = table2_text(q.axis_p, q.angle, "XYZ");
    e["table2_nav"] = table2_text(q.axis_n, q.angle, "ENU");
    e["rate_deg_s"] = q.rate / units::deg;
    e["acceleration_deg_s2"] = q.acceleration / units::deg;
    e["t_start_s"] = q.t_start;
    e["rotation_s"] = q.t_dwell - q.t_start;
    e["dwell_s"] = q.t_end - q.t_dwell;
    e["attitude_after"] = rotation::describe_attitude(q.C_n_p_end);
    e["delta_phi"] = json_mat(q.delta_phi);
    e["delta_phi_symbolic"] = json_symbolic(q.delta_phi);
    e["drift_rotation_s"] = json_mat(q.drift_rotation);
    e["drift_dwell_s"] = json_mat(q.drift_dwell);
    seqs.push_back(e);
  }
  j["sequences"] = seqs;
  j["delta_phi_half_period"] = json_mat(r.delta_phi_half_period);
  j["delta_phi_half_period_symbolic"] = json_symbolic(r.delta_phi_half_period);
  j["delta_phi_second_half_period"] = json_mat(r.delta_phi_second_half_period);
  j["delta_phi_second_half_period_symbolic"] = json_symbolic(r.delta_phi_second_half_period);
  j["delta_phi_period"] = json_mat(r.delta_phi_period);
  j["delta_phi_period_symbolic"] = json_symbolic(r.delta_phi_period);
  j["drift_integral"] = json_mat(r.drift_integral);
  j["drift_integral_dwell"] = json_mat(r.drift_integral_dwell);
  j["drift_integral_rotation"] = json_mat(r.drift_integral_rotation);
  j["sawtooth_units"] = "g*T_S per unit of each E element";
  Json east = Json::array(), north = Json::array();
  Json east_s = Json::array(), north_s = Json::array();
  for (size_t k = 0; k < r.sawtooth_east.size(); ++k) {
    east.push_back(json_vec(r.sawtooth_east[k]));
    north.push_back(json_vec(r.sawtooth_north[k]));
    east_s.push_back(analysis::symbolic_combination(r.sawtooth_east[k]));
    north_s.push_back(analysis::symbolic_combination(r.sawtooth_north[k]));
  }
  j["sawtooth_east"] = east;
  j["sawtooth_north"] = north;
  j["sawtooth_east_symbolic"] = east_s;
  j["sawtooth_north_symbolic"] = north_s;
  j["sawtooth_sequences"] = r.sawtooth_sequences;
  j["sawtooth_east_mean"] = json_vec(r.sawtooth_east_mean);
  j["sawtooth_north_mean"] = json_vec(r.sawtooth_north_mean);
  j["sawtooth_east_mean_symbolic"] = analysis::symbolic_combination(r.sawtooth_east_mean);
  j["sawtooth_north_mean_symbolic"] = analysis::symbolic_combination(r.sawtooth_north_mean);
  Json pr = Json::array();
  for (const auto& p : r.principles)
    pr.push_back({{"id", p.id}, {"title", p.title}, {"holds", p.holds}, {"evidence", p.evidence}});
  j["principles"] = pr;
  return j;
}

Json observability_json(const ObservabilitySettings& c, const ObservabilityReport& r, bool with_series) {
  using filter::kNumStates;
  using filter::kStateNames;
  Json j = document(io::documents::kObservability);
  j["scheme"] = r.name;
  j["sequences"] = r.sequences;
  j["site"] = {{"latitude_deg", deg(c.site.latitude)},
               {"height_m", c.site.height},
               {"gravity_m_s2", analysis::site_gravity(c.site)},
               {"start", rotation::describe_attitude(r.dwells.front().C_n_p)}};
  j["measure"] = measure_name(c.som.measure);
  j["states"] = std::vector<std::string>(kStateNames.begin(), kStateNames.end());
  j["rank_rule"] = {{"relative_tolerance", c.som.rank_rel_tol},
                    {"absolute_tolerance", r.som.tolerance},
                    {"smallest_counted_relative", r.som.window_low},
                    {"largest_uncounted_relative", r.som.window_high},
                    {"final_gap", std::isfinite(r.som.gap) ? Json(r.som.gap) : Json(nullptr)},
                    {"rotation_step_s", c.som.rotation_step}};
  j["rank_by_position"] = r.som.rank;
  j["rank_new_attitudes"] = r.som.rank_new_attitudes;
  Json pos = Json::array();
  for (size_t k = 0; k < r.som.rank.size(); ++k)
    pos.push_back({{"position", k},
                   {"sequence", r.som.sequence[k]},
                   {"attitude", rotation::describe_attitude(r.dwells[k].C_n_p)},
                   {"new_attitude", static_cast<bool>(r.som.new_attitude[k])},
                   {"rank", r.som.rank[k]}});
  j["positions"] = pos;
  j["singular_values"] = std::vector<double>(r.som.singular_values.data(), r.som.singular_values.data() + kNumStates);
  j["singular_values_note"] = "sorted spectrum of the final SOM, largest first; the k-th value belongs to no particular state";
  Json un = Json::array();
  for (const auto& d : r.som.unobservable) {
    Json comp = Json::object();
    for (const auto& [i, v] : d.dominant) comp[std::string(kStateNames[static_cast<size_t>(i)])] = v;
    un.push_back({{"singular_value", d.singular_value}, {"dominant", comp}});
  }
  j["unobservable"] = un;
  if (r.cov) {
    j["sigma_ratio"] = by_state(r.cov->sigma_ratio);
    j["settle_time_s"] = by_state(r.cov->settle_time);
    j["covariance"] = {{"duration_s", r.cov->duration},
                       {"update_interval_s", c.cov.update_interval},
                       {"rotation_step_s", c.cov.rotation_step},
                       {"settle_band", c.cov.settle_band},
                       {"sigma_velocity_m_s", c.cov.sigma_velocity},
                       {"sigma_position_m", c.cov.sigma_position},
                       {"gyro_arw_rad_sqrt_s", c.cov.noise.gyro_arw},
                       {"accel_vrw_m_s_sqrt_s", c.cov.noise.accel_vrw},
                       {"units", "SI: rad, m/s, rad (dL, dlambda), m (dh), rad/s, m/s^2, ratios"},
                       {"sigma0", by_state(r.cov->sigma0)},
                       {"sigma_final", by_state(r.cov->sigma_final)}};
    if (with_series) {
      Json ratio = Json::object();
      for (int i = 0; i < kNumStates; ++i) {
        Json s = Json::array();
        for (const auto& v : r.cov->sigma) s.push_back(v(i) / r.cov->sigma0(i));
        ratio[std::string(kStateNames[static_cast<size_t>(i)])] = s;
      }
      j["covariance"]["series"] = {{"t_s", r.cov->times}, {"sigma_ratio", ratio}};
    }
  }
  return j;
}

Json run_config_json(const io::RunConfig& c) {
  Json timing = Json::object();
  if (c.timing.dwell) timing["dwell_s"] = *c.timing.dwell;
  if (c.timing.start_after) timing["start_after_s"] = *c.timing.start_after;
  if (c.timing.rate) timing["turn_rate_deg_s"] = deg(*c.timing.rate);
  if (c.timing.acceleration) timing["turn_acceleration_deg_s2"] = deg(*c.timing.acceleration);
  const imu::BaseMotion& b = c.base;
  Json sway = Json::object();
  if (b.sway_pitch.active()) sway["pitch"] = sway_json(b.sway_pitch);
  if (b.sway_roll.active()) sway["roll"] = sway_json(b.sway_roll);
  if (b.sway_heading.active()) sway["heading"] = sway_json(b.sway_heading);
  Json j = {{"scheme", c.scheme},
          {"errors", c.errors},
          {"error_terms", c.error_terms},
          {"duration_s", c.duration},
          {"rate_hz", c.rate},
          {"seed", c.seed},
          {"noise", c.noise},
          {"init", c.init},
          {"site", {{"latitude_deg", deg(b.position.lat)}, {"longitude_deg", deg(b.position.lon)}, {"height_m", b.position.h}}},
          {"attitude", {{"pitch_deg", deg(b.pitch)}, {"roll_deg", deg(b.roll)}, {"heading_deg", deg(b.heading)}}},
          {"timing", timing},
          {"sway", sway}};
  // A moving base only when there is one: a static run's form is what it was.
  if (!c.trajectory.empty()) j["trajectory"] = c.trajectory;
  if (c.heading_isolation) j["heading_isolation"] = true;
  return j;
}

io::RunConfig run_config_from_json(const Json& j, const std::string& origin) {
  const Reader r(j, origin);
  r.only({"scheme", "errors", "error_terms", "duration_s", "rate_hz", "seed", "noise", "init", "site", "attitude",
          "timing", "sway", "trajectory", "heading_isolation"});
  io::RunConfig c;
  c.scheme = r.string("scheme", c.scheme);
  c.errors = r.string("errors", c.errors);
  if (r.has("error_terms")) {
    const Json& t = r.raw("error_terms");
    if (!t.is_array()) r.fail("error_terms", "expected an array of term names");
    for (const auto& e : t) {
      if (!e.is_string()) r.fail("error_terms", "expected an array of term names");
      c.error_terms.push_back(e.get<std::string>());
    }
  }
  c.duration = r.number("duration_s", c.duration);
  c.rate = r.number("rate_hz", c.rate);
  c.seed = r.uint("seed", c.seed);
  c.noise = r.boolean("noise", c.noise);
  c.init = r.string("init", c.init);
  if (c.init != "align" && c.init != "truth") r.fail("init", "expected \"align\" or \"truth\"");
  const Reader site = r.child("site");
  site.only({"latitude_deg", "longitude_deg", "height_m"});
  c.base.position.lat = site.number("latitude_deg", deg(c.base.position.lat)) * units::deg;
  c.base.position.lon = site.number("longitude_deg", deg(c.base.position.lon)) * units::deg;
  c.base.position.h = site.number("height_m", c.base.position.h);
  const Reader att = r.child("attitude");
  att.only({"pitch_deg", "roll_deg", "heading_deg"});
  c.base.pitch = att.number("pitch_deg", 0.0) * units::deg;
  c.base.roll = att.number("roll_deg", 0.0) * units::deg;
  c.base.heading = att.number("heading_deg", 0.0) * units::deg;
  const Reader timing = r.child("timing");
  timing.only({"dwell_s", "start_after_s", "turn_rate_deg_s", "turn_acceleration_deg_s2"});
  c.timing.dwell = timing.opt_number("dwell_s");
  c.timing.start_after = timing.opt_number("start_after_s");
  if (auto v = timing.opt_number("turn_rate_deg_s")) c.timing.rate = *v * units::deg;
  if (auto v = timing.opt_number("turn_acceleration_deg_s2")) c.timing.acceleration = *v * units::deg;
  const Reader sway = r.child("sway");
  sway.only({"pitch", "roll", "heading"});
  if (sway.has("pitch")) c.base.sway_pitch = sway_from(sway.child("pitch"));
  if (sway.has("roll")) c.base.sway_roll = sway_from(sway.child("roll"));
  if (sway.has("heading")) c.base.sway_heading = sway_from(sway.child("heading"));
  c.trajectory = r.string("trajectory", "");
  c.heading_isolation = r.boolean("heading_isolation", false);
  c.origin = origin;
  return c;
}

namespace {
Json series_json(const ErrorSeries& s) {
  return {{"t_s", s.t}, {"horizontal_position_error_m", s.horizontal}, {"velocity_error_E_mps", s.dv_e},
          {"velocity_error_N_mps", s.dv_n}};
}
}  // namespace

Json calibrate_navigate_json(const CalibrateNavigateResult& r, const io::ResolvedRun& navigation,
                             const std::string& calibration_scheme, bool with_series) {
  Json j = document(io::documents::kCalibrateNavigate);
  j.update(Json{{"calibration_scheme", calibration_scheme},
                {"navigation", embedded(simulated_run_json(navigation, r.calibrated))},
                {"calibration", embedded(calibration_json(r.calibration, calibration_scheme))},
                {"calibrated", error_statistics_json(r.calibrated.stats)},
                {"uncalibrated", error_statistics_json(r.uncalibrated.stats)}});
  if (with_series) j["series"] = {{"calibrated", series_json(r.calibrated_series)}, {"uncalibrated", series_json(r.uncalibrated_series)}};
  return j;
}

Json recalibration_json(const RecalibrationResult& r, const RecalibrationSpec& s, bool with_series) {
  Json j = document(io::documents::kRecalibration);
  j.update(Json{{"scheme", s.scheme.name},
                {"change_at_s", s.change_at},
                {"recalibrate_at_s", s.recalibrate_at},
                {"window_s", s.window},
                {"duration_s", s.duration},
                {"recalibration", embedded(calibration_json(r.recalibration, s.scheme.name))},
                {"after_window",
                 {{"A_no_recalibration", error_statistics_json(r.a_after)},
                  {"B_recalibrated", error_statistics_json(r.b_after)},
                  {"C_reset_old_values", error_statistics_json(r.c_after)}}}});
  if (with_series) j["series"] = {{"A", series_json(r.a)}, {"B", series_json(r.b)}, {"C", series_json(r.c)}};
  return j;
}

Json document(const io::DocumentSchema& schema) {
  return Json{{"schema", io::schema_id(schema)}, {"rinskit_version", kVersion}};
}

Json embedded(Json d) {
  if (d.is_object()) {
    d.erase("schema");
    d.erase("rinskit_version");
  }
  return d;
}

std::string schema_of(const Json& d) {
  return d.is_object() && d.contains("schema") && d["schema"].is_string() ? d["schema"].get<std::string>() : "";
}

Json calibration_truth_json(const imu::ImuErrorModel& truth, const filter::StateLayout& layout) {
  const filter::LayoutVec x = calib::sensor_states(calib::in_layout_form(truth, layout.options()), layout);
  Json j = Json::object();
  for (int i = layout.num_nav(); i < layout.size(); ++i) j[layout.name(i)] = x(i) / calib::state_unit(layout, i).si;
  return j;
}

Json calibration_json(const calib::CalibrationResult& r, const std::string& scheme, const imu::ImuErrorModel* truth) {
  const filter::StateLayout& L = r.layout;
  const calib::CalibrationOptions& o = r.options;
  Json j = document(io::documents::kCalibration);
  j["record"] = r.record.name;
  j["scheme"] = scheme;
  j["reference"] = o.states.reference == filter::ReferenceTriad::kGyro ? "gyro" : "accel";
  j["options"] = io::layout_option_names(o.states);
  if (o.states.lever_arms) j["lever_reference"] = std::string(1, kAxes[o.states.lever_reference]);
  Json states = Json::array(), est = Json::object(), sig = Json::object(), un = Json::object();
  for (int i = 0; i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    states.push_back(L.name(i));
    est[L.name(i)] = r.estimate(i) / u.si;
    sig[L.name(i)] = r.sigma(i) / u.si;
    un[L.name(i)] = u.name;
  }
  j["states"] = states;
  j["estimates"] = est;
  j["sigma"] = sig;
  j["units"] = un;
  Json passes = Json::array();
  for (const calib::PassSummary& p : r.passes)
    passes.push_back({{"pass", p.pass},
                      {"correction", p.correction},
                      {"largest", p.largest},
                      {"measurements", p.measurements},
                      {"mean_nis", p.mean_nis},
                      {"seconds", p.seconds}});
  j["passes"] = passes;
  j["converged"] = r.converged;
  j["static_start_s"] = {r.static_begin, r.static_end};
  j["duration_s"] = r.duration;
  j["samples"] = r.samples;
  if (o.site)
    j["site"] = {{"latitude_deg", o.site->lat / units::deg},
                 {"longitude_deg", o.site->lon / units::deg},
                 {"height_m", o.site->h}};
  j["gravity_m_s2"] = o.gravity;
  j["wall_time_s"] = r.seconds;
  if (truth != nullptr) {
    j["truth_errors"] = truth->name;
    j["truth"] = calibration_truth_json(*truth, L);
    j["errors_against_truth"] = io::errors_against(r, *truth);
  }
  return j;
}

Json monte_carlo_json(const calib::MonteCarloResult& r) {
  Json j = document(io::documents::kCalibrationMonteCarlo);
  j["runs"] = r.runs;
  j["seeds_per_covariance"] = r.seeds_per_covariance;
  j["rest_disagreements"] = r.rest_disagreements;
  j["dof"] = r.dof;
  j["nees"] = {{"mean", r.mean_nees}, {"low_95", r.nees_low}, {"high_95", r.nees_high}, {"per_run", r.nees}};
  j["consistent"] = r.mean_nees >= r.nees_low && r.mean_nees <= r.nees_high;
  Json states = Json::object();
  const int n0 = r.layout.num_nav();
  for (size_t k = 0; k < r.states.size(); ++k) {
    const calib::StateStatistics& s = r.states[k];
    const calib::StateUnit u = calib::state_unit(r.layout, n0 + static_cast<int>(k));
    states[s.name] = {{"unit", u.name},
                      {"truth", s.truth / u.si},
                      {"mean_error", s.mean_error / u.si},
                      {"std_error", s.std_error / u.si},
                      {"rms_error", s.rms_error / u.si},
                      {"mean_sigma", s.mean_sigma / u.si}};
  }
  j["states"] = states;
  j["wall_time_s"] = r.seconds;
  return j;
}

}  // namespace rinskit::pipeline
