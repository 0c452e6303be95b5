#pragma once
/// @file
/// Reading TOML documents with messages that name file, line and field. Used by every
/// rinskit file format built on TOML (schemes, error models, run configurations).
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>

#include "rinskit/io/quantity.hpp"

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace rinskit::io {

/// `s` as a TOML basic string, quotes included, with every character TOML requires escaped
/// (quotes, backslashes, control characters): what a writer puts after `key = `. Written by
/// toml++'s own formatter, so what it writes is what the parser reads back.
std::string toml_string(const std::string& s);

/// A parsed TOML document and its origin (file name for messages).
class TomlDoc {
 public:
  /// @throws InputError with the parser's line and message.
  TomlDoc(const std::string& text, std::string origin);
  ~TomlDoc();
  TomlDoc(const TomlDoc&) = delete;
  TomlDoc& operator=(const TomlDoc&) = delete;

  const toml::table& root() const;
  const std::string& origin() const { return origin_; }

  /// Reject keys not in `allowed` (typos must not pass silently).
  void check_keys(const toml::table& t, std::initializer_list<const char*> allowed,
                  const std::string& prefix) const;
  const toml::table* get_table(const toml::table& t, const char* key, const std::string& prefix) const;
  std::string get_string(const toml::table& t, const char* key, const std::string& prefix,
                         const std::string& fallback) const;
  std::string require_string(const toml::table& t, const char* key, const std::string& prefix) const;
  /// A quantity written as a string with a unit ("9 deg/s"); a bare number is an error.
  double get_quantity(const toml::table& t, const char* key, const std::string& prefix, Dimension dim,
                      double fallback) const;
  double require_quantity(const toml::table& t, const char* key, const std::string& prefix,
                          Dimension dim) const;
  std::optional<double> find_quantity(const toml::table& t, const char* key, const std::string& prefix,
                                      Dimension dim) const;
  int get_int(const toml::table& t, const char* key, const std::string& prefix, int fallback) const;
  double get_number(const toml::table& t, const char* key, const std::string& prefix, double fallback) const;
  bool get_bool(const toml::table& t, const char* key, const std::string& prefix, bool fallback) const;

  /// Line of t[key] (or of t itself if key is absent), 0 if unknown.
  int line_of(const toml::table& t, const char* key) const;
  [[noreturn]] void fail(const toml::table& t, const char* key, const std::string& prefix,
                         const std::string& message) const;
  [[noreturn]] void fail_at(const toml::node& n, const std::string& field, const std::string& message) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string origin_;
};

}  // namespace rinskit::io
