// Fuzz target: body-frame velocity logs (io::VelocityLogReader), every sample read. The last
// byte's low bit (odd, e.g. the '\r' of a CRLF file) chooses whether the reader is given an IMU
// record's time span (0..3600 s) too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/gnss_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const bool span = size > 0 && (data[size - 1] & 1) != 0;
  const double t_begin = span ? 0.0 : -kInf, t_end = span ? 3600.0 : kInf;
  const std::string path = fuzz::write_input("velocity.csv", data, size);
  try {
    io::VelocityLogReader r(path, t_begin, t_end);
    double t = 0.0, prev = -kInf;
    Vec3 v;
    while (r.next(&t, &v)) {
      fuzz::require(std::isfinite(t) && t > prev && t >= t_begin && t <= t_end,
                    "velocity: finite times, strictly increasing, within the span");
      prev = t;
      fuzz::require(v.allFinite() && v.norm() <= 1000.0, "velocity: finite, at most 1000 m/s");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
