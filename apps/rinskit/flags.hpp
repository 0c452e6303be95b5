#pragma once
// Parsing of command-line values with units. Errors name the flag:
// "command line: field '--duration': '3' has no unit: expected a unit of time (s, ms, ...)".
#include <string>

#include "rinskit/io/quantity.hpp"

namespace rinskit::cli {

/// A quantity with its unit, e.g. --duration 3d. @throws io::InputError naming the flag.
double flag_quantity(const std::string& flag, const std::string& text, io::Dimension dim);
/// A geographic angle: a bare number is degrees (--latitude 34), a unit may be given.
double flag_degrees(const std::string& flag, const std::string& text);

}  // namespace rinskit::cli
