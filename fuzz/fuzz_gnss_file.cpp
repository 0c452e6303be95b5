// Fuzz target: GNSS fix files (io::GnssReader), every fix read. The last byte's low bit (odd,
// e.g. the '\r' of a CRLF file) chooses whether the reader is given an IMU record's time span
// (0..3600 s) too.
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
  constexpr double kDeg = 0.017453292519943295;
  const bool span = size > 0 && (data[size - 1] & 1) != 0;
  const double t_begin = span ? 0.0 : -kInf, t_end = span ? 3600.0 : kInf;
  const std::string path = fuzz::write_input("gnss.csv", data, size);
  try {
    io::GnssReader r(path, t_begin, t_end);
    fuzz::require(r.lever_arm_b().allFinite(), "gnss: finite lever arm");
    traj::GnssFix f;
    double prev = -kInf;
    while (r.next(&f)) {
      fuzz::require(std::isfinite(f.t) && f.t > prev && f.t >= t_begin && f.t <= t_end,
                    "gnss: finite times, strictly increasing, within the span");
      prev = f.t;
      fuzz::require(std::abs(f.position.lat) <= 90.0 * kDeg && std::abs(f.position.lon) <= 360.0 * kDeg &&
                        f.position.h >= -12000.0 && f.position.h <= 1e6,
                    "gnss: a position within +-90 deg, +-360 deg, -12000..1e6 m");
      fuzz::require(f.v_n.allFinite(), "gnss: finite velocity");
      if (!r.has_velocity()) fuzz::require(f.v_n.isZero(0.0), "gnss: zero velocity without velocity columns");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
