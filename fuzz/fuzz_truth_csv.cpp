// Fuzz target: truth CSV files (io::TruthCsvReader), every row read.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/nav_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  const std::string path = fuzz::write_input("truth.csv", data, size);
  try {
    io::TruthCsvReader r(path);
    io::TruthRecord rec;
    while (r.next(rec)) {
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
