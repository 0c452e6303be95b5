#pragma once
/// @file
/// Search files (TOML, docs/synthesis.md "The search file"): the turntable, timing, site, error
/// model, space, constraints, objectives and method of `rinskit scheme search`, and the
/// built-in searches (data/searches/*.toml). Every value with a dimension carries its unit.
#include <nlohmann/json_fwd.hpp>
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
/// The search request's JSON form: the search file's document as JSON, key for key (tables as
/// objects, every quantity the string with its unit the file holds, e.g. "rate": "10 deg/s").
/// @throws InputError naming the file, line and field if the text is not a valid search.
nlohmann::ordered_json search_json(const std::string& text, const std::string& origin);
/// A search from its JSON form, with the search file's checks (parse_search on the same
/// document). Relative scheme and error-model paths are relative to `origin`'s folder.
/// @throws InputError naming `origin` and the field ("timing.rate").
synthesis::SearchSpec parse_search_json(const nlohmann::ordered_json& j, const std::string& origin);
/// The JSON form as the search file's text (what parse_search_json parses).
std::string search_json_text(const nlohmann::ordered_json& j, const std::string& origin);

/// Names of the built-in searches.
std::vector<std::string> builtin_search_names();
/// The text of a built-in search or of a file (what `rinskit scheme search --dump` prints).
std::string search_text(const std::string& name_or_path);

}  // namespace rinskit::io
