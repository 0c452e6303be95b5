// rinskit navigate (not yet implemented)
#include "commands.hpp"

namespace rinskit::cli {

void register_navigate(CLI::App& /*app*/) {}

}  // namespace rinskit::cli
