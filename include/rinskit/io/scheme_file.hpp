#pragma once
/// @file
/// Scheme files (TOML, docs/scheme-file.md) and the built-in library of schemes.
#include <string>
#include <vector>

#include "rinskit/io/toml_util.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::io {

/// Parse scheme text. `origin` names the file in error messages.
/// @throws InputError naming the file, line and field, and what was expected.
rotation::Scheme parse_scheme(const std::string& text, const std::string& origin);
/// The [turntable] table of a scheme file (gimbal axes, initial attitude, limits), also read by
/// search files; `prefix` names its fields in messages ("turntable."). Keys are not checked here.
/// @throws InputError naming the file, line and field.
rotation::Turntable parse_turntable(const TomlDoc& doc, const toml::table& t, const std::string& prefix);
/// Load a built-in scheme by name, or else a scheme file by path.
/// @throws InputError if neither exists or the file is invalid.
rotation::Scheme load_scheme(const std::string& name_or_path);
/// Names of the built-in schemes.
std::vector<std::string> builtin_scheme_names();
/// The file text of a built-in scheme (what `rinskit scheme dump` prints), or of a file.
std::string scheme_text(const std::string& name_or_path);

/// Read a whole text file. @throws InputError if it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace rinskit::io
