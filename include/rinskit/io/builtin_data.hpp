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
/// Names of the built-ins of one kind, sorted.
std::vector<std::string> builtin_names(std::string_view kind);

/// A named built-in or a file, read whole: its text and the origin to name in messages
/// ("builtin:NAME" or the path).
struct NamedText {
  std::string text;
  std::string origin;
};
/// @param what  the kind in words for the error ("scheme", "error model").
/// @throws InputError if it is neither a built-in of `kind` nor a readable file; the message
///         lists the built-ins.
NamedText builtin_or_file(std::string_view kind, const std::string& name_or_path, std::string_view what);

}  // namespace rinskit::io
