#include <filesystem>
#include <fmt/format.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"

namespace rinskit::io {

std::vector<std::string> builtin_names(std::string_view kind) {
  std::vector<std::string> out;
  for (const auto& f : builtin_files())
    if (f.kind == kind) out.emplace_back(f.name);
  return out;
}

NamedText builtin_or_file(std::string_view kind, const std::string& name_or_path, std::string_view what) {
  if (const BuiltinFile* f = find_builtin(kind, name_or_path)) return {std::string(f->text), "builtin:" + name_or_path};
  if (!std::filesystem::exists(name_or_path)) {
    std::string names;
    for (const auto& n : builtin_names(kind)) names += (names.empty() ? "" : ", ") + n;
    throw InputError(name_or_path, 0, "", fmt::format("no such built-in {} or file (built-ins: {})", what, names));
  }
  return {read_text_file(name_or_path), name_or_path};
}

}  // namespace rinskit::io
