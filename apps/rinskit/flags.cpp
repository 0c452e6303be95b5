#include "flags.hpp"

#include <fmt/format.h>

#include <cctype>

#include <cmath>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::cli {

std::vector<std::pair<double, double>> flag_intervals(const std::string& flag, const std::string& text) {
  std::vector<std::pair<double, double>> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = text.find(',', b);
    const std::string o = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    const std::size_t dash = o.find('-', 1);  // not a leading sign
    if (dash == std::string::npos || o.find('-', dash + 1) != std::string::npos)
      throw io::InputError("command line", 0, flag,
                           fmt::format("expected START-END[,START-END...], e.g. 10min-15min; got '{}'", o));
    const double a = flag_quantity(flag, o.substr(0, dash), io::Dimension::kTime);
    const double z = flag_quantity(flag, o.substr(dash + 1), io::Dimension::kTime);
    if (!(z > a)) throw io::InputError("command line", 0, flag, fmt::format("'{}' ends before it starts", o));
    out.emplace_back(a, z);
    if (e == std::string::npos) return out;
    b = e + 1;
  }
}

double flag_quantity(const std::string& flag, const std::string& text, io::Dimension dim) {
  try {
    return io::parse_quantity(text, dim);
  } catch (const io::QuantityError& e) {
    throw io::InputError("command line", 0, flag, e.what());
  }
}

double flag_degrees(const std::string& flag, const std::string& text) {
  try {
    return io::parse_degrees(text);
  } catch (const io::QuantityError& e) {
    throw io::InputError("command line", 0, flag, e.what());
  }
}

io::NavFrame nav_frame(const std::string& flag, const std::string& text) {
  std::string t = text;
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "enu") return io::NavFrame::kEnu;
  if (t == "ned") return io::NavFrame::kNed;
  throw io::InputError("command line", 0, flag, fmt::format("expected enu or ned, got '{}'", text));
}

void add_site_flags(CLI::App* c, SiteFlags& f) {
  c->add_option("--latitude", f.latitude, "site latitude: degrees, or with a unit (default: the file's; given, it replaces the file's)");
  c->add_option("--longitude", f.longitude, "site longitude: degrees, or with a unit (default: the file's)");
  c->add_option("--height", f.height, "site height with unit, e.g. '380 m' (default: the file's, else 0 m)");
}

}  // namespace rinskit::cli
