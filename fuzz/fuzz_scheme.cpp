// Fuzz target: scheme files (io::parse_scheme), and the kinematics and modulation analysis of
// every scheme that parses (what `rinskit scheme analyze FILE` does with it).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/analysis/modulation.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  try {
    const rotation::Scheme s = io::parse_scheme(std::string(fuzz::as_text(data, size)), "fuzz.toml");
    const rotation::TurntableMotion m(s);
    for (double f : {0.0, 0.3, 0.5, 0.99}) m.at(f * m.period());
    analysis::analyze_modulation(s);
  } catch (const io::InputError&) {
  }
  return 0;
}
