// Fuzz target: PSINS calibration-parameter CSVs (io::load_psins_clbt_csv, both meanings: the
// errors imuclbt applied and the compensation sysclbt estimated).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/psins_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rinskit;
  const std::string path = fuzz::write_input("clbt.csv", data, size);
  for (const io::PsinsClbtKind kind : {io::PsinsClbtKind::kAppliedErrors, io::PsinsClbtKind::kCompensation}) {
    try {
      const imu::ImuErrorModel m = io::load_psins_clbt_csv(path, kind);
      std::string why;
      fuzz::require(m.is_valid(&why), "clbt: a valid error model");
    } catch (const io::InputError&) {
    }
  }
  return 0;
}
