// Fuzz target: scheme files (io::parse_scheme), and the kinematics and modulation analysis of
// every scheme that parses (what `rinskit scheme analyze FILE` does with it).
#include <cmath>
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
    fuzz::require(std::isfinite(m.period()) && m.period() >= 0.0, "scheme: a finite period");
    for (double f : {0.0, 0.3, 0.5, 0.99}) {
      const rotation::TurntableState st = m.at(f * m.period());
      fuzz::require(st.C_b_p.allFinite() && st.w_bp_p.allFinite(), "scheme: finite kinematics");
    }
    const analysis::ModulationReport r = analysis::analyze_modulation(s);
    fuzz::require(r.delta_phi_period.allFinite() && r.drift_integral.allFinite(), "scheme: finite analysis");
  } catch (const io::InputError&) {
  }
  return 0;
}
