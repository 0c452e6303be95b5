// rinskit observability (not yet implemented)
#include "commands.hpp"

namespace rinskit::cli {

void register_observability(CLI::App& /*app*/) {}

}  // namespace rinskit::cli
