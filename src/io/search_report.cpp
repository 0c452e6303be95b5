#include "rinskit/io/search_report.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <nlohmann/json.hpp>

#include "rinskit/filter/state_layout.hpp"
#include "rinskit/io/documents.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/version.hpp"

namespace rinskit::io {
namespace {

using nlohmann::ordered_json;
using synthesis::Candidate;
using synthesis::Comparison;
using synthesis::Objective;

// A position reported when the SOM never reaches full rank (see the evaluator).
constexpr double kNever = 999.5;

std::string moves_text(const std::vector<synthesis::Move>& moves) {
  std::string s;
  for (const auto& m : moves) {
    if (!s.empty()) s += ' ';
    s += synthesis::to_string(m);
  }
  return s;
}

std::string cell(Objective o, double si) {
  const double v = objective_in_unit(o, si);
  if (std::isnan(v)) return "never";
  if (o == Objective::kFullRankPosition) return fmt::format("{:.0f}", v);
  return fmt::format("{:.4g}", v);
}

ordered_json objectives_json(const synthesis::Evaluation& ev) {
  ordered_json j = ordered_json::object();
  if (!ev.objectives_computed) return j;
  for (Objective o : synthesis::all_objectives()) {
    const double v = objective_in_unit(o, ev.objectives[o]);
    j[synthesis::objective_name(o)] = std::isnan(v) ? ordered_json(nullptr) : ordered_json(v);
  }
  const synthesis::Objectives& ob = ev.objectives;
  j["misalignment_peak_east_arcsec"] = ob.misalignment_peak_east / units::arcsec;
  j["misalignment_peak_north_arcsec"] = ob.misalignment_peak_north / units::arcsec;
  j["nav_max_abs_velocity_mps"] = {{"E", ob.nav_max_abs_dv.x()}, {"N", ob.nav_max_abs_dv.y()}};
  ordered_json robust = ordered_json::array();
  for (double p : ob.robust_positions) robust.push_back(p / units::nmi);
  j["robust_positions_nmi"] = robust;
  ordered_json ratio = ordered_json::object();
  for (int i = 0; i < synthesis::kNumSensorStates; ++i)
    ratio[std::string(filter::kStateNames[static_cast<size_t>(synthesis::kSensor + i)])] = ob.calibration_ratio(i);
  j["calibration_sigma_ratio"] = ratio;
  j["rank_by_position"] = ob.rank_by_position;
  return j;
}

ordered_json evaluation_json(const std::string& name, const std::vector<synthesis::Move>& moves,
                             const synthesis::Evaluation& ev, double fitness) {
  ordered_json j;
  j["name"] = name;
  j["sequences"] = moves.size();
  j["period_s"] = ev.period;
  j["feasible"] = ev.feasible;
  j["violations"] = ev.violations;
  j["fitness"] = fitness;
  j["cable_wrap_deg"] = {{"inner", ev.wrap_inner / units::deg}, {"outer", ev.wrap_outer / units::deg}};
  j["objectives"] = objectives_json(ev);
  j["moves"] = moves_text(moves);
  return j;
}

}  // namespace

const char* objective_unit(Objective o) {
  switch (o) {
    case Objective::kSawtoothMean:
    case Objective::kSawtoothPeak: return "g*T_S";
    case Objective::kMisalignmentPeak:
    case Objective::kMisalignmentNorth: return "arcsec";
    case Objective::kFullRankPosition: return "position";
    case Objective::kSomSigmaMin: return "SI";
    case Objective::kCalibrationMean:
    case Objective::kCalibrationWorst: return "ratio";
    case Objective::kNavPosition:
    case Objective::kRobustPosition: return "nmi";
  }
  return "";
}

double objective_in_unit(Objective o, double si) {
  switch (o) {
    case Objective::kMisalignmentPeak:
    case Objective::kMisalignmentNorth: return si / units::arcsec;
    case Objective::kNavPosition:
    case Objective::kRobustPosition: return si / units::nmi;
    case Objective::kFullRankPosition: return si > kNever ? std::numeric_limits<double>::quiet_NaN() : si;
    default: return si;
  }
}

std::string search_front_csv(const synthesis::SearchReport& rep, const synthesis::SearchSpec& spec) {
  std::string out = "rank,name,family,sequences,period_s,fitness";
  for (Objective o : synthesis::all_objectives())
    out += fmt::format(",{}_{}", synthesis::objective_name(o), objective_unit(o) == std::string("g*T_S") ? "gTs" : objective_unit(o));
  out += ",nav_max_dv_E_mps,nav_max_dv_N_mps";
  for (double d : spec.design.robust_dwells) out += fmt::format(",position_nmi_at_{:g}s", d);
  out += ",moves\n";
  auto row = [&](const std::string& rank, const std::string& name, const std::string& family,
                 const std::vector<synthesis::Move>& moves, const synthesis::Evaluation& ev, double fit) {
    out += fmt::format("{},{},\"{}\",{},{:.6g},{:.6g}", rank, name, family, moves.size(), ev.period, fit);
    for (Objective o : synthesis::all_objectives()) {
      const double v = objective_in_unit(o, ev.objectives[o]);
      out += std::isnan(v) ? std::string(",") : fmt::format(",{:.8g}", v);
    }
    out += fmt::format(",{:.6g},{:.6g}", ev.objectives.nav_max_abs_dv.x(), ev.objectives.nav_max_abs_dv.y());
    for (double p : ev.objectives.robust_positions) out += fmt::format(",{:.6g}", p / units::nmi);
    out += fmt::format(",{}\n", moves_text(moves));
  };
  int k = 0;
  for (const Candidate& c : rep.result.front) {
    ++k;
    row(std::to_string(k), fmt::format("front-{}", k), synthesis::to_string(c.structure), c.moves, c.eval, c.fitness);
  }
  for (const Comparison& c : rep.compare) row("-", c.name, "comparison", c.moves, c.eval, c.fitness);
  return out;
}

std::string search_report_json(const synthesis::SearchReport& rep, const synthesis::SearchSpec& spec) {
  const synthesis::DesignSpec& d = spec.design;
  const synthesis::SearchResult& r = rep.result;
  // The header pipeline::document() writes (this library is below the pipeline's).
  ordered_json j = {{"schema", schema_id(documents::kSchemeSearch)}, {"rinskit_version", kVersion}};
  j["command"] = "scheme search";
  j["search"] = spec.name;
  j["description"] = spec.description;
  ordered_json timing = {{"rate_deg_s", d.rate / units::deg},
                         {"acceleration_deg_s2", d.acceleration / units::deg},
                         {"dwell_s", d.dwell}};
  timing["robust_dwells_s"] = d.robust_dwells;
  j["timing"] = timing;
  j["latitude_deg"] = d.site.latitude / units::deg;
  j["errors"] = d.errors.name;
  j["navigation_duration_s"] = d.nav_duration;
  j["calibration_sequences"] = d.calibration_sequences;
  ordered_json used = ordered_json::array();
  for (Objective o : rep.objectives) used.push_back(synthesis::objective_name(o));
  j["objectives_used"] = used;
  ordered_json units_j = ordered_json::object();
  for (Objective o : synthesis::all_objectives()) units_j[synthesis::objective_name(o)] = objective_unit(o);
  j["objective_units"] = units_j;
  ordered_json target = ordered_json::object();
  for (Objective o : synthesis::all_objectives()) {
    const double v = objective_in_unit(o, rep.target[o]);
    target[synthesis::objective_name(o)] = std::isnan(v) ? ordered_json(nullptr) : ordered_json(v);
  }
  j["target"] = target;
  ordered_json fams = ordered_json::array();
  for (size_t i = 0; i < r.families.size(); ++i)
    fams.push_back({{"family", synthesis::to_string(r.families[i])}, {"method", i < r.methods.size() ? r.methods[i] : ""}});
  j["families"] = fams;
  j["evaluated"] = r.evaluated;
  j["feasible"] = r.feasible;
  j["violations"] = r.violations;
  j["threads"] = r.threads;
  j["wall_time_s"] = r.seconds;
  j["candidates_per_s"] = r.seconds > 0 ? static_cast<double>(r.evaluated) / r.seconds : 0.0;
  j["stopped"] = r.stopped;
  auto list = [](const std::vector<Comparison>& cs) {
    ordered_json a = ordered_json::array();
    for (const Comparison& c : cs) a.push_back(evaluation_json(c.name, c.moves, c.eval, c.fitness));
    return a;
  };
  j["reference"] = list(rep.reference);
  j["compare"] = list(rep.compare);
  auto candidates = [](const std::vector<Candidate>& cs, const std::string& prefix) {
    ordered_json a = ordered_json::array();
    int k = 0;
    for (const Candidate& c : cs) {
      ordered_json e = evaluation_json(fmt::format("{}-{}", prefix, ++k), c.moves, c.eval, c.fitness);
      e["family"] = synthesis::to_string(c.structure);
      a.push_back(e);
    }
    return a;
  };
  j["winners"] = candidates(rep.winners, "winner");
  j["best"] = candidates(r.best, "best");
  j["front"] = candidates(r.front, "front");
  return j.dump(2) + "\n";
}

std::string search_report_markdown(const synthesis::SearchReport& rep, const synthesis::SearchSpec& spec,
                                   const std::vector<std::string>& files) {
  const synthesis::DesignSpec& d = spec.design;
  const synthesis::SearchResult& r = rep.result;
  std::string out = fmt::format("# Scheme search `{}`\n\n", spec.name);
  if (!spec.description.empty()) out += spec.description + "\n\n";
  out += fmt::format("Timing {:g} deg/s, {:g} deg/s^2, {:g} s dwell; latitude {:g} deg; errors `{}`; "
                     "navigation {:g} h; calibration over {} sequences.\n\n",
                     d.rate / units::deg, d.acceleration / units::deg, d.dwell, d.site.latitude / units::deg,
                     d.errors.name, d.nav_duration / units::hour, d.calibration_sequences);
  out += fmt::format("{} candidates evaluated ({} feasible) in {:.1f} s on {} threads: {:.0f} candidates/s. "
                     "Pareto front: {} schemes. Better than or equal to the target on every objective used: {}.\n\n",
                     r.evaluated, r.feasible, r.seconds, r.threads,
                     r.seconds > 0 ? static_cast<double>(r.evaluated) / r.seconds : 0.0, r.front.size(), rep.winners.size());
  for (size_t i = 0; i < r.families.size(); ++i)
    out += fmt::format("- {}: {}\n", synthesis::to_string(r.families[i]), i < r.methods.size() ? r.methods[i] : "");
  if (!r.violations.empty()) {
    out += "\nConstraints broken by the infeasible candidates (a candidate can break several):";
    for (const auto& [what, n] : r.violations) out += fmt::format(" {} {};", what, n);
    out.back() = '.';
    out += "\n";
  }
  out += "\n";
  // Columns: the comparison schemes, then the best candidates (at most three).
  struct Col {
    std::string name;
    const synthesis::Evaluation* ev;
    double fitness;
  };
  std::vector<Col> cols;
  for (const Comparison& c : rep.compare) cols.push_back({fmt::format("`{}`", c.name), &c.eval, c.fitness});
  for (size_t k = 0; k < r.best.size() && k < 3; ++k)
    cols.push_back({k < files.size() ? fmt::format("`{}`", files[k]) : fmt::format("best-{}", k + 1), &r.best[k].eval,
                    r.best[k].fitness});
  out += "| objective | unit | used | target |";
  for (const Col& c : cols) out += fmt::format(" {} |", c.name);
  out += "\n|---|---|---|---|";
  for (size_t i = 0; i < cols.size(); ++i) out += "---|";
  out += "\n";
  for (Objective o : synthesis::all_objectives()) {
    const bool used = std::find(rep.objectives.begin(), rep.objectives.end(), o) != rep.objectives.end();
    out += fmt::format("| {} | {} | {} | {} |", synthesis::objective_name(o), objective_unit(o), used ? "yes" : "no",
                       cell(o, rep.target[o]));
    for (const Col& c : cols) out += fmt::format(" {} |", cell(o, c.ev->objectives[o]));
    out += "\n";
  }
  out += "| period | s | | |";
  for (const Col& c : cols) out += fmt::format(" {:.0f} |", c.ev->period);
  out += "\n| principles | | | |";
  for (const Col& c : cols) {
    std::string failed;
    for (size_t i = 0; i < 6; ++i)
      if (!c.ev->principles[i]) failed += fmt::format("{}2.2.{}", failed.empty() ? "" : " ", i + 1);
    out += fmt::format(" {} |", failed.empty() ? std::string("all six") : fmt::format("fails {}", failed));
  }
  out += "\n| fitness | | | |";
  for (const Col& c : cols) out += fmt::format(" {:+.3f} |", c.fitness);
  out += "\n";
  if (!d.robust_dwells.empty()) {
    out += "\nMax horizontal position error [nmi] over the navigation run at each dwell:\n\n| dwell [s] |";
    for (const Col& c : cols) out += fmt::format(" {} |", c.name);
    out += "\n|---|";
    for (size_t i = 0; i < cols.size(); ++i) out += "---|";
    out += fmt::format("\n| {:g} |", d.dwell);
    for (const Col& c : cols) out += fmt::format(" {:.4g} |", c.ev->objectives[Objective::kNavPosition] / units::nmi);
    out += "\n";
    for (size_t k = 0; k < d.robust_dwells.size(); ++k) {
      out += fmt::format("| {:g} |", d.robust_dwells[k]);
      for (const Col& c : cols)
        out += fmt::format(" {:.4g} |", k < c.ev->objectives.robust_positions.size()
                                              ? c.ev->objectives.robust_positions[k] / units::nmi
                                              : std::numeric_limits<double>::quiet_NaN());
      out += "\n";
    }
  }
  for (size_t k = 0; k < r.best.size() && k < 3; ++k)
    out += fmt::format("\n{} ({}): {}\n", k < files.size() ? files[k] : fmt::format("best-{}", k + 1),
                       synthesis::to_string(r.best[k].structure), moves_text(r.best[k].moves));
  return out;
}

}  // namespace rinskit::io
