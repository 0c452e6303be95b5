// Fuzz target: quantities with units (io::parse_quantity for every dimension, io::parse_degrees,
// io::to_unit), as users write them in files and on the command line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "rinskit/io/quantity.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit::io;
  const std::string_view text = rinskit::fuzz::as_text(data, size);
  for (int d = 0; d <= static_cast<int>(Dimension::kNonlinearity); ++d) {
    const auto dim = static_cast<Dimension>(d);
    try {
      rinskit::fuzz::require(std::isfinite(parse_quantity(text, dim)), "quantity: finite");
    } catch (const QuantityError&) {
    }
    try {
      to_unit(1.0, text, dim);
    } catch (const QuantityError&) {
    }
  }
  try {
    rinskit::fuzz::require(std::isfinite(parse_degrees(text)), "degrees: finite");
  } catch (const QuantityError&) {
  }
  return 0;
}
