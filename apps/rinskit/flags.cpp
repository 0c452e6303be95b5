#include "flags.hpp"

#include "rinskit/io/errors.hpp"

namespace rinskit::cli {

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

}  // namespace rinskit::cli
