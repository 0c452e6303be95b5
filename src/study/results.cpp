#include "rinskit/study/results.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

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

struct Moments {
  double mean = 0, sd = 0, min = 0, max = 0;
  std::size_t n = 0;
};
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

double vE(const Json& j) { return j["max_abs_velocity_error_mps"]["E"].get<double>(); }
double vN(const Json& j) { return j["max_abs_velocity_error_mps"]["N"].get<double>(); }
double pos(const Json& j) { return j["max_horizontal_position_error_nmi"].get<double>(); }

Json nav_cells(const Json* j) {
  if (j == nullptr) return {{"max_abs_dv_e_mps", nullptr}, {"max_abs_dv_n_mps", nullptr}, {"max_position_nmi", nullptr}};
  return {{"max_abs_dv_e_mps", vE(*j)}, {"max_abs_dv_n_mps", vN(*j)}, {"max_position_nmi", pos(*j)}};
}

std::string dwell_tag(double seconds) {
  return std::abs(seconds - std::round(seconds)) < 1e-9 ? fmt::format("{}s", std::llround(seconds))
                                                        : fmt::format("{}s", seconds);
}

}  // namespace

Json paper_values() {
  const io::BuiltinFile* f = io::find_builtin("paper", "fan2021");
  if (f == nullptr) throw std::logic_error("the built-in paper values (data/paper/fan2021.toml) are missing");
  return from_toml(toml::parse(f->text, std::string_view("builtin:paper/fan2021")));
}

Json assemble_results(const StudyConfig& study, bool quick, const std::vector<JobRecord>& records) {
  const Results R(records);
  const Json paper = paper_values();
  Json out;
  out["schema_version"] = pipeline::kSchemaVersion;
  out["generator"] = "rinskit 0.1.0";
  out["study"] = study_json(study, quick);
  out["paper"] = paper;

  // ---- The summary: the candidate schemes on the metrics that decide. ----
  Json cols = Json::array({
      {{"key", "principles_held"}, {"label", "design principles held"}, {"unit", "of 6"}, {"better", "higher"}},
      {{"key", "sawtooth_mean_east_mps"}, {"label", "mean sawtooth δv_E"}, {"unit", "m/s"}, {"better", "lower_abs"}},
      {{"key", "sawtooth_peak_east_mps"}, {"label", "peak sawtooth |δv_E|"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "sawtooth_peak_north_mps"}, {"label", "peak sawtooth |δv_N|"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_abs_phi_N_arcsec"}, {"label", "max |φ_N| over 1 h (Fig. 3)"}, {"unit", "arcsec"}, {"better", "lower"}},
      {{"key", "final_rank"}, {"label", fmt::format("SOM rank after {} sequences", study.observability_sequences)}, {"unit", "of 30"}, {"better", "higher"}},
      {{"key", "smallest_singular_value"}, {"label", "smallest singular value σ30"}, {"unit", "SI"}, {"better", "higher"}},
      {{"key", "states_observed"}, {"label", "states with σ reduced ≥ 10×"}, {"unit", "of 30"}, {"better", "higher"}},
      {{"key", "calibration_error"}, {"label", "calibration: worst error / truth"}, {"unit", "%"}, {"better", "lower"}},
      {{"key", "max_abs_dv_e_mps"}, {"label", "max |δv_E|, no noise"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_abs_dv_n_mps"}, {"label", "max |δv_N|, no noise"}, {"unit", "m/s"}, {"better", "lower"}},
      {{"key", "max_position_nmi"}, {"label", "max position error, no noise"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "monte_carlo_position_nmi"}, {"label", "max position error with noise, mean"}, {"unit", "nmi"}, {"better", "lower"}},
      {{"key", "monte_carlo_position_sd_nmi"}, {"label", "… its spread (1σ over seeds)"}, {"unit", "nmi"}, {"better", "none"}},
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
    row["calibration_error"] = at_or_null(R.get("calibration/" + n), {"worst_error_percent"});
    const Json* nav = R.get("navigation/" + n);
    row["max_abs_dv_e_mps"] = nav ? Json(vE(*nav)) : Json(nullptr);
    row["max_abs_dv_n_mps"] = nav ? Json(vN(*nav)) : Json(nullptr);
    row["max_position_nmi"] = nav ? Json(pos(*nav)) : Json(nullptr);
    std::vector<double> mc;
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (r.result && id.rfind("monte_carlo/" + n + "/", 0) == 0) mc.push_back(pos(*r.result));
    }
    const Moments m = moments(mc);
    row["monte_carlo_position_nmi"] = mc.empty() ? Json(nullptr) : Json(m.mean);
    row["monte_carlo_position_sd_nmi"] = mc.empty() ? Json(nullptr) : Json(m.sd);
    rows.push_back(row);
  }
  out["summary"] = {{"columns", cols}, {"rows", rows},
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
  {  // Table 7: the paper's estimates beside rinskit's, by parameter name
    Json t7 = {{"title", "Table 7: self-calibration, actual values and estimates"}, {"paper", paper["table7"]}};
    const Json* c = R.get("calibration/cal18");
    const Json* f = R.get("calibration/fan48");
    t7["status"] = (c || f) ? "done" : R.planned("calibration/fan48") ? "failed" : "not planned";
    t7["message"] = (c || f) ? "" : R.error("calibration/fan48");
    auto find = [](const Json* r, const std::string& name) -> Json {
      if (r == nullptr) return nullptr;
      for (const auto& p : (*r)["parameters"])
        if (p["name"] == name) return p;
      return nullptr;
    };
    Json rws = Json::array();
    const Json& p7 = paper["table7"];
    for (size_t i = 0; i < p7["parameters"].size(); ++i) {
      const std::string name = p7["parameters"][i].get<std::string>();
      const Json a = find(c, name), b = find(f, name);
      rws.push_back({name, p7["units"][i], p7["actual"][i], a.is_null() ? Json(nullptr) : a["truth"], p7["cal18"][i],
                     a.is_null() ? Json(nullptr) : a["estimate"], a.is_null() ? Json(nullptr) : a["sigma"],
                     p7["fan48"][i], b.is_null() ? Json(nullptr) : b["estimate"],
                     b.is_null() ? Json(nullptr) : b["sigma"]});
    }
    t7["columns"] = {"parameter", "unit", "paper actual", "rinskit truth", "paper 18-seq", "cal18", "cal18 1σ",
                     "paper 48-seq", "fan48", "fan48 1σ"};
    t7["rows"] = rws;
    t7["note"] = "rinskit's truth is the error model's in the filter's form (gyro triad as the frame, NOTES.md)";
    tables["table7"] = t7;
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
        const rotation::Scheme s = rotation::with_timing(io::load_scheme(r.spec["run"]["scheme"].get<std::string>()),
                                                         rotation::TimingOverride{std::nullopt, std::nullopt, d});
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
    std::map<std::string, std::vector<const Json*>> by_scheme;
    std::vector<std::string> order;
    for (const auto& r : records) {
      const std::string id = r.spec["id"].get<std::string>();
      if (id.rfind("monte_carlo/", 0) != 0) continue;
      const std::string scheme = id.substr(12, id.find('/', 12) - 12);
      if (!by_scheme.count(scheme)) order.push_back(scheme);
      by_scheme[scheme].push_back(r.result ? &*r.result : nullptr);
    }
    Json rws = Json::array();
    for (const std::string& s : order) {
      std::vector<double> e, n, p;
      std::size_t failed = 0;
      for (const Json* j : by_scheme[s]) {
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
  out["sections"] = sections;

  // ---- Every job, its spec and its result (the report's figures read the series here). ----
  Json jobs = Json::array();
  for (const auto& r : records) {
    Json j = {{"id", r.spec["id"]}, {"type", r.spec["type"]}};
    const bool unavailable = !r.result && r.error.find("not available yet") != std::string::npos;
    j["status"] = r.result ? "done" : unavailable ? "unavailable" : "failed";
    if (!r.error.empty()) j["error"] = r.error;
    j["spec"] = r.spec;
    j["result"] = r.result ? *r.result : Json(nullptr);
    jobs.push_back(j);
  }
  out["jobs"] = jobs;
  return out;
}

namespace {

void write_csv(const fs::path& path, const Json& series) {
  // series: {name: [values...]} of equal lengths.
  std::vector<std::string> names;
  size_t n = 0;
  for (const auto& [k, v] : series.items())
    if (v.is_array()) {
      names.push_back(k);
      n = std::max(n, v.size());
    }
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) text += (i ? "," : "") + names[i];
  text += "\n";
  for (size_t r = 0; r < n; ++r) {
    for (size_t i = 0; i < names.size(); ++i) {
      const Json& col = series[names[i]];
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
