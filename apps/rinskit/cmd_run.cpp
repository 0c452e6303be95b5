// rinskit run (not yet implemented)
#include "commands.hpp"

namespace rinskit::cli {

void register_run(CLI::App& /*app*/) {}

}  // namespace rinskit::cli
