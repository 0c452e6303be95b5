// Fuzz target: search files (io::parse_search), and the families of every search that parses
// (what `rinskit scheme search FILE` sets up before it builds the evaluator).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/search_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  const std::string text(fuzz::as_text(data, size));
  if (text.find('/') != std::string::npos || text.find('\\') != std::string::npos) return 0;  // opens no path named by its input
  try {
    const synthesis::SearchSpec s = io::parse_search(text, "fuzz.toml");
    const std::vector<synthesis::Structure> fams = synthesis::structures(s.space);
    fuzz::require(!fams.empty() && !synthesis::alphabet(s.space).empty(), "search: a family and a move");
    for (const synthesis::Structure& f : fams)
      fuzz::require(f.sequences == 2 * f.pairs * f.path, "search: N = 2kL");
    fuzz::require(!s.reference.empty() && !s.options.objectives.empty(), "search: a target and objectives");
  } catch (const io::InputError&) {
  }
  return 0;
}
