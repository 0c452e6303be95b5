// Fuzz target: study files (study::parse_study), and the plans of every study that parses
// (study::plan_study, quick and whole: its checks load the schemes and error model it names).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/study/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  try {
    const study::StudyConfig s = study::parse_study(std::string(fuzz::as_text(data, size)), "fuzz.toml");
    for (const bool quick : {true, false}) {
      const std::vector<study::Json> jobs = study::plan_study(s, quick);
      fuzz::require(jobs.size() < 1000000, "study: a plan of bounded size");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
