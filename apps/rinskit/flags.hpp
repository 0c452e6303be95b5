#pragma once
// Parsing of command-line values with units. Errors name the flag:
// "command line: field '--duration': '3' has no unit: expected a unit of time (s, ms, ...)".
#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/quantity.hpp"

namespace rinskit::cli {

/// A quantity with its unit, e.g. --duration 3d. @throws io::InputError naming the flag.
double flag_quantity(const std::string& flag, const std::string& text, io::Dimension dim);
/// A geographic angle: a bare number is degrees (--latitude 34), a unit may be given.
double flag_degrees(const std::string& flag, const std::string& text);

/// Time intervals START-END[,START-END...] with units, e.g. "10min-15min,2h-2.5h" [s].
/// @throws io::InputError naming the flag for a malformed interval or one that ends before it starts.
std::vector<std::pair<double, double>> flag_intervals(const std::string& flag, const std::string& text);

/// --frame enu|ned (either case): the axes of navigation CSVs. @throws io::InputError naming the flag.
io::NavFrame nav_frame(const std::string& flag, const std::string& text);

/// --latitude, --longitude, --height of a log's site, for logs whose header states none.
struct SiteFlags {
  std::string latitude, longitude, height;
};
void add_site_flags(CLI::App* c, SiteFlags& f);

}  // namespace rinskit::cli
