// rinskit simulate (not yet implemented)
#include "commands.hpp"

namespace rinskit::cli {

void register_simulate(CLI::App& /*app*/) {}

}  // namespace rinskit::cli
