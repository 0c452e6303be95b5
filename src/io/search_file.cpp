#include "rinskit/io/search_file.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/toml_util.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {

using synthesis::Objective;

// A file named relative to the search file's folder; built-in names stay as they are.
std::string relative_to(const std::string& origin, const std::string& name, std::string_view kind) {
  if (find_builtin(kind, name) != nullptr || origin.rfind("builtin:", 0) == 0) return name;
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  return (std::filesystem::path(origin).parent_path() / p).string();
}

class SearchReader {
 public:
  SearchReader(const TomlDoc& doc) : doc_(doc) {}

  const toml::array* array(const toml::table& t, const char* key, const std::string& prefix) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_array()) doc_.fail(t, key, prefix, "expected an array [ ... ]");
    return n->as_array();
  }

  std::vector<std::string> strings(const toml::table& t, const char* key, const std::string& prefix) const {
    std::vector<std::string> out;
    if (const toml::array* a = array(t, key, prefix)) {
      for (size_t i = 0; i < a->size(); ++i) {
        const toml::node& n = *a->get(i);
        if (!n.is_string()) doc_.fail_at(n, fmt::format("{}{}[{}]", prefix, key, i), "expected a string in quotes");
        out.emplace_back(n.as_string()->get());
      }
    }
    return out;
  }

  std::vector<int> ints(const toml::table& t, const char* key, const std::string& prefix, int min) const {
    std::vector<int> out;
    if (const toml::array* a = array(t, key, prefix)) {
      for (size_t i = 0; i < a->size(); ++i) {
        const toml::node& n = *a->get(i);
        const std::string field = fmt::format("{}{}[{}]", prefix, key, i);
        if (!n.is_integer()) doc_.fail_at(n, field, "expected a whole number");
        const long v = n.as_integer()->get();
        if (v < min || v > 100000) doc_.fail_at(n, field, fmt::format("expected a whole number of at least {}", min));
        out.push_back(static_cast<int>(v));
      }
    }
    return out;
  }

  std::vector<double> quantities(const toml::table& t, const char* key, const std::string& prefix,
                                 Dimension dim) const {
    std::vector<double> out;
    if (const toml::array* a = array(t, key, prefix)) {
      for (size_t i = 0; i < a->size(); ++i) {
        const toml::node& n = *a->get(i);
        const std::string field = fmt::format("{}{}[{}]", prefix, key, i);
        if (!n.is_string())
          doc_.fail_at(n, field, fmt::format("expected a string with a unit of {} ({})", dimension_name(dim),
                                             accepted_units(dim)));
        try {
          out.push_back(parse_quantity(n.as_string()->get(), dim));
        } catch (const QuantityError& e) {
          doc_.fail_at(n, field, e.what());
        }
      }
    }
    return out;
  }

  int positive_int(const toml::table& t, const char* key, const std::string& prefix, int fallback, int min) const {
    const int v = doc_.get_int(t, key, prefix, fallback);
    if (v < min) doc_.fail(t, key, prefix, fmt::format("expected a whole number of at least {}", min));
    return v;
  }

  double positive(const toml::table& t, const char* key, const std::string& prefix, Dimension dim,
                  double fallback) const {
    const double v = doc_.get_quantity(t, key, prefix, dim, fallback);
    if (!(v > 0.0) || !std::isfinite(v)) doc_.fail(t, key, prefix, "expected a positive, finite value");
    return v;
  }

 private:
  const TomlDoc& doc_;
};

}  // namespace

synthesis::SearchSpec parse_search(const std::string& text, const std::string& origin) {
  TomlDoc doc(text, origin);
  const SearchReader rd(doc);
  const toml::table& root = doc.root();
  doc.check_keys(root,
                 {"name", "description", "turntable", "timing", "site", "errors", "space", "constraints",
                  "objectives", "search"},
                 "");
  synthesis::SearchSpec spec;
  spec.name = doc.get_string(root, "name", "", std::filesystem::path(origin).stem().string());
  spec.description = doc.get_string(root, "description", "", "");
  synthesis::DesignSpec& d = spec.design;

  if (const toml::table* t = doc.get_table(root, "turntable", "")) {
    doc.check_keys(*t, {"inner_axis", "outer_axis", "initial_attitude", "max_rate", "max_acceleration", "cable_wrap"},
                   "turntable.");
    d.turntable = parse_turntable(doc, *t, "turntable.");
    if (t->contains("cable_wrap")) d.constraints.cable_wrap = rd.positive(*t, "cable_wrap", "turntable.", Dimension::kAngle, 0.0);
  }

  if (const toml::table* t = doc.get_table(root, "timing", "")) {
    doc.check_keys(*t, {"rate", "acceleration", "dwell", "robust_dwells"}, "timing.");
    d.rate = rd.positive(*t, "rate", "timing.", Dimension::kAngularRate, d.rate);
    d.acceleration = rd.positive(*t, "acceleration", "timing.", Dimension::kAngularAcceleration, d.acceleration);
    d.dwell = rd.positive(*t, "dwell", "timing.", Dimension::kTime, d.dwell);
    d.robust_dwells = rd.quantities(*t, "robust_dwells", "timing.", Dimension::kTime);
    for (size_t i = 0; i < d.robust_dwells.size(); ++i)
      if (!(d.robust_dwells[i] > 0.0))
        doc.fail(*t, "robust_dwells", "timing.", fmt::format("dwell {} must be positive", i + 1));
    if (d.rate > d.turntable.max_rate * (1 + 1e-12))
      doc.fail(*t, "rate", "timing.", fmt::format("{:.6g} deg/s exceeds the turntable's limit of {:.6g} deg/s",
                                                  d.rate / units::deg, d.turntable.max_rate / units::deg));
    if (d.acceleration > d.turntable.max_acceleration * (1 + 1e-12))
      doc.fail(*t, "acceleration", "timing.",
               fmt::format("{:.6g} deg/s^2 exceeds the turntable's limit of {:.6g} deg/s^2", d.acceleration / units::deg,
                           d.turntable.max_acceleration / units::deg));
  }

  d.site.latitude = 34.0 * units::deg;  // the modulation study's site
  if (const toml::table* t = doc.get_table(root, "site", "")) {
    doc.check_keys(*t, {"latitude", "height"}, "site.");
    d.site.latitude = doc.get_quantity(*t, "latitude", "site.", Dimension::kAngle, d.site.latitude);
    if (!(std::abs(d.site.latitude) < 90.0 * units::deg))
      doc.fail(*t, "latitude", "site.", "expected a latitude strictly between -90 and 90 deg");
    d.site.height = doc.get_quantity(*t, "height", "site.", Dimension::kLength, 0.0);
  }

  std::string errors = "fan2021-table6";
  std::vector<std::string> terms;
  if (const toml::table* t = doc.get_table(root, "errors", "")) {
    doc.check_keys(*t, {"model", "terms"}, "errors.");
    errors = doc.get_string(*t, "model", "errors.", errors);
    terms = rd.strings(*t, "terms", "errors.");
    try {
      d.errors = load_error_model(relative_to(origin, errors, "errors"));
    } catch (const InputError& e) {
      doc.fail(*t, "model", "errors.", e.what());
    }
    if (!terms.empty()) {
      imu::ErrorMask mask = 0;
      for (const std::string& name : terms) {
        try {
          mask |= parse_error_term(name);
        } catch (const InputError& e) {
          doc.fail(*t, "terms", "errors.", e.what());
        }
      }
      d.errors.mask &= mask;
    }
  } else {
    d.errors = load_error_model(errors);
  }

  synthesis::SearchSpace& sp = spec.space;
  if (const toml::table* t = doc.get_table(root, "space", "")) {
    doc.check_keys(*t, {"sequences", "pairs", "angles", "gimbals", "families"}, "space.");
    if (t->contains("sequences")) {
      sp.sequences = rd.ints(*t, "sequences", "space.", 2);
      for (int n : sp.sequences)
        if (n % 2 != 0) doc.fail(*t, "sequences", "space.", fmt::format("{} is odd: a path and its inverse make an even period", n));
      if (sp.sequences.empty()) doc.fail(*t, "sequences", "space.", "expected at least one period length");
    }
    sp.pairs = rd.ints(*t, "pairs", "space.", 1);
    if (t->contains("angles")) {
      sp.quarter_turns = sp.half_turns = false;
      for (double a : rd.quantities(*t, "angles", "space.", Dimension::kAngle)) {
        if (std::abs(a - 90.0 * units::deg) < 1e-9) sp.quarter_turns = true;
        else if (std::abs(a - 180.0 * units::deg) < 1e-9) sp.half_turns = true;
        else doc.fail(*t, "angles", "space.", fmt::format("expected \"90 deg\" or \"180 deg\", got {:.6g} deg", a / units::deg));
      }
      if (!sp.quarter_turns && !sp.half_turns) doc.fail(*t, "angles", "space.", "expected at least one angle");
    }
    if (t->contains("gimbals")) {
      sp.inner = sp.outer = false;
      for (const std::string& g : rd.strings(*t, "gimbals", "space.")) {
        if (g == "inner") sp.inner = true;
        else if (g == "outer") sp.outer = true;
        else doc.fail(*t, "gimbals", "space.", fmt::format("expected \"inner\" or \"outer\", got '{}'", g));
      }
      if (!sp.inner && !sp.outer) doc.fail(*t, "gimbals", "space.", "expected at least one gimbal");
    }
    if (t->contains("families")) {
      sp.free_paths = sp.mirrored_paths = false;
      for (const std::string& f : rd.strings(*t, "families", "space.")) {
        if (f == "free") sp.free_paths = true;
        else if (f == "mirrored") sp.mirrored_paths = true;
        else doc.fail(*t, "families", "space.", fmt::format("expected \"free\" or \"mirrored\", got '{}'", f));
      }
      if (!sp.free_paths && !sp.mirrored_paths) doc.fail(*t, "families", "space.", "expected at least one family");
    }
    try {
      synthesis::structures(sp);
    } catch (const std::invalid_argument& e) {
      doc.fail(*t, "pairs", "space.", e.what());
    }
  }

  if (const toml::table* t = doc.get_table(root, "constraints", "")) {
    doc.check_keys(*t, {"principles", "max_period", "max_robust_position"}, "constraints.");
    if (t->contains("principles")) {
      d.constraints.principles.fill(false);
      for (const std::string& p : rd.strings(*t, "principles", "constraints.")) {
        bool ok = false;
        for (int k = 1; k <= 6; ++k)
          if (p == fmt::format("2.2.{}", k)) d.constraints.principles[static_cast<size_t>(k - 1)] = ok = true;
        if (!ok) doc.fail(*t, "principles", "constraints.", fmt::format("expected principles 2.2.1 ... 2.2.6, got '{}'", p));
      }
    }
    if (t->contains("max_period")) d.constraints.max_period = rd.positive(*t, "max_period", "constraints.", Dimension::kTime, 0.0);
    if (t->contains("max_robust_position")) {
      d.constraints.max_robust_position =
          rd.positive(*t, "max_robust_position", "constraints.", Dimension::kLength, 0.0);
      if (d.robust_dwells.empty())
        doc.fail(*t, "max_robust_position", "constraints.", "needs timing.robust_dwells (the dwells it is checked at)");
    }
  }

  std::vector<std::string> reference = {"fan48"}, compare = {"fan48", "yuan16"};
  if (const toml::table* t = doc.get_table(root, "objectives", "")) {
    doc.check_keys(*t,
                   {"use", "reference", "compare", "navigation_duration", "dwell_sample", "calibration_sequences"},
                   "objectives.");
    for (const std::string& name : rd.strings(*t, "use", "objectives.")) {
      const std::optional<Objective> o = synthesis::parse_objective(name);
      if (!o) {
        std::string list;
        for (Objective x : synthesis::all_objectives()) {
          if (!list.empty()) list += ", ";
          list += synthesis::objective_name(x);
        }
        doc.fail(*t, "use", "objectives.", fmt::format("unknown objective '{}'; expected one of: {}", name, list));
      }
      spec.options.objectives.push_back(*o);
    }
    if (t->contains("reference")) reference = rd.strings(*t, "reference", "objectives.");
    if (t->contains("compare")) compare = rd.strings(*t, "compare", "objectives.");
    d.nav_duration = rd.positive(*t, "navigation_duration", "objectives.", Dimension::kTime, d.nav_duration);
    d.dwell_sample = rd.positive(*t, "dwell_sample", "objectives.", Dimension::kTime, d.dwell_sample);
    d.calibration_sequences = rd.positive_int(*t, "calibration_sequences", "objectives.", d.calibration_sequences, 1);
  }
  if (spec.options.objectives.empty())
    for (Objective o : synthesis::all_objectives())
      if (o != Objective::kRobustPosition || !d.robust_dwells.empty()) spec.options.objectives.push_back(o);
  for (Objective o : spec.options.objectives)
    if (o == Objective::kRobustPosition && d.robust_dwells.empty())
      throw InputError(origin, 0, "objectives.use", "robust_position needs timing.robust_dwells");
  if (reference.empty()) throw InputError(origin, 0, "objectives.reference", "expected at least one reference scheme");
  auto load = [&](const std::string& key, const std::vector<std::string>& names, std::vector<rotation::Scheme>* out) {
    for (const std::string& n : names) {
      try {
        out->push_back(load_scheme(relative_to(origin, n, "schemes")));
      } catch (const InputError& e) {
        const toml::table* t = doc.get_table(root, "objectives", "");
        throw InputError(origin, t ? doc.line_of(*t, key.c_str()) : 0, fmt::format("objectives.{}", key), e.what());
      }
    }
  };
  load("reference", reference, &spec.reference);
  load("compare", compare, &spec.compare);

  synthesis::SearchOptions& o = spec.options;
  if (const toml::table* t = doc.get_table(root, "search", "")) {
    doc.check_keys(*t, {"method", "max_exhaustive", "seed", "threads", "population", "offspring", "generations", "keep"},
                   "search.");
    const std::string m = doc.get_string(*t, "method", "search.", "auto");
    if (m == "auto") o.method = synthesis::SearchMethod::kAuto;
    else if (m == "exhaustive") o.method = synthesis::SearchMethod::kExhaustive;
    else if (m == "genetic") o.method = synthesis::SearchMethod::kGenetic;
    else doc.fail(*t, "method", "search.", fmt::format("expected auto, exhaustive or genetic, got '{}'", m));
    o.max_exhaustive = doc.get_number(*t, "max_exhaustive", "search.", o.max_exhaustive);
    if (o.max_exhaustive < 0) doc.fail(*t, "max_exhaustive", "search.", "expected a number of at least 0");
    const toml::node* seed = t->get("seed");
    if (seed != nullptr) {
      if (!seed->is_integer() || seed->as_integer()->get() < 0) doc.fail(*t, "seed", "search.", "expected a whole number >= 0");
      o.seed = static_cast<std::uint64_t>(seed->as_integer()->get());
    }
    o.threads = rd.positive_int(*t, "threads", "search.", o.threads, 0);
    o.population = rd.positive_int(*t, "population", "search.", o.population, 2);
    o.offspring = rd.positive_int(*t, "offspring", "search.", o.offspring, 1);
    o.generations = rd.positive_int(*t, "generations", "search.", o.generations, 0);
    o.keep = rd.positive_int(*t, "keep", "search.", o.keep, 1);
  }
  return spec;
}

namespace {

using Json = nlohmann::ordered_json;

Json json_of(const toml::node& n) {
  if (const toml::table* t = n.as_table()) {
    Json j = Json::object();
    for (const auto& [k, v] : *t) j[std::string(k.str())] = json_of(v);
    return j;
  }
  if (const toml::array* a = n.as_array()) {
    Json j = Json::array();
    for (const toml::node& v : *a) j.push_back(json_of(v));
    return j;
  }
  if (const auto* v = n.as_string()) return v->get();
  if (const auto* v = n.as_integer()) return v->get();
  if (const auto* v = n.as_floating_point()) return v->get();
  if (const auto* v = n.as_boolean()) return v->get();
  return nullptr;  // dates and times: no search key takes one, and the parser names the key
}

// A JSON value as TOML; `field` names it in errors (a null or a number too large for TOML).
void toml_of(const Json& j, const std::string& origin, const std::string& field, toml::table* into,
             const std::string& key);

toml::array toml_array(const Json& j, const std::string& origin, const std::string& field) {
  toml::array a;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const Json& v = j[i];
    const std::string f = fmt::format("{}[{}]", field, i);
    if (v.is_string()) a.push_back(v.get<std::string>());
    else if (v.is_boolean()) a.push_back(v.get<bool>());
    else if (v.is_number_integer()) a.push_back(v.get<std::int64_t>());
    else if (v.is_number()) a.push_back(v.get<double>());
    else throw InputError(origin, 0, f, "expected a string, a number or true/false");
  }
  return a;
}

void toml_of(const Json& j, const std::string& origin, const std::string& field, toml::table* into,
             const std::string& key) {
  if (j.is_object()) {
    toml::table t;
    for (const auto& [k, v] : j.items()) toml_of(v, origin, field.empty() ? k : field + "." + k, &t, k);
    into->insert_or_assign(key, std::move(t));
  } else if (j.is_array()) {
    into->insert_or_assign(key, toml_array(j, origin, field));
  } else if (j.is_string()) {
    into->insert_or_assign(key, j.get<std::string>());
  } else if (j.is_boolean()) {
    into->insert_or_assign(key, j.get<bool>());
  } else if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    throw InputError(origin, 0, field, "a whole number too large");
  } else if (j.is_number_integer()) {
    into->insert_or_assign(key, j.get<std::int64_t>());
  } else if (j.is_number()) {
    into->insert_or_assign(key, j.get<double>());
  } else {
    throw InputError(origin, 0, field, "expected a value, not null");
  }
}

}  // namespace

Json search_json(const std::string& text, const std::string& origin) {
  parse_search(text, origin);  // its checks: a form is only written for a valid search
  const TomlDoc doc(text, origin);
  return json_of(doc.root());
}

std::string search_json_text(const Json& j, const std::string& origin) {
  if (!j.is_object()) throw InputError(origin, 0, "", "expected an object (the search request)");
  toml::table root;
  for (const auto& [k, v] : j.items()) toml_of(v, origin, k, &root, k);
  std::ostringstream out;
  out << root;
  return out.str() + "\n";
}

synthesis::SearchSpec parse_search_json(const Json& j, const std::string& origin) {
  try {
    return parse_search(search_json_text(j, origin), origin);
  } catch (const InputError& e) {
    // The line is the generated text's, not the JSON's: the field says where.
    const std::string what = e.what();
    const std::string tag = e.field().empty() ? std::string(": ") : "field '" + e.field() + "': ";
    const auto at = e.field().empty() ? what.find(": ", e.file().size()) : what.find(tag);
    throw InputError(e.file(), 0, e.field(), at == std::string::npos ? what : what.substr(at + tag.size()));
  }
}

std::vector<std::string> builtin_search_names() { return builtin_names("searches"); }

std::string search_text(const std::string& name_or_path) {
  return builtin_or_file("searches", name_or_path, "search").text;
}

synthesis::SearchSpec load_search(const std::string& name_or_path) {
  const NamedText t = builtin_or_file("searches", name_or_path, "search");
  if (std::filesystem::path(t.origin).extension() == ".json") {
    // The search request's JSON form (search_json).
    Json j;
    try {
      j = Json::parse(t.text);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(t.origin, 0, "", fmt::format("not valid JSON: {}", e.what()));
    }
    return parse_search_json(j, t.origin);
  }
  return parse_search(t.text, t.origin);
}

}  // namespace rinskit::io
