// Fuzz target: IMU error-model files (io::parse_error_model), and the error process built from
// every model that parses (what `rinskit simulate --errors FILE` does with it).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  try {
    const imu::ImuErrorModel m = io::parse_error_model(std::string(fuzz::as_text(data, size)), "fuzz.toml");
    imu::ImuErrorProcess p(m, 1);
    imu::IntervalIntegrals in;
    in.dtheta = Vec3(1e-4, -2e-4, 3e-4);
    in.dv = Vec3(0.0, 0.0, 0.098);
    in.f2 = Vec3(0.0, 0.0, 0.96);
    Vec3 dth, dv;
    for (int k = 0; k < 4; ++k) {
      p.apply(in, 0.01, &dth, &dv);
      fuzz::require(dth.allFinite() && dv.allFinite(), "error model: finite increments");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
