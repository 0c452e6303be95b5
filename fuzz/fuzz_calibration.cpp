// Fuzz target: calibration files (io::parse_calibration: an error-model file with a
// [calibration] table). What parses must write back: format_error_model of its errors parses
// again to the same model (the promise of io/calibration_file.hpp).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"

namespace {
template <typename A>
bool same(const A& a, const A& b) {
  return ((a - b).array().abs() <= 1e-12 * a.array().abs().max(b.array().abs())).all();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  imu::ImuErrorModel m;
  try {
    const io::CalibrationFile f = io::parse_calibration(std::string(fuzz::as_text(data, size)), "fuzz.toml");
    for (const auto& [name, sigma] : f.info.sigma) fuzz::require(std::isfinite(sigma), "calibration: finite sigma");
    m = f.errors;
  } catch (const io::InputError&) {
    return 0;
  }
  // Written back, the model reads back the same (a throw here escapes: a finding).
  const imu::ImuErrorModel b = io::parse_error_model(io::format_error_model(m), "written.toml");
  // The terms that act round-trip. The writer names in `disable` only the terms that carry
  // values; a disabled term whose values are all zero comes back enabled, and acts the same
  // (zero). Comparing the masks themselves was a false finding (fuzz/regressions/calibration/).
  fuzz::require(b.active() == m.active(), "calibration: the active terms round-trip");
  fuzz::require(same(b.gyro.bias, m.gyro.bias) && same(b.gyro.E, m.gyro.E) && same(b.accel.bias, m.accel.bias) &&
                    same(b.accel.K, m.accel.K) && same(b.accel.nonlinearity, m.accel.nonlinearity) &&
                    same(b.accel.lever_arm, m.accel.lever_arm),
                "calibration: the errors round-trip");
  return 0;
}
