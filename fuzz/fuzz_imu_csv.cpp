// Fuzz target: rinskit IMU CSV logs (io::open_imu_csv), every record read; and the same bytes
// through io::open_imu_log without an extension (the reader chosen by content).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  const std::string path = fuzz::write_input("log.csv", data, size);
  const std::string noext = fuzz::write_input("log", data, size);
  for (int pass = 0; pass < 2; ++pass) {
    try {
      auto r = pass == 0 ? io::open_imu_csv(path) : io::open_imu_log(noext);
      fuzz::read_all(*r);
    } catch (const io::InputError&) {
    }
  }
  return 0;
}
