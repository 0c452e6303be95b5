#include "rinskit/study/results.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::study {
namespace fs = std::filesystem;

namespace {

// toml++ → JSON (the paper's values file has strings, numbers, arrays and tables only).
Json from_toml(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    Json j = Json::object();
    for (const auto& [k, v] : *t) j[std::string(k.str())] = from_toml(v);
    return j;
  }
  if (const auto* a = n.as_array()) {
    Json j = Json::array();
    for (const auto& v : *a) j.push_back(from_toml(v));
    return j;
  }
  if (const auto* s = n.as_string()) return s->get();
  if (const auto* i = n.as_integer()) return i->get();
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* b = n.as_boolean()) return b->get();
  return nullptr;
}

bool has_section(const StudyConfig& s, const char* name) {
  return std::find(s.sections.begin(), s.sections.end(), name) != s.sections.end();
}

class Results {
 public:
  explicit Results(const std::vector<JobRecord>& records) {
    for (const auto& r : records) by_id_[r.spec.at("id").get<std::string>()] = &r;
  }
  /// The result of a job, or null if it did not run or failed.
  const Json* get(const std::string& id) const {
    auto it = by_id_.find(id);
    if (it == by_id_.end() || !it->second->result) return nullptr;
    return &*it->second->result;
  }
  bool planned(const std::string& id) const { return by_id_.count(id) > 0; }
  std::string error(const std::string& id) const {
    auto it = by_id_.find(id);
    return it == by_id_.end() ? "not planned" : it->second->error;
  }

 private:
  std::map<std::string, const JobRecord*> by_id_;
};

// The navigation Monte Carlo's runs by scheme, schemes in the order of the jobs: each job
// "monte_carlo/<scheme>/seeds-a-b" holds the runs of its seeds; every seed of a job that failed
// is a null run.
std::vector<std::pair<std::string, std::vector<const Json*>>> monte_carlo_runs(const std::vector<JobRecord>& records) {
  std::vector<std::pair<std::string, std::vector<const Json*>>> out;
  for (const auto& r : records) {
    const std::string id = r.spec["id"].get<std::string>();
    if (id.rfind("monte_carlo/", 0) != 0) continue;
    const std::string scheme = id.substr(12, id.find('/', 12) - 12);
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == scheme; });
    if (it == out.end()) it = out.insert(out.end(), {scheme, {}});
    std::vector<const Json*>& runs = it->second;
    if (r.result && r.result->contains("runs"))
      for (const Json& run : (*r.result)["runs"]) runs.push_back(&run);
    else
      runs.insert(runs.end(), r.spec.contains("seeds") ? r.spec["seeds"].size() : 1, nullptr);
  }
  return out;
}

std::string short_name(const std::string& ref) {
  if (io::find_builtin("schemes", ref) != nullptr) return ref;
  return fs::path(ref).stem().string();
}

Json at_or_null(const Json* j, std::initializer_list<const char*> path) {
  if (j == nullptr) return nullptr;
  const Json* cur = j;
  for (const char* k : path) {
    if (!cur->is_object() || !cur->contains(k)) return nullptr;
    cur = &(*cur)[k];
  }
  return *cur;
}

using pipeline::Moments;
using pipeline::moments;
using pipeline::moments_json;

double vE(const Json& j) { return j["max_abs_velocity_error_mps"]["E"].get<double>(); }
double vN(const Json& j) { return j["max_abs_velocity_error_mps"]["N"].get<double>(); }
double pos(const Json& j) { return j["max_horizontal_position_error_nmi"].get<double>(); }

Json nav_cells(const Json* j) {
  if (j == nullptr) return {{"max_abs_dv_e_mps", nullptr}, {"max_abs_dv_n_mps", nullptr}, {"max_position_nmi", nullptr}};
  return {{"max_abs_dv_e_mps", vE(*j)}, {"max_abs_dv_n_mps", vN(*j)}, {"max_position_nmi", pos(*j)}};
}

// ---- Calibration results (calibration jobs: calibration_json with truth and errors) ----

// The sensor states of a calibration result, in order (those with a truth).
std::vector<std::string> sensor_states(const Json& r) {
  std::vector<std::string> out;
  for (const auto& n : r["states"])
    if (r["truth"].contains(n.get<std::string>())) out.push_back(n.get<std::string>());
  return out;
}

double num(const Json& j, const std::string& key) { return j.at(key).get<double>(); }

// Mean over the sensor states of σ(a) / σ(ref), and how many are smaller in a.
struct SigmaRatio {
  double mean = 0, geometric = 0;
  int smaller = 0, n = 0;
};
SigmaRatio sigma_ratio(const Json& a, const Json& ref) {
  SigmaRatio q;
  double log_sum = 0;
  for (const std::string& name : sensor_states(a)) {
    if (!ref["sigma"].contains(name)) continue;
    const double x = num(a["sigma"], name), y = num(ref["sigma"], name);
    if (!(x > 0) || !(y > 0)) continue;
    q.mean += x / y;
    log_sum += std::log(x / y);
    q.smaller += x < y ? 1 : 0;
    ++q.n;
  }
  if (q.n > 0) {
    q.mean /= q.n;
    q.geometric = std::exp(log_sum / q.n);
  }
  return q;
}

// The worst |error| / 1σ over the sensor states, and where.
std::pair<double, std::string> worst_z(const Json& r) {
  double worst = 0;
  std::string at;
  for (const std::string& name : sensor_states(r)) {
    const double z = std::abs(num(r["errors_against_truth"], name)) / num(r["sigma"], name);
    if (z > worst) {
      worst = z;
      at = name;
    }
  }
  return {worst, at};
}

// "8 h", "30 min": a duration as a reader names it.
std::string hours_tag(double seconds) {
  return seconds >= 3600.0 ? fmt::format("{:g} h", seconds / 3600.0) : fmt::format("{:g} min", seconds / 60.0);
}

// The job ids of the calibration at sea and its bench twin (study.cpp's plan).
std::string seconds_tag(double seconds) {
  return std::abs(seconds - std::round(seconds)) < 1e-9 ? fmt::format("{}s", std::llround(seconds))
                                                        : fmt::format("{}s", seconds);
}

// A scheme's calibration at sea after the section's longest duration: the geometric mean over
// the sensor states of its 1σ over the bench's, and its worst |error| / 1σ (nulls without both).
struct CalibrationAtSeaCell {
  Json sigma_ratio = nullptr, worst_z = nullptr;
};
CalibrationAtSeaCell calibration_at_sea_cell(const StudyConfig& study, bool quick, const Results& R,
                                             const std::string& scheme) {
  CalibrationAtSeaCell c;
  if (!has_section(study, "calibration_at_sea")) return c;
  const auto& ds = quick ? study.quick_calibration_at_sea_durations : study.calibration_at_sea_durations;
  if (ds.empty()) return c;
  const double d = *std::max_element(ds.begin(), ds.end());
  const Json* sea = R.get("calibration_at_sea/" + scheme + "/" + seconds_tag(d));
  const Json* bench = R.get("calibration_at_sea_bench/" + scheme + "/" + seconds_tag(d));
  if (sea == nullptr) return c;
  c.worst_z = worst_z(*sea).first;
  if (bench != nullptr) c.sigma_ratio = sigma_ratio(*sea, *bench).geometric;
  return c;
}

}  // namespace

Json paper_values() {
  const io::BuiltinFile* f = io::find_builtin("paper", "fan2021");
  if (f == nullptr) throw std::logic_error("the built-in paper values (data/paper/fan2021.toml) are missing");
  return from_toml(toml::parse(f->text, std::string_view("builtin:paper/fan2021")));
}

Json assemble_results(const StudyConfig& study, bool quick, const std::vector<JobRecord>& records) {
  const Results R(records);
  const auto mc_runs = monte_carlo_runs(records);
  const Json paper = paper_values();
  Json out = pipeline::document(io::documents::kStudyResults);
  out["study"] = study_json(study, quick);
  out["paper"] = paper;

  // ---- The summary: the candidate schemes on the metrics that decide. ----
  // The calibration's reference scheme: fan48 (the paper's) if calibrated, else the first.
  std::string cal_ref;
  for (const std::string& ref : study.schemes)
    if (R.get("calibration/" + short_name(ref)) && (cal_ref.empty() || short_name(ref) == "fan48")) cal_ref = short_name(ref);
  Json cols = Json::array({
      {{"key", "principles_held"}, {"label", "design principles held"}, {"unit", "of 6"}, {"better", "higher"}},
      {{"key", "sawtooth_mean_east_mps"}, {"label", "mean sawtooth δv_E"}, {"unit", "m/s"}, {"better", "lower_abs"}},
      {{"key", "sawtooth_peak_east_mps"}, {"label", "peak sawtooth |δv_E|"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "sawtooth_peak_north_mps"}, {"label", "peak sawtooth |δv_N|"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_abs_phi_N_arcsec"}, {"label", "max |φ_N| over 1 h (Fig. 3)"}, {"unit", "arcsec"}, {"better", "lower"}},
      {{"key", "final_rank"}, {"label", fmt::format("SOM rank after {} sequences", study.observability_sequences)}, {"unit", "of 30"}, {"better", "higher"}},
      {{"key", "smallest_singular_value"}, {"label", "smallest singular value σ30"}, {"unit", "SI"}, {"better", "higher"}},
      {{"key", "states_observed"}, {"label", "states with σ reduced ≥ 10×"}, {"unit", "of 30"}, {"better", "higher"}},
      {{"key", "calibration_sigma_ratio"}, {"label", fmt::format("calibration 1σ / {}'s, mean", cal_ref.empty() ? "fan48" : cal_ref)}, {"unit", "ratio"}, {"better", "lower"}},
      {{"key", "calibration_worst_z"}, {"label", "calibration worst |error| / 1σ"}, {"unit", "ratio"}, {"better", "none"}},
      {{"key", "calibration_nees"}, {"label", "calibration Monte Carlo mean NEES"}, {"unit", "21 dof"}, {"better", "none"}},
      {{"key", "max_abs_dv_e_mps"}, {"label", "max |δv_E|, no noise"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_abs_dv_n_mps"}, {"label", "max |δv_N|, no noise"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_position_nmi"}, {"label", "max position error, no noise"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "monte_carlo_position_nmi"}, {"label", "max position error with noise, mean"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "monte_carlo_position_sd_nmi"}, {"label", "… its spread (1σ over seeds)"}, {"unit", "nmi"}, {"better", "none"}},
      {{"key", "at_sea_inertial_nmi"}, {"label", "at sea: max position error, pure inertial"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "at_sea_damped_nmi"}, {"label", "at sea: max position error, damped"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "at_sea_gnss_m"}, {"label", "at sea: max position error, GNSS with its outage"}, {"unit", "m"}, {"better", "lower"}},
      {{"key", "at_sea_gnss_error_to_sigma"}, {"label", "at sea: GNSS-aided max |error| / 1σ"}, {"unit", "ratio"}, {"better", "none"}},
      {{"key", "calibration_at_sea_sigma_ratio"}, {"label", "calibration at sea: 1σ / the bench's, geometric mean"}, {"unit", "ratio"}, {"better", "lower"}},
      {{"key", "calibration_at_sea_worst_z"}, {"label", "calibration at sea: worst |error| / 1σ"}, {"unit", "ratio"}, {"better", "none"}},
  });
  Json rows = Json::array();
  for (const std::string& ref : study.schemes) {
    const std::string n = short_name(ref);
    Json row = {{"scheme", n}};
    const Json* mod = R.get("modulation/" + n);
    row["principles_held"] = at_or_null(mod, {"principles_held"});
    row["sawtooth_mean_east_mps"] = at_or_null(mod, {"sawtooth_mps", "mean_east"});
    row["sawtooth_peak_east_mps"] = at_or_null(mod, {"sawtooth_mps", "peak_east"});
    row["sawtooth_peak_north_mps"] = at_or_null(mod, {"sawtooth_mps", "peak_north"});
    if (mod != nullptr) {
      Json fails = Json::array();
      for (const auto& p : (*mod)["principles"])
        if (!p["holds"].get<bool>()) fails.push_back(p["id"]);
      row["principles_failed"] = fails;
    }
    row["max_abs_phi_N_arcsec"] = at_or_null(R.get("misalignment/" + n), {"max_abs_phi_N_arcsec"});
    const Json* obs = R.get("observability/" + n);
    if (obs != nullptr) {
      row["final_rank"] = (*obs)["rank_by_position"].back();
      row["smallest_singular_value"] = (*obs)["singular_values"].back();
      int settled = 0;
      if (obs->contains("sigma_ratio"))
        for (const auto& [k, v] : (*obs)["sigma_ratio"].items()) settled += v.get<double>() <= 0.1 ? 1 : 0;
      row["states_observed"] = settled;
    } else {
      row["final_rank"] = row["smallest_singular_value"] = row["states_observed"] = nullptr;
    }
    const Json* cal = R.get("calibration/" + n);
    const Json* cref = cal_ref.empty() ? nullptr : R.get("calibration/" + cal_ref);
    row["calibration_sigma_ratio"] = cal && cref ? Json(sigma_ratio(*cal, *cref).mean) : Json(nullptr);
    row["calibration_worst_z"] = cal ? Json(worst_z(*cal).first) : Json(nullptr);
    row["calibration_nees"] = at_or_null(R.get("calibration_monte_carlo/" + n), {"nees", "mean"});
    const Json* nav = R.get("navigation/" + n);
    row["max_abs_dv_e_mps"] = nav ? Json(vE(*nav)) : Json(nullptr);
    row["max_abs_dv_n_mps"] = nav ? Json(vN(*nav)) : Json(nullptr);
    row["max_position_nmi"] = nav ? Json(pos(*nav)) : Json(nullptr);
    std::vector<double> mc;
    for (const auto& [scheme, runs] : mc_runs)
      if (scheme == n)
        for (const Json* j : runs)
          if (j) mc.push_back(pos(*j));
    const Moments m = moments(mc);
    row["monte_carlo_position_nmi"] = mc.empty() ? Json(nullptr) : Json(m.mean);
    row["monte_carlo_position_sd_nmi"] = mc.empty() ? Json(nullptr) : Json(m.sd);
    // The voyage of the at-sea section (its own schemes: a scheme it leaves out has nulls).
    const Json* sea = R.get("at_sea/" + n);
    const Json* modes = sea && sea->contains("modes") ? &(*sea)["modes"] : nullptr;
    auto mode = [&](const char* name, const char* key) -> Json {
      if (modes == nullptr || !modes->contains(name) || !(*modes)[name].contains(key)) return nullptr;
      return (*modes)[name][key];
    };
    row["at_sea_inertial_nmi"] = mode("inertial", "max_horizontal_position_error_nmi");
    row["at_sea_damped_nmi"] = mode("damped", "max_horizontal_position_error_nmi");
    row["at_sea_gnss_m"] = mode("gnss", "max_horizontal_position_error_m");
    row["at_sea_gnss_error_to_sigma"] = mode("gnss", "max_error_to_sigma");
    // The calibration at sea of the section's longest duration, beside the bench's.
    const CalibrationAtSeaCell sea_cell = calibration_at_sea_cell(study, quick, R, n);
    row["calibration_at_sea_sigma_ratio"] = sea_cell.sigma_ratio;
    row["calibration_at_sea_worst_z"] = sea_cell.worst_z;
    rows.push_back(row);
  }
  out["summary"] = {{"columns", cols}, {"rows", rows}, {"calibration_reference", cal_ref},
                    {"note", fmt::format("Navigation over {:.3g} h at {:g} Hz, latitude {:.4g}°, error model {}; "
                                         "observability at {:.4g}°.",
                                         out["study"]["navigation"]["duration_s"].get<double>() / 3600.0, study.rate,
                                         study.latitude / units::deg, study.errors,
                                         study.observability_latitude / units::deg)}};

  // ---- The paper's tables beside rinskit's. ----
  Json tables = Json::object();
  {  // Table 3 and eq. (9)
    const Json* y = R.get("modulation/yuan16");
    const Json* f = R.get("modulation/fan48-table3");
    const Json* p = R.get("modulation/fan48");
    if (y && f) {
      Json t;
      t["title"] = "Table 3: eastward sawtooth velocity errors [g·T_S]";
      t["columns"] = {"row", "yuan16 (16-sequence)", "fan48-table3 (48-sequence, Table 3 counting)"};
      Json rws = Json::array();
      const size_t n = std::max((*y)["sawtooth_east_symbolic"].size(), (*f)["sawtooth_east_symbolic"].size());
      for (size_t i = 0; i < n; ++i) {
        auto cell = [&](const Json& a) {
          return i < a["sawtooth_east_symbolic"].size() ? a["sawtooth_east_symbolic"][i] : Json("");
        };
        Json r = {std::to_string(i + 1), cell(*y), cell(*f)};
        rws.push_back(r);
      }
      t["rows"] = rws;
      t["mean"] = {{"rinskit", {(*y)["sawtooth_east_mean_symbolic"], (*f)["sawtooth_east_mean_symbolic"]}},
                   {"paper", {paper["table3"]["yuan16_mean"], paper["table3"]["fan48_mean"]}}};
      t["matches"] = (*y)["sawtooth_east_mean_symbolic"] == paper["table3"]["yuan16_mean"] &&
                     (*f)["sawtooth_east_mean_symbolic"] == paper["table3"]["fan48_mean"];
      // Row 4 of the fan48-table3 column (the paper's row "5,6") carries the erratum +2πE22.
      t["errata"] = {{{"id", "table3-row56"}, {"row", 4}, {"column", 2}}, {{"id", "table3-counting"}}};
      if (p) t["fan48_physical_mean"] = (*p)["sawtooth_east_mean_symbolic"];
      tables["table3"] = t;
    }
    if (p) {
      tables["eq9"] = {{"title", "Eq. (9): each half period of fan48 sums to zero"},
                       {"first_half", (*p)["delta_phi_half_period_symbolic"]},
                       {"second_half", (*p)["delta_phi_second_half_period_symbolic"]},
                       {"period", (*p)["delta_phi_period_symbolic"]},
                       {"errata", {{{"id", "table2-inverse"}}}}};
      Json steps = Json::array();
      for (const auto& s : (*p)["sequences"])
        steps.push_back({s["index"], s["table2_imu"], s["table2_nav"], s["attitude_after"]});
      tables["table2"] = {{"title", "Table 2: the 48-sequence scheme"},
                          {"columns", {"sequence", "IMU frame", "navigation frame", "attitude after"}},
                          {"rows", steps},
                          {"errata", {{{"id", "table2-row10"}, {"row", 10}, {"column", 2}}, {{"id", "table2-inverse"}}}}};
    }
  }
  {  // Table 4
    const Json* f = R.get("observability/fan48");
    const Json* c = R.get("observability/cal18");
    if (f && c) {
      Json rws = Json::array();
      const Json& t4 = paper["table4"];
      bool match = true;
      for (size_t k = 0; k < t4["positions"].size(); ++k) {
        auto at = [&](const Json& a, const char* key) { return k < a[key].size() ? a[key][k] : Json(nullptr); };
        Json r = {k, t4["cal18"][k], at(*c, "rank_new_attitudes"), at(*c, "rank_by_position"), t4["fan48"][k],
                  at(*f, "rank_by_position")};
        match = match && r[1] == r[2] && r[4] == r[5];
        rws.push_back(r);
      }
      tables["table4"] = {{"title", "Table 4: ranks of the stripped observability matrix per position"},
                          {"columns", {"position", "paper 18-seq", "cal18 (new attitudes)", "cal18 (every sequence)",
                                       "paper 48-seq", "fan48"}},
                          {"rows", rws},
                          {"matches", match},
                          {"errata", {{{"id", "table4-counting"}, {"column", 2}}}}};
    }
  }
  {  // Table 5
    const Json* f = R.get("paper/table5-fan48");
    const Json* c = R.get("observability/cal18");
    if (f && c) {
      auto sorted = [](const Json& a) {
        std::vector<double> v = a.get<std::vector<double>>();
        std::sort(v.rbegin(), v.rend());
        return v;
      };
      const std::vector<double> s48 = sorted(paper["table5"]["fan48"]), s18 = sorted(paper["table5"]["cal18"]);
      Json rws = Json::array();
      double worst48 = 0, worst18 = 0;
      for (size_t k = 0; k < s48.size(); ++k) {
        const double a = (*f)["singular_values"][k + 9].get<double>();
        const double b = (*c)["singular_values"][k + 9].get<double>();
        worst48 = std::max(worst48, std::abs(a / s48[k] - 1));
        worst18 = std::max(worst18, std::abs(b / s18[k] - 1));
        rws.push_back({k + 10, s48[k], a, 100 * (a / s48[k] - 1), s18[k], b, 100 * (b / s18[k] - 1)});
      }
      tables["table5"] = {{"title", "Table 5: singular values (the sorted spectrum, k = 10…30)"},
                          {"columns", {"k", "paper 48-seq", "fan48", "diff [%]", "paper 18-seq", "cal18", "diff [%]"}},
                          {"rows", rws},
                          {"worst_fan48_percent", 100 * worst48},
                          {"worst_cal18_percent", 100 * worst18},
                          {"errata", {{{"id", "table5-spectrum"}}}}};
    }
  }
  {  // Fig. 4 maxima
    Json rws = Json::array();
    bool any = false;
    for (const char* n : {"none", "yuan16", "fan48"}) {
      const Json* j = R.get(std::string("navigation/") + n);
      if (!j) continue;
      any = true;
      const Json p = paper["fig4"].contains(n) ? paper["fig4"][n] : Json(nullptr);
      rws.push_back({n, vE(*j), vN(*j), pos(*j), at_or_null(&p, {"max_abs_dv_e_mps"}), at_or_null(&p, {"max_abs_dv_n_mps"}),
                     at_or_null(&p, {"max_position_nmi"})});
    }
    if (any)
      tables["fig4"] = {{"title", "Fig. 4 maxima: Table 6's errors without noise, from the true attitude"},
                        {"columns", {"scheme", "max |δv_E| [m/s]", "max |δv_N| [m/s]", "max position [nmi]",
                                     "paper δv_E", "paper δv_N", "paper position"}},
                        {"rows", rws},
                        {"duration_s", out["study"]["navigation"]["duration_s"]},
                        {"errata", {{{"id", "fig4-timing"}}}}};
  }
  {  // Table 7: the paper's estimates beside rinskit's, by parameter name, with errors and 1σ
    Json t7 = {{"title", "Table 7: self-calibration, actual values and estimates"}};
    const Json* c = R.get("calibration/cal18");
    const Json* f = R.get("calibration/fan48");
    t7["status"] = (c || f) ? "done" : R.planned("calibration/fan48") ? "failed" : "not planned";
    t7["message"] = (c || f) ? "" : R.error("calibration/fan48");
    const Json& p7 = paper["table7"];
    auto cell = [](const Json* r, const char* what, const std::string& name) -> Json {
      if (r == nullptr || !(*r)[what].contains(name)) return nullptr;
      return (*r)[what][name];
    };
    Json rws = Json::array();
    for (size_t i = 0; i < p7["parameters"].size(); ++i) {
      const std::string name = p7["parameters"][i].get<std::string>();
      const double actual = p7["actual"][i].get<double>();
      rws.push_back({name, p7["units"][i], actual, cell(c ? c : f, "truth", name), p7["cal18"][i],
                     p7["cal18"][i].get<double>() - actual, cell(c, "estimates", name),
                     cell(c, "errors_against_truth", name), cell(c, "sigma", name), p7["fan48"][i],
                     p7["fan48"][i].get<double>() - actual, cell(f, "estimates", name),
                     cell(f, "errors_against_truth", name), cell(f, "sigma", name)});
    }
    t7["columns"] = {"parameter",   "unit",        "paper actual", "rinskit truth", "paper 18-seq",
                     "its error",   "cal18",       "cal18 error",  "cal18 1σ",      "paper 48-seq",
                     "its error",   "fan48",       "fan48 error",  "fan48 1σ"};
    t7["rows"] = rws;
    const Json& sc = out["study"]["calibration"];
    t7["duration_s"] = sc["duration_s"];
    t7["static_start_s"] = sc["static_start_s"];
    t7["seed"] = sc["seed"];
    if (c && f) {
      const SigmaRatio q = sigma_ratio(*f, *c);
      t7["sigma_ratio_fan48_to_cal18"] = {{"mean", q.mean}, {"geometric_mean", q.geometric},
                                          {"fan48_smaller", q.smaller}, {"parameters", q.n}};
    }
    Json wz = Json::object();
    for (const auto& [n, r] : {std::pair{"cal18", c}, std::pair{"fan48", f}})
      if (r) {
        const auto [z, at] = worst_z(*r);
        wz[n] = {{"value", z}, {"parameter", at}};
      }
    t7["worst_error_over_sigma"] = wz;
    t7["note"] = "rinskit's truth is the error model's in the filter's form (gyro triad as the frame, NOTES.md); "
                 "errors are estimate − truth, in the parameter's unit";
    tables["table7"] = t7;
  }
  {  // Each parameter's 1σ against the calibration's duration, and the duration the paper's
     // 48-sequence accuracy would need if σ ∝ 1/√T.
    std::map<std::string, std::map<double, const Json*>> by_scheme;  // scheme → duration after the start → result
    std::vector<std::string> order;
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (id.rfind("calibration_duration/", 0) != 0 || !r.result) continue;
      const std::string scheme = id.substr(21, id.find('/', 21) - 21);
      if (!by_scheme.count(scheme)) order.push_back(scheme);
      by_scheme[scheme][r.spec["duration_s"].get<double>() - r.spec["start_after_s"].get<double>()] = &*r.result;
    }
    if (!order.empty()) {
      const Json& p7 = paper["table7"];
      std::set<double> durations;
      for (const auto& [sch, m] : by_scheme)
        for (const auto& [d, r] : m) durations.insert(d);
      Json cols = {"parameter", "unit"};
      for (const std::string& sch : order)
        for (double d : durations) cols.push_back(fmt::format("{} 1σ, {}", sch, hours_tag(d)));
      cols.push_back("paper 48-seq |error|");
      for (const std::string& sch : order) cols.push_back(fmt::format("{}: slope of log σ", sch));
      for (const std::string& sch : order) cols.push_back(fmt::format("{}: hours to the paper's |error|", sch));
      Json rws = Json::array();
      std::map<std::string, std::vector<std::pair<double, std::string>>> needed;  // scheme → (hours, parameter)
      for (size_t i = 0; i < p7["parameters"].size(); ++i) {
        const std::string name = p7["parameters"][i].get<std::string>();
        // The paper's |error|; one printed as zero is below half its last digit.
        const double paper_err = std::max(std::abs(p7["fan48"][i].get<double>() - p7["actual"][i].get<double>()),
                                          0.5 * p7["resolution"][i].get<double>());
        Json row = {name, p7["units"][i]};
        Json slopes = Json::array(), hours = Json::array();
        for (const std::string& sch : order) {
          const auto& m = by_scheme[sch];
          for (double d : durations) {
            auto it = m.find(d);
            row.push_back(it != m.end() && it->second->at("sigma").contains(name) ? it->second->at("sigma")[name]
                                                                                   : Json(nullptr));
          }
          // From the two longest durations: the slope of log σ against log T (−0.5 for 1/√T),
          // and T·(σ(T)/|error|)² from the longest.
          Json slope = nullptr, need = nullptr;
          if (m.size() >= 2 && m.rbegin()->second->at("sigma").contains(name)) {
            const auto last = m.rbegin(), prev = std::next(m.rbegin());
            const double s1 = num(last->second->at("sigma"), name), s0 = num(prev->second->at("sigma"), name);
            slope = std::log(s1 / s0) / std::log(last->first / prev->first);
            need = last->first * (s1 / paper_err) * (s1 / paper_err) / 3600.0;
            needed[sch].emplace_back(need.get<double>(), name);
          }
          slopes.push_back(slope);
          hours.push_back(need);
        }
        row.push_back(paper_err);
        for (const auto& x : slopes) row.push_back(x);
        for (const auto& x : hours) row.push_back(x);
        rws.push_back(row);
      }
      Json need = Json::object();
      for (auto& [sch, v] : needed) {
        std::sort(v.begin(), v.end());
        need[sch] = {{"median_h", v[v.size() / 2].first},
                     {"max_h", v.back().first},
                     {"max_parameter", v.back().second},
                     {"min_h", v.front().first},
                     {"min_parameter", v.front().second}};
      }
      Json ratio = Json::object();
      if (by_scheme.count("fan48") && by_scheme.count("cal18"))
        for (double d : durations)
          if (by_scheme["fan48"].count(d) && by_scheme["cal18"].count(d)) {
            const SigmaRatio q = sigma_ratio(*by_scheme["fan48"][d], *by_scheme["cal18"][d]);
            ratio[hours_tag(d)] = {{"mean", q.mean}, {"geometric_mean", q.geometric}, {"fan48_smaller", q.smaller},
                                   {"parameters", q.n}};
          }
      Json ds = Json::array();
      for (double d : durations) ds.push_back(d);
      tables["table7_duration"] = {
          {"title", "Each parameter's 1σ against the calibration's duration (after the static start)"},
          {"columns", cols},
          {"rows", rws},
          {"schemes", order},
          {"durations_s", ds},
          {"hours_needed", need},
          {"sigma_ratio_fan48_to_cal18", ratio},
          {"note", "slope: of log σ against log T between the two longest durations (−0.5 for σ ∝ 1/√T); hours: "
                   "T·(σ(T)/|error|)² from the longest T, the duration at which 1σ would reach the paper's "
                   "48-sequence |error| (an error printed as zero counts as half the paper's last digit)"}};
    }
  }
  {  // Noise free: each scheme's worst error relative to the injected value (Table 7's truth)
    Json rws = Json::array();
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (id.rfind("calibration_noise_free/", 0) != 0) continue;
      const std::string scheme = id.substr(id.find('/') + 1);
      if (!r.result) {
        rws.push_back({{"scheme", scheme}, {"error", r.error}});
        continue;
      }
      const Json& j = *r.result;
      double worst = 0.0, worst_z = 0.0;
      std::string at;
      for (const std::string& name : sensor_states(j)) {
        const double t = num(j["truth"], name), e = num(j["errors_against_truth"], name);
        if (t == 0.0) continue;
        if (std::abs(e / t) > worst) {
          worst = std::abs(e / t);
          at = name;
        }
        worst_z = std::max(worst_z, std::abs(e) / num(j["sigma"], name));
      }
      const double limit = scheme == "fan48" ? 0.5 : 1.0;  // [%], issue 7
      rws.push_back({{"scheme", scheme},
                     {"duration_s", r.spec["duration_s"].get<double>() - r.spec["start_after_s"].get<double>()},
                     {"worst_relative_error_percent", 100.0 * worst},
                     {"worst_parameter", at},
                     {"limit_percent", limit},
                     {"within_limit", 100.0 * worst < limit},
                     {"passes", j["passes"].size()},
                     {"converged", j["converged"]}});
    }
    if (!rws.empty())
      tables["table7_noise_free"] = {
          {"title", "Noise free: every injected parameter of Table 7 recovered"},
          {"rows", rws},
          {"note", "the worst |estimate − truth| / |truth| over the 21 parameters, without noise (the limit: 1%, "
                   "0.5% for fan48)"}};
  }
  {  // Calibration at sea: each scheme in service on the voyage beside the bench, per duration;
     // and the continuous re-calibration at sea.
    Json rws = Json::array();
    const auto& ds = quick ? study.quick_calibration_at_sea_durations : study.calibration_at_sea_durations;
    if (has_section(study, "calibration_at_sea"))
      for (const std::string& ref : study.calibration_at_sea_schemes)
        for (double d : ds) {
          const std::string n = short_name(ref), tag = seconds_tag(d);
          const std::string sea_id = "calibration_at_sea/" + n + "/" + tag;
          const std::string bench_id = "calibration_at_sea_bench/" + n + "/" + tag;
          const Json* sea = R.get(sea_id);
          const Json* bench = R.get(bench_id);
          Json row = {{"scheme", n}, {"duration_s", d}, {"sea_job", sea_id}, {"bench_job", bench_id}};
          if (sea == nullptr) row["sea_error"] = R.error(sea_id);
          if (bench == nullptr) row["bench_error"] = R.error(bench_id);
          const Json* any = sea ? sea : bench;
          if (any == nullptr) {
            rws.push_back(row);
            continue;
          }
          Json params = Json::array();
          auto side = [](const Json* r, const std::string& name) -> Json {
            if (r == nullptr || !(*r)["sigma"].contains(name)) return nullptr;
            const double e = num((*r)["errors_against_truth"], name), sg = num((*r)["sigma"], name);
            return {{"estimate", (*r)["estimates"][name]}, {"error", e}, {"sigma", sg},
                    {"error_to_sigma", sg > 0 ? Json(e / sg) : Json(nullptr)}};
          };
          for (const std::string& name : sensor_states(*any)) {
            Json p = {{"name", name}, {"unit", (*any)["units"][name]}, {"truth", (*any)["truth"][name]},
                      {"sea", side(sea, name)}, {"bench", side(bench, name)}};
            if (sea && bench && num((*bench)["sigma"], name) > 0)
              p["sigma_ratio"] = num((*sea)["sigma"], name) / num((*bench)["sigma"], name);
            else
              p["sigma_ratio"] = nullptr;
            params.push_back(p);
          }
          row["parameters"] = params;
          if (sea) {
            const auto [z, at] = worst_z(*sea);
            row["sea_worst_z"] = {{"value", z}, {"parameter", at}};
            row["unobserved"] = sea->contains("unobserved") ? (*sea)["unobserved"] : Json::array();
          }
          if (bench) {
            const auto [z, at] = worst_z(*bench);
            row["bench_worst_z"] = {{"value", z}, {"parameter", at}};
            row["bench_passes"] = (*bench)["passes"].size();
          }
          if (sea && bench) {
            const SigmaRatio q = sigma_ratio(*sea, *bench);
            row["sigma_ratio_sea_to_bench"] = {{"mean", q.mean}, {"geometric_mean", q.geometric},
                                               {"sea_smaller", q.smaller}, {"parameters", q.n}};
          }
          rws.push_back(row);
        }
    Json recal = nullptr;
    for (const auto& r : records) {
      if (r.spec["type"] != "sea_recalibration") continue;
      const std::string id = r.spec["id"].get<std::string>();
      if (!r.result) {
        recal = {{"id", id}, {"error", r.error}};
        break;
      }
      const Json& j = *r.result;
      Json stepped = Json::array();
      for (const auto& [name, st] : j["states"].items())
        if (st["step"].get<double>() != 0.0) {
          Json x = {{"name", name}};
          for (const char* k : {"unit", "truth_before", "truth_after", "step", "tracked_estimate", "tracked_error",
                                "tracked_sigma", "tracked_error_to_sigma", "constant_estimate", "constant_error",
                                "constant_sigma", "constant_error_to_sigma", "coast_start_tracked_error",
                                "coast_start_tracked_sigma", "coast_start_constant_error", "coast_start_constant_sigma"})
            if (st.contains(k)) x[k] = st[k];
          stepped.push_back(x);
        }
      double worst = 0.0;
      std::string worst_at;
      for (const auto& [name, st] : j["states"].items())
        if (st.contains("tracked_error_to_sigma") && st["tracked_error_to_sigma"].is_number() &&
            std::abs(st["tracked_error_to_sigma"].get<double>()) > worst) {
          worst = std::abs(st["tracked_error_to_sigma"].get<double>());
          worst_at = name;
        }
      recal = {{"id", id},
               {"scheme", j["scheme"]},
               {"trajectory", j["trajectory"]},
               {"duration_s", j["duration_s"]},
               {"change_at_s", j["change_at_s"]},
               {"coast_at_s", j["coast_at_s"]},
               {"tracks", j["tracks"]},
               {"stepped", stepped},
               {"tracked_worst_z", {{"value", worst}, {"parameter", worst_at}}},
               {"tracked_within_3_sigma", j["tracked_within_3_sigma"]}};
      break;
    }
    if (!rws.empty() || !recal.is_null()) {
      Json dj = Json::array();
      for (double d : ds) dj.push_back(d);
      Json sch = Json::array();
      for (const std::string& ref : study.calibration_at_sea_schemes) sch.push_back(short_name(ref));
      tables["calibration_at_sea"] = {
          {"title", "Calibration at sea: in service on the voyage beside the bench, the same scheme and length"},
          {"schemes", sch},
          {"durations_s", dj},
          {"rows", rws},
          {"recalibration", recal},
          {"note", "each parameter's estimate, error (estimate − truth, the filter's form) and 1σ in its unit; "
                   "at sea: GNSS-aided, one forward pass from the truth; bench: the multi-pass calibration on "
                   "the static base; sigma_ratio: 1σ at sea over the bench's"}};
    }
  }
  out["tables"] = tables;

  // ---- Sections built from many jobs. ----
  Json sections = Json::object();
  {  // dwell sweep
    std::map<double, Json> by_dwell;
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (id.rfind("dwell/", 0) != 0) continue;
      const std::string scheme = id.substr(6, id.find('/', 6) - 6);
      const double d = r.spec["run"]["timing"]["dwell_s"].get<double>();
      Json& row = by_dwell[d];
      row["dwell_s"] = d;
      row[scheme] = r.result ? Json(pos(*r.result)) : Json(nullptr);
      if (r.result) {
        rotation::TimingOverride dwell;
        dwell.dwell = d;
        const rotation::Scheme s = rotation::with_timing(io::load_scheme(r.spec["run"]["scheme"].get<std::string>()), dwell);
        row["period_min_" + scheme] = rotation::TurntableMotion(s).period() / 60.0;
      }
    }
    Json rws = Json::array();
    for (auto& [d, row] : by_dwell) rws.push_back(row);
    if (!rws.empty())
      sections["dwell_sweep"] = {{"rows", rws}, {"unit", "max position error [nmi]"}, {"schuler_period_min", 84.4}};
  }
  {  // one error source at a time
    std::map<std::string, Json> by_term;
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (id.rfind("terms/", 0) != 0) continue;
      const std::string scheme = id.substr(6, id.find('/', 6) - 6);
      const std::string term = id.substr(id.find('/', 6) + 1);
      by_term[term]["term"] = term;
      by_term[term][scheme] = r.result ? Json(pos(*r.result)) : Json(nullptr);
    }
    Json rws = Json::array();
    for (const std::string& t : study.terms)
      if (by_term.count(t)) rws.push_back(by_term[t]);
    if (!rws.empty()) sections["error_terms"] = {{"rows", rws}, {"unit", "max position error [nmi]"}};
  }
  {  // Monte Carlo
    Json rws = Json::array();
    for (const auto& [s, runs] : mc_runs) {
      std::vector<double> e, n, p;
      std::size_t failed = 0;
      for (const Json* j : runs) {
        if (!j) {
          ++failed;
          continue;
        }
        e.push_back(vE(*j));
        n.push_back(vN(*j));
        p.push_back(pos(*j));
      }
      rws.push_back({{"scheme", s},
                     {"runs", p.size()},
                     {"failed", failed},
                     {"max_abs_dv_e_mps", moments_json(e)},
                     {"max_abs_dv_n_mps", moments_json(n)},
                     {"max_position_nmi", moments_json(p)}});
    }
    if (!rws.empty()) sections["monte_carlo"] = {{"rows", rws}};
  }
  {  // real data
    Json rws = Json::array();
    for (const auto& r : records)
      if (r.spec["type"] == "alignment")
        rws.push_back({{"id", r.spec["id"]}, {"result", r.result ? *r.result : Json(nullptr)}, {"error", r.error}});
    if (!rws.empty()) sections["real_data"] = {{"rows", rws}};
  }
  {  // noise: each real record's channels, the fitted white-noise term beside the error model's
    Json rws = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "allan") continue;
      const std::string record = fs::path(r.spec["record"].get<std::string>()).filename().string();
      if (!r.result) {
        rws.push_back({{"id", r.spec["id"]}, {"record", record}, {"error", r.error}});
        continue;
      }
      const Json& a = *r.result;
      const Json& cmp = a["comparison"];
      for (const Json& c : cmp["channels"]) {
        const std::string ch = c["channel"].get<std::string>();
        const Json& ch_json = a[ch];
        Json row = {{"id", r.spec["id"]},
                    {"record", record},
                    {"channel", ch},
                    {"term", c["term"]},
                    {"unit", c["unit"]},
                    {"fitted", c["fitted"]},
                    {"reference", c["reference"]},
                    {"reference_errors", cmp["reference_errors"]},
                    {"ratio", c["ratio"]},
                    {"identifiable", c["identifiable"]},
                    {"terms", ch_json["fit"]},
                    {"rms_residual", c["rms_residual"]},
                    {"duration_s", a["duration_s"]},
                    {"tau_max_s", a["tau_s"].empty() ? Json(nullptr) : a["tau_s"].back()}};
        const double res = c["rms_residual"].get<double>();
        const std::string times = c["ratio"].is_null()
                                      ? std::string("the reference has none")
                                      : fmt::format("{:.3g} times the reference", c["ratio"].get<double>());
        std::string finding;
        if (c.contains("fit_status"))
          finding = "nothing fitted: " + c["fit_status"].get<std::string>();
        else if (c["fitted"].is_null())
          finding = fmt::format("no {} from this record ({})", c["term"].get<std::string>(),
                                c.value("not_identified_because", std::string()));
        else if (c["poor_fit"].get<bool>())
          finding = fmt::format(
              "motion or vibration, not the sensor's noise, dominates (RMS weighted residual {:.3g} > {:g}): the fitted {} "
              "is an upper bound, {}",
              res, cmp["poor_fit_residual"].get<double>(), c["term"].get<std::string>(), times);
        else
          finding = fmt::format("the five terms explain the deviation (RMS weighted residual {:.3g}): the fitted {} "
                                "is {}",
                                res, c["term"].get<std::string>(), times);
        row["finding"] = finding;
        rws.push_back(row);
      }
    }
    if (!rws.empty()) sections["noise"] = {{"rows", rws}};
  }
  {  // calibration Monte Carlo: each state's error statistics beside the filter's 1σ, the NEES
    Json rws = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "calibration_monte_carlo") continue;
      const std::string id = r.spec["id"].get<std::string>();
      if (!r.result) {
        rws.push_back({{"scheme", id.substr(id.find('/') + 1)}, {"error", r.error}});
        continue;
      }
      const Json& m = *r.result;
      const int N = m["runs"].get<int>();
      // 95% interval of the sample spread over the mean 1σ for a consistent filter:
      // (N − 1)s²/σ² is χ²(N − 1).
      const double lo = std::sqrt(calib::chi_squared_quantile(N - 1, 0.025) / (N - 1));
      const double hi = std::sqrt(calib::chi_squared_quantile(N - 1, 0.975) / (N - 1));
      Json states = Json::array();
      Json wide = Json::array(), narrow = Json::array(), biased = Json::array();
      for (const auto& [name, st] : m["states"].items()) {
        const double sig = num(st, "mean_sigma");
        const double ratio = num(st, "std_error") / sig;
        const double bias_z = num(st, "mean_error") / (sig / std::sqrt(static_cast<double>(N)));
        states.push_back({{"name", name}, {"unit", st["unit"]}, {"truth", st["truth"]}, {"mean_error", st["mean_error"]},
                          {"std_error", st["std_error"]}, {"mean_sigma", sig}, {"spread_over_sigma", ratio},
                          {"mean_error_z", bias_z}});
        if (ratio > hi) wide.push_back({name, ratio});
        if (ratio < lo) narrow.push_back({name, ratio});
        if (std::abs(bias_z) > 1.96) biased.push_back({name, bias_z});
      }
      const double nees = m["nees"]["mean"].get<double>();
      const double nlo = m["nees"]["low_95"].get<double>(), nhi = m["nees"]["high_95"].get<double>();
      auto list = [](const Json& v, const char* f) {
        std::string t;
        for (const auto& x : v) t += (t.empty() ? "" : ", ") + fmt::format(fmt::runtime(f), x[0].get<std::string>(), x[1].get<double>());
        return t;
      };
      const int n_states = static_cast<int>(states.size());
      std::string text = fmt::format(
          "{}: over {} seeds the mean NEES of the {} sensor states is {:.1f}, {} its 95% bounds [{:.1f}, {:.1f}]. "
          "The spread of the error agrees with the filter's mean 1σ (ratio within the 95% bounds [{:.2f}, {:.2f}] "
          "for {} runs) for {} of {} states",
          id.substr(id.find('/') + 1), N, m["dof"].get<int>(), nees,
          nees < nlo ? "below" : nees > nhi ? "above" : "within", nlo, nhi, lo, hi, N,
          n_states - static_cast<int>(wide.size() + narrow.size()), n_states);
      if (!wide.empty()) text += "; wider than the 1σ: " + list(wide, "{} ({:.2f})");
      if (!narrow.empty()) text += "; narrower than the 1σ: " + list(narrow, "{} ({:.2f})");
      text += ". ";
      text += biased.empty() ? "No state's mean error differs from zero by more than 1.96 σ/√N."
                             : "Mean errors beyond 1.96 σ/√N: " + list(biased, "{} ({:+.1f})") +
                                   " (about one of 21 is expected by chance at this level).";
      rws.push_back({{"scheme", m["scheme"]},
                     {"runs", N},
                     {"dof", m["dof"]},
                     {"nees", m["nees"]["mean"]},
                     {"nees_low_95", nlo},
                     {"nees_high_95", nhi},
                     {"consistent", m["consistent"]},
                     {"spread_bounds_95", {lo, hi}},
                     {"states", states},
                     {"summary", text}});
    }
    if (!rws.empty()) sections["calibration_monte_carlo"] = {{"rows", rws}};
  }
  {  // calibrate with one scheme, navigate with another: the paper's experiments (a)-(c)
    Json rws = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "calibrate_navigate") continue;
      const std::string cal = short_name(r.spec["calibration"]["scheme"].get<std::string>());
      const std::string nv = short_name(r.spec["run"]["scheme"].get<std::string>());
      const std::string exp = cal == "cal18" && nv == "yuan16" ? "a"
                              : cal == "cal18" && nv == "fan48" ? "b"
                              : cal == "fan48" && nv == "fan48" ? "c"
                                                                : "";
      Json row = {{"id", r.spec["id"]}, {"experiment", exp}, {"calibration_scheme", cal}, {"navigation_scheme", nv}};
      if (r.result) {
        const Json& j = *r.result;
        row["duration_s"] = j["navigation"]["duration_s"];
        row["calibrated"] = nav_cells(&j["calibrated"]);
        row["uncalibrated"] = nav_cells(&j["uncalibrated"]);
        row["position_ratio"] = pos(j["calibrated"]) / pos(j["uncalibrated"]);
        row["calibration_worst_z"] = worst_z(j["calibration"]).first;
      } else {
        row["error"] = r.error;
      }
      rws.push_back(row);
    }
    if (!rws.empty()) sections["calibrate_navigate"] = {{"rows", rws}};
  }
  {  // re-calibration on the running scheme
    Json rws = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "recalibration") continue;
      Json row = {{"id", r.spec["id"]}, {"scheme", r.spec["scheme"]}};
      if (r.result) {
        const Json& j = *r.result;
        for (const char* k : {"change_at_s", "recalibrate_at_s", "window_s", "duration_s", "step"}) row[k] = j[k];
        for (const auto& [key, name] : {std::pair{"A_no_recalibration", "A"}, std::pair{"B_recalibrated", "B"},
                                        std::pair{"C_reset_old_values", "C"}}) {
          const Json& st = j["after_window"][key];
          row[name] = {{"max_position_nmi", pos(st)},
                       {"final_position_nmi", st["final_horizontal_position_error_m"].get<double>() / units::nmi},
                       {"max_abs_dv_e_mps", vE(st)},
                       {"max_abs_dv_n_mps", vN(st)}};
        }
        row["converged"] = j["recalibration"]["converged"];
        row["passes"] = j["recalibration"]["passes"].size();
        const auto [z, at] = worst_z(j["recalibration"]);
        row["recalibration_worst_z"] = z;
        row["recalibration_worst_z_parameter"] = at;
      } else {
        row["error"] = r.error;
      }
      rws.push_back(row);
    }
    if (!rws.empty()) sections["recalibration"] = {{"rows", rws}};
  }
  {  // a record made by another tool, calibrated beside the tool's own estimate
    Json rws = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "psins_record") continue;
      Json row = {{"id", r.spec["id"]}, {"psins_seconds", r.spec.value("psins_seconds", 0.0)}};
      if (r.result) {
        const Json& j = *r.result;
        static const std::pair<const char*, const char*> groups[] = {
            {"gyro_scale_factor_ppm", "gyro scale factor [ppm]"},
            {"gyro_misalignment_arcsec", "gyro misalignment [arcsec]"},
            {"accel_scale_factor_ppm", "accelerometer scale factor [ppm]"},
            {"accel_misalignment_arcsec", "accelerometer misalignment [arcsec]"},
            {"gyro_bias_deg_h", "gyro bias [deg/h]"},
            {"accel_bias_ug", "accelerometer bias [ug]"},
            {"nonlinearity_ug_g2", "nonlinearity [ug/g^2]"},
            {"lever_arm_cm", "lever arms [cm]"},
            {"time_offset_ms", "time offset [ms]"}};
        Json g = Json::array();
        bool closer = true;
        for (const auto& [key, label] : groups) {
          const double ours = j["group_errors"]["rinskit"][key].get<double>();
          const double theirs = j["group_errors"]["psins"][key].get<double>();
          closer = closer && ours < theirs;
          g.push_back({{"group", label}, {"key", key}, {"rinskit", ours}, {"psins", theirs},
                       {"ratio", theirs > 0 ? Json(ours / theirs) : Json(nullptr)}});
        }
        row["groups"] = g;
        row["closer_in_every_group"] = closer;
        row["passes"] = j["passes"].size();
        row["reference"] = j["reference"];
        row["options"] = j["options"];
        row["states"] = j["states"].size();
      } else {
        row["error"] = r.error;
      }
      rws.push_back(row);
    }
    if (!rws.empty()) sections["psins_record"] = {{"rows", rws}};
  }
  {  // at sea: the voyage in each mode, and the vehicle's motion on the modulation
    Json voyage = Json::array(), effect = Json::array();
    for (const auto& r : records) {
      if (r.spec["type"] != "at_sea") continue;
      const std::string id = r.spec["id"].get<std::string>();
      const bool is_effect = id.rfind("at_sea_effect/", 0) == 0;
      Json row = {{"id", id}, {"scheme", short_name(r.spec["scheme"].get<std::string>())}};
      if (is_effect) {
        const bool iso = r.spec.value("heading_isolation", false);
        row["term"] = r.spec.contains("error_terms") && !r.spec["error_terms"].empty() ? r.spec["error_terms"][0] : Json("");
        row["base"] = iso ? "voyage_isolated" : r.spec.value("base", "voyage");
        row["heading_isolation"] = iso;
      }
      if (!r.result) {
        row["error"] = r.error;
        (is_effect ? effect : voyage).push_back(row);
        continue;
      }
      const Json& j = *r.result;
      row["duration_s"] = j["duration_s"];
      if (is_effect) {
        const Json& m = j["modes"]["inertial"];
        for (const char* k : {"max_horizontal_position_error_m", "final_horizontal_position_error_m",
                              "max_attitude_error_arcsec", "max_abs_heading_error_arcsec",
                              "max_period_end_heading_error_arcsec", "final_heading_error_arcsec"})
          row[k] = m[k];
        row["gyro_scale_factor_ppm"] = j.value("gyro_scale_factor_ppm", 0.0);
        row["gyro_asymmetry_ppm"] = j.value("gyro_asymmetry_ppm", 0.0);
        effect.push_back(row);
        continue;
      }
      row["trajectory"] = j["trajectory"];
      if (j.contains("gnss")) row["outage"] = {{"start_s", j["gnss"]["outage_start_s"]}, {"end_s", j["gnss"]["outage_end_s"]}};
      Json modes = Json::object();
      for (const auto& [name, m] : j["modes"].items()) {
        Json c = {{"max_horizontal_position_error_m", m["max_horizontal_position_error_m"]},
                  {"max_horizontal_position_error_nmi", m["max_horizontal_position_error_nmi"]},
                  {"final_horizontal_position_error_m", m["final_horizontal_position_error_m"]},
                  {"max_attitude_error_arcsec", m["max_attitude_error_arcsec"]}};
        if (m.contains("max_error_to_sigma")) {
          c["max_error_to_sigma"] = m["max_error_to_sigma"];
          c["max_error_to_sigma_at_s"] = m["max_error_to_sigma_at_s"];
        }
        if (m.contains("outage")) c["outage"] = m["outage"];
        modes[name] = c;
      }
      row["modes"] = modes;
      voyage.push_back(row);
    }
    // The isolated voyage asked for but not planned: the scheme's outer axis is not vertical.
    const auto& bases = study.at_sea_effect_bases;
    if (has_section(study, "at_sea") && std::find(bases.begin(), bases.end(), "voyage_isolated") != bases.end())
      for (const std::string& ref : study.at_sea_schemes)
        for (const std::string& term : study.at_sea_effect_terms) {
          const std::string tag = term.rfind("gyro.", 0) == 0 ? term.substr(5) : term;
          const std::string id = "at_sea_effect/" + short_name(ref) + "/" + tag + "/voyage_isolated";
          if (R.planned(id)) continue;
          effect.push_back({{"id", id},
                            {"scheme", short_name(ref)},
                            {"term", term},
                            {"base", "voyage_isolated"},
                            {"heading_isolation", true},
                            {"not_possible", "heading isolation needs the outer gimbal axis vertical in the body"}});
        }
    if (!voyage.empty() || !effect.empty()) sections["at_sea"] = {{"rows", voyage}, {"effect_rows", effect}};
  }
  out["sections"] = sections;

  // ---- Every job, its spec and its result (the report's figures read the series here). ----
  Json jobs = Json::array();
  for (const auto& r : records) {
    Json j = {{"id", r.spec["id"]}, {"type", r.spec["type"]}};
    j["status"] = to_string(r.status);
    if (!r.error.empty()) j["error"] = r.error;
    j["spec"] = r.spec;
    j["result"] = r.result ? *r.result : Json(nullptr);
    jobs.push_back(j);
  }
  out["jobs"] = jobs;
  return out;
}

namespace {

// The arrays of a series, nested objects flattened: {"A": {"t_s": [...]}} gives "A/t_s".
void columns_of(const Json& series, const std::string& prefix, std::vector<std::pair<std::string, const Json*>>* out) {
  for (const auto& [k, v] : series.items()) {
    if (v.is_array()) out->emplace_back(prefix + k, &v);
    if (v.is_object()) columns_of(v, prefix + k + "/", out);
  }
}

void write_csv(const fs::path& path, const Json& series) {
  // series: {name: [values...]} (nested objects flattened), shorter columns padded with blanks.
  std::vector<std::pair<std::string, const Json*>> cols;
  columns_of(series, "", &cols);
  std::vector<std::string> names;
  size_t n = 0;
  for (const auto& [k, v] : cols) {
    names.push_back(k);
    n = std::max(n, v->size());
  }
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) text += (i ? "," : "") + names[i];
  text += "\n";
  for (size_t r = 0; r < n; ++r) {
    for (size_t i = 0; i < names.size(); ++i) {
      const Json& col = *cols[i].second;
      if (i) text += ",";
      if (r < col.size() && col[r].is_number()) text += fmt::format("{}", col[r].get<double>());
    }
    text += "\n";
  }
  io::write_file_atomically(path.string(), text);
}

std::string file_name(std::string id) {
  for (char& c : id)
    if (c == '/' || c == ' ') c = '_';
  return id;
}

}  // namespace

Json write_results(const StudyConfig& study, bool quick, const std::vector<JobRecord>& records, const JobStore& store) {
  const Json out = assemble_results(study, quick, records);
  const fs::path dir(store.dir());
  fs::create_directories(dir / "csv");
  for (const auto& r : records) {
    if (!r.result) continue;
    const std::string name = file_name(r.spec["id"].get<std::string>());
    const Json& res = *r.result;
    if (res.contains("series") && res["series"].is_object()) write_csv(dir / "csv" / (name + ".csv"), res["series"]);
    if (res.contains("drift_track")) write_csv(dir / "csv" / (name + "-drift-track.csv"), res["drift_track"]);
    if (res.contains("covariance") && res["covariance"].contains("series")) {
      Json s = res["covariance"]["series"]["sigma_ratio"];
      Json cols = Json::object();
      cols["t_s"] = res["covariance"]["series"]["t_s"];
      for (const auto& [k, v] : s.items()) cols[k] = v;
      write_csv(dir / "csv" / (name + "-sigma-ratio.csv"), cols);
    }
  }
  Json timings = Json::array();
  for (const auto& r : records) timings.push_back({{"id", r.spec["id"]}, {"wall_time_s", r.wall_time}});
  io::write_file_atomically((dir / "timings.json").string(), Json{{"jobs", timings}}.dump(1) + "\n");
  io::write_file_atomically((dir / "results.json").string(), out.dump(1) + "\n");
  return out;
}

}  // namespace rinskit::study
