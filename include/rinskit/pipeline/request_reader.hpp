#pragma once
/// @file
/// Reading a request's JSON form (pipeline/*_request.hpp): typed fields whose errors name the
/// caller's spelling of the key (the command line's flag, Python's keyword), unknown keys
/// refused, the site object read once. Every request reads its fields through this.
#include <functional>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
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
  std::string field(const std::string& key) const { return name ? name(key) : key; }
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
  double non_negative(const char* key, double fallback) const;
  /// Refuse every key not in `keys` ("unknown field of WHAT (SEE lists them)").
  void only(const std::vector<const char*>& keys, const std::string& what) const;
};

/// The request's "site" object {latitude_deg, longitude_deg, height_m}; an absent member keeps
/// the fallback's. @throws io::InputError for an unknown member or a value out of range.
earth::Geodetic site_from(const RequestReader& r, const earth::Geodetic& fallback);

/// The site as that object.
Json site_json(const earth::Geodetic& g);

}  // namespace rinskit::pipeline
