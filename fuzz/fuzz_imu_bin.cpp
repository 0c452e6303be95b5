// Fuzz target: rinskit binary IMU logs with their JSON sidecar (io::open_imu_bin).
// Input layout: byte 0 holds flags (bit 0: write a sidecar; bit 1: the caller states dt; bit 2:
// the sidecar is required), bytes 1-2 the sidecar's length n (little-endian), then n bytes of
// sidecar, then the log's bytes.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  if (size < 3) return 0;
  const std::uint8_t flags = data[0];
  const std::size_t n = std::min<std::size_t>(data[1] | (std::size_t{data[2]} << 8), size - 3);
  const std::uint8_t* side = data + 3;
  const std::uint8_t* bin = side + n;
  const std::string path = fuzz::write_input("log.bin", bin, size - 3 - n);
  if (flags & 1)
    fuzz::write_input("log.bin.json", side, n);
  else
    fuzz::remove_input("log.bin.json");
  io::BinReadOptions opt;
  if (flags & 2) opt.dt = 0.01;
  opt.require_sidecar = (flags & 4) != 0;
  try {
    auto r = io::open_imu_bin(path, opt);
    fuzz::read_all(*r);
  } catch (const io::InputError&) {
  }
  return 0;
}
