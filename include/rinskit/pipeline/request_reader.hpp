#pragma once
/// @file
/// Reading a request's JSON form (pipeline/*_request.hpp): typed fields whose errors name the
/// caller's spelling of the key (the command line's flag, Python's keyword), unknown keys
/// refused, the site object read once. Every request reads its fields through this.
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/pipeline/json.hpp"

namespace rinskit::pipeline {

/// How a caller's names for the request's keys read in messages (the command line maps
/// "max_passes" to "--passes"); empty: the key itself.
using FieldName = std::function<std::string(const std::string& key)>;

/// The fields of one JSON object of a request. A null value counts as absent.
/// Every accessor @throws io::InputError(origin, field(key), what).
struct RequestReader {
  const Json& j;
  const std::string& origin;
  const FieldName& name;
  std::string prefix = {};  ///< "site." for a nested object's keys (object()), in messages
  /// The key as the caller spells it: its full name ("site.latitude_deg") or, failing that,
  /// the bare key mapped by `name`; else the full name.
  std::string field(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  bool has(const char* key) const { return j.contains(key) && !j.at(key).is_null(); }
  /// A finite number, or fallback when absent.
  double number(const char* key, double fallback) const;
  /// A whole number in [lo, hi].
  int whole(const char* key, int fallback, int lo, int hi) const;
  std::string string(const char* key, const std::string& fallback) const;
  bool boolean(const char* key, bool fallback) const;
  /// A number > 0.
  double positive(const char* key, double fallback) const;
  /// A number >= 0.
  double at_least_zero(const char* key, double fallback) const;
  /// Refuse every key not in `keys` nor, with study_keys, "id" and "type" (a study job's):
  /// "unknown field of WHAT".
  void only(std::initializer_list<const char*> keys, const std::string& what, bool study_keys = true) const;
  /// The object under `key` (which must be one), its keys among `allowed`; its fields' messages
  /// name "key.member".
  RequestReader object(const char* key, std::initializer_list<const char*> allowed) const;
};

/// The request's "site" object {latitude_deg, longitude_deg, height_m}; an absent member keeps
/// the fallback's. @throws io::InputError for an unknown member or a value out of range.
earth::Geodetic site_from(const RequestReader& r, const earth::Geodetic& fallback);

/// The site as that object.
Json site_json(const earth::Geodetic& g);

/// An io::InputError about a library option (its origin ends in " options", e.g. "alignment
/// options", its field the member's name) as the request's: `origin`, and the field the key
/// key_of(member) as `name` spells it. Any other error: nullopt (rethrow it).
std::optional<io::InputError> as_request_error(const io::InputError& e, const std::string& origin,
                                               const FieldName& name,
                                               const std::function<std::string(const std::string&)>& key_of);

/// Run f, its library option errors renamed by as_request_error.
template <typename F>
auto naming_option_fields(const std::string& origin, const FieldName& name,
                          const std::function<std::string(const std::string&)>& key_of, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const io::InputError& e) {
    if (auto renamed = as_request_error(e, origin, name, key_of)) throw *renamed;
    throw;
  }
}

}  // namespace rinskit::pipeline
