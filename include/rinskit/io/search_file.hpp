#pragma once
/// @file
/// Search files (TOML, docs/synthesis.md "The search file"): the turntable, timing, site, error
/// model, space, constraints, objectives and method of `rinskit scheme search`, and the
/// built-in searches (data/searches/*.toml). Every value with a dimension carries its unit.
#include <string>
#include <vector>

#include "rinskit/synthesis/search.hpp"

namespace rinskit::io {

/// Parse search-file text; `origin` names the file in messages. Reference and comparison
/// schemes and the error model are loaded (built-in names or paths relative to the file).
/// @throws InputError naming the file, line and field, and what was expected.
synthesis::SearchSpec parse_search(const std::string& text, const std::string& origin);
/// A built-in search by name ("paper"), or else a search file by path.
synthesis::SearchSpec load_search(const std::string& name_or_path);
/// Names of the built-in searches.
std::vector<std::string> builtin_search_names();
/// The text of a built-in search or of a file (what `rinskit scheme search --dump` prints).
std::string search_text(const std::string& name_or_path);

}  // namespace rinskit::io
