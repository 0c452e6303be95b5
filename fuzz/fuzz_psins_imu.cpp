// Fuzz target: PSINS .imu files (io::open_psins_imu), every record read.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/psins_imu.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  const std::string path = fuzz::write_input("log.imu", data, size);
  try {
    auto r = io::open_psins_imu(path);
    fuzz::read_all(*r);
  } catch (const io::InputError&) {
  }
  return 0;
}
