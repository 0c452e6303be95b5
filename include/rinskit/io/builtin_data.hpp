#pragma once
/// @file
/// Built-in scheme and error-model files, embedded from data/ at build time.
#include <string>
#include <string_view>
#include <vector>

namespace rinskit::io {

/// A built-in file: its kind ("schemes" or "errors"), name (file stem) and text.
struct BuiltinFile {
  std::string_view kind;
  std::string_view name;
  std::string_view text;
};

/// All built-in files, sorted by kind, then name.
const std::vector<BuiltinFile>& builtin_files();
/// The text of a built-in, or nullptr if there is none of that kind and name.
const BuiltinFile* find_builtin(std::string_view kind, std::string_view name);

}  // namespace rinskit::io
