// rinskit paper: the main job. Reproduces what rinskit can of Fan et al. 2021 on built-in
// defaults and writes a report. Until the full reproduction exists it prints the scheme lab.
#include <fmt/format.h>

#include "commands.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::cli {

void register_paper(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("paper", "Reproduce Fan et al. 2021 on built-in defaults (the main job)");
  on_run(sub, [] {
    for (const auto& name : io::builtin_scheme_names()) {
      const rotation::TurntableMotion m(io::load_scheme(name));
      fmt::print("{:<8} {:>3} sequences, period {:7.1f} s\n", name, m.steps().size(), m.period());
    }
  });
}

}  // namespace rinskit::cli
