// Fuzz target: run configurations (io::apply_run_config), then io::resolve_run when the scheme
// and error model are built-ins (a file named by the input is not opened: the target stays
// hermetic), then the first samples of the simulation it defines.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  try {
    io::RunConfig cfg;
    io::apply_run_config(std::string(fuzz::as_text(data, size)), "fuzz.toml", &cfg);
    if (io::find_builtin("schemes", cfg.scheme) == nullptr ||
        io::find_builtin("errors", cfg.errors) == nullptr)
      return 0;
    const io::ResolvedRun r = io::resolve_run(cfg);
    const imu::RinsScenario scenario(r.config.base, r.scheme);
    imu::ImuSimulator sim(scenario, r.errors, r.simulator);
    imu::ImuSample s;
    for (int k = 0; k < 8 && k < r.samples; ++k) {
      sim.next(&s);
      fuzz::require(std::isfinite(s.t) && s.dtheta.allFinite() && s.dv.allFinite(), "run: finite samples");
    }
    (void)r.header();
    (void)r.info();
  } catch (const io::InputError&) {
  }
  return 0;
}
