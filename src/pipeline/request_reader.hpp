#pragma once
// Fields of a request's JSON form (the observability and re-calibration requests), with errors
// that name the origin and the caller's spelling of the key (FieldName). Private to the pipeline.
#include <fmt/format.h>

#include <cmath>
#include <initializer_list>
#include <string>

#include "rinskit/io/errors.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"

namespace rinskit::pipeline::detail {

struct RequestReader {
  const Json& j;
  const std::string& origin;
  const FieldName& name;
  std::string prefix;  // "site." for a nested object's keys when no FieldName maps them

  std::string field(const std::string& key) const {
    const std::string full = prefix + key;
    if (name) {
      const std::string mapped = name(full);
      if (mapped != full) return mapped;
      const std::string bare = name(key);
      if (bare != key) return bare;
    }
    return full;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw io::InputError(origin, 0, field(key), what);
  }
  bool has(const char* key) const { return j.contains(key) && !j.at(key).is_null(); }
  double number(const char* key, double fallback) const {
    if (!has(key)) return fallback;
    const Json& v = j.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "expected a finite number");
    return v.get<double>();
  }
  double positive(const char* key, double fallback) const {
    const double v = number(key, fallback);
    if (!(v > 0)) fail(key, fmt::format("must be positive, got {}", v));
    return v;
  }
  double at_least_zero(const char* key, double fallback) const {
    const double v = number(key, fallback);
    if (!(v >= 0)) fail(key, fmt::format("must be >= 0, got {}", v));
    return v;
  }
  /// A whole number in [lo, hi].
  double whole(const char* key, double fallback, double lo, double hi) const {
    const double v = number(key, fallback);
    if (v != std::floor(v) || v < lo || v > hi) fail(key, fmt::format("expected a whole number from {} to {}, got {}", lo, hi, v));
    return v;
  }
  std::string string(const char* key, const std::string& fallback) const {
    if (!has(key)) return fallback;
    if (!j.at(key).is_string()) fail(key, "expected a string");
    return j.at(key).get<std::string>();
  }
  bool boolean(const char* key, bool fallback) const {
    if (!has(key)) return fallback;
    if (!j.at(key).is_boolean()) fail(key, "expected true or false");
    return j.at(key).get<bool>();
  }
  /// The object under `key` (which must be one), its keys among `allowed`.
  RequestReader object(const char* key, std::initializer_list<const char*> allowed) const {
    const Json& o = j.at(key);
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    if (!o.is_object()) fail(key, fmt::format("expected an object {{{}}}", list));
    for (const auto& [k, v] : o.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || k == a;
      if (!known) fail(key, fmt::format("unknown key '{}' (expected {})", k, list));
    }
    return RequestReader{o, origin, name, prefix + key + "."};
  }
  /// Every key of the object among `allowed` (plus "id" and "type", a study job's).
  void only(std::initializer_list<const char*> allowed, const char* what) const {
    for (const auto& [k, v] : j.items()) {
      bool known = k == "id" || k == "type";
      for (const char* a : allowed) known = known || k == a;
      if (!known) fail(k, fmt::format("unknown field of {}", what));
    }
  }
};

}  // namespace rinskit::pipeline::detail
