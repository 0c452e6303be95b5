#include "rinskit/io/toml_util.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "rinskit/io/errors.hpp"

namespace rinskit::io {

std::string toml_string(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

struct TomlDoc::Impl {
  toml::table table;
};

TomlDoc::TomlDoc(const std::string& text, std::string origin) : impl_(std::make_unique<Impl>()), origin_(std::move(origin)) {
  try {
    impl_->table = toml::parse(text, origin_);
  } catch (const toml::parse_error& e) {
    throw InputError(origin_, static_cast<int>(e.source().begin.line), "",
                     fmt::format("not valid TOML: {}", e.description()));
  }
}

TomlDoc::~TomlDoc() = default;

const toml::table& TomlDoc::root() const { return impl_->table; }

int TomlDoc::line_of(const toml::table& t, const char* key) const {
  if (const toml::node* n = t.get(key)) return static_cast<int>(n->source().begin.line);
  return static_cast<int>(t.source().begin.line);
}

void TomlDoc::fail(const toml::table& t, const char* key, const std::string& prefix,
                   const std::string& message) const {
  throw InputError(origin_, line_of(t, key), prefix + key, message);
}

void TomlDoc::fail_at(const toml::node& n, const std::string& field, const std::string& message) const {
  throw InputError(origin_, static_cast<int>(n.source().begin.line), field, message);
}

void TomlDoc::check_keys(const toml::table& t, std::initializer_list<const char*> allowed,
                         const std::string& prefix) const {
  for (const auto& [k, v] : t) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || k.str() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError(origin_, static_cast<int>(v.source().begin.line), prefix + std::string(k.str()),
                       fmt::format("unknown key; expected one of: {}", list));
    }
  }
}

const toml::table* TomlDoc::get_table(const toml::table& t, const char* key, const std::string& prefix) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) fail(t, key, prefix, "expected a table");
  return n->as_table();
}

std::string TomlDoc::get_string(const toml::table& t, const char* key, const std::string& prefix,
                                const std::string& fallback) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  if (!n->is_string()) fail(t, key, prefix, "expected a string in quotes");
  return std::string(n->as_string()->get());
}

std::string TomlDoc::require_string(const toml::table& t, const char* key, const std::string& prefix) const {
  if (!t.contains(key)) fail(t, key, prefix, "missing; this field is required");
  return get_string(t, key, prefix, "");
}

std::optional<double> TomlDoc::find_quantity(const toml::table& t, const char* key, const std::string& prefix,
                                             Dimension dim) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return std::nullopt;
  if (n->is_number()) {
    fail(t, key, prefix,
         fmt::format("a bare number has no unit: write it as a string with a unit of {} ({}), "
                     "e.g. \"{} {}\"",
                     dimension_name(dim), accepted_units(dim), n->value<double>().value_or(0.0),
                     accepted_units(dim).substr(0, accepted_units(dim).find(','))));
  }
  if (!n->is_string()) fail(t, key, prefix, fmt::format("expected a quantity with a unit of {} ({})",
                                                         dimension_name(dim), accepted_units(dim)));
  try {
    return parse_quantity(n->as_string()->get(), dim);
  } catch (const QuantityError& e) {
    fail(t, key, prefix, e.what());
  }
}

double TomlDoc::get_quantity(const toml::table& t, const char* key, const std::string& prefix, Dimension dim,
                             double fallback) const {
  return find_quantity(t, key, prefix, dim).value_or(fallback);
}

double TomlDoc::require_quantity(const toml::table& t, const char* key, const std::string& prefix,
                                 Dimension dim) const {
  if (!t.contains(key))
    fail(t, key, prefix, fmt::format("missing; expected a quantity with a unit of {} ({})",
                                     dimension_name(dim), accepted_units(dim)));
  return *find_quantity(t, key, prefix, dim);
}

int TomlDoc::get_int(const toml::table& t, const char* key, const std::string& prefix, int fallback) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  if (!n->is_integer()) fail(t, key, prefix, "expected a whole number");
  const std::int64_t v = n->as_integer()->get();
  // A value beyond int would wrap silently (4294967297 → 1).
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    fail(t, key, prefix, fmt::format("{} is out of range for a whole number here", v));
  return static_cast<int>(v);
}

double TomlDoc::get_number(const toml::table& t, const char* key, const std::string& prefix,
                           double fallback) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  if (!n->is_number()) fail(t, key, prefix, "expected a number");
  const double v = n->value<double>().value_or(0.0);
  if (!std::isfinite(v)) fail(t, key, prefix, "expected a finite number");
  return v;
}

bool TomlDoc::get_bool(const toml::table& t, const char* key, const std::string& prefix, bool fallback) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  if (!n->is_boolean()) fail(t, key, prefix, "expected true or false");
  return n->as_boolean()->get();
}

}  // namespace rinskit::io
