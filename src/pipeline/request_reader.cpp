#include "rinskit/pipeline/request_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {

std::string RequestReader::field(const std::string& key) const {
  const std::string full = prefix + key;
  if (name) {
    if (const std::string mapped = name(full); mapped != full) return mapped;
    if (const std::string bare = name(key); bare != key) return bare;
  }
  return full;
}

void RequestReader::fail(const std::string& key, const std::string& what) const {
  throw io::InputError(origin, 0, field(key), what);
}

double RequestReader::number(const char* key, double fallback) const {
  if (!has(key)) return fallback;
  const Json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "expected a finite number");
  return v.get<double>();
}

int RequestReader::whole(const char* key, int fallback, int lo, int hi) const {
  const double v = number(key, fallback);
  if (v != std::floor(v) || v < lo || v > hi) fail(key, fmt::format("expected a whole number from {} to {}", lo, hi));
  return static_cast<int>(v);
}

std::string RequestReader::string(const char* key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  if (!j.at(key).is_string()) fail(key, "expected a string");
  return j.at(key).get<std::string>();
}

bool RequestReader::boolean(const char* key, bool fallback) const {
  if (!has(key)) return fallback;
  if (!j.at(key).is_boolean()) fail(key, "expected true or false");
  return j.at(key).get<bool>();
}

double RequestReader::positive(const char* key, double fallback) const {
  const double v = number(key, fallback);
  if (!(v > 0)) fail(key, fmt::format("must be positive, got {}", v));
  return v;
}

double RequestReader::at_least_zero(const char* key, double fallback) const {
  const double v = number(key, fallback);
  if (!(v >= 0)) fail(key, fmt::format("must be >= 0, got {}", v));
  return v;
}

void RequestReader::only(std::initializer_list<const char*> keys, const std::string& what, bool study_keys) const {
  if (!j.is_object()) throw io::InputError(origin, 0, prefix, "expected an object (" + what + ")");
  for (const auto& [k, v] : j.items()) {
    bool known = study_keys && (k == "id" || k == "type");
    for (const char* c : keys) known = known || k == c;
    if (!known) fail(k, "unknown field of " + what);
  }
}

RequestReader RequestReader::object(const char* key, std::initializer_list<const char*> allowed) const {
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

earth::Geodetic site_from(const RequestReader& r, const earth::Geodetic& fallback) {
  const RequestReader site = r.object("site", {"latitude_deg", "longitude_deg", "height_m"});
  earth::Geodetic g = fallback;
  g.lat = site.number("latitude_deg", fallback.lat / units::deg) * units::deg;
  g.lon = site.number("longitude_deg", fallback.lon / units::deg) * units::deg;
  g.h = site.number("height_m", fallback.h);
  if (!(std::abs(g.lat) <= 90.0 * units::deg)) site.fail("latitude_deg", "must be within -90..90 deg");
  if (!(std::abs(g.h) <= 1e5)) site.fail("height_m", "must be within ±100 km");
  return g;
}

std::optional<io::InputError> as_request_error(const io::InputError& e, const std::string& origin,
                                               const FieldName& name,
                                               const std::function<std::string(const std::string&)>& key_of) {
  const std::string& file = e.file();
  if (file.size() < 8 || file.compare(file.size() - 8, 8, " options") != 0 || e.field().empty()) return std::nullopt;
  const std::string what = e.what();
  const std::string tag = "field '" + e.field() + "': ";
  const auto at = what.find(tag);
  const std::string key = key_of ? key_of(e.field()) : e.field();
  return io::InputError(origin, 0, name ? name(key) : key, at == std::string::npos ? what : what.substr(at + tag.size()));
}

Json site_json(const earth::Geodetic& g) {
  return {{"latitude_deg", g.lat / units::deg}, {"longitude_deg", g.lon / units::deg}, {"height_m", g.h}};
}

}  // namespace rinskit::pipeline
