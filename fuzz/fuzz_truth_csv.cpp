// Fuzz target: truth CSV files (io::TruthCsvReader), every row read.
#include <cmath>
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
    auto rotation = [](const Mat3& C) {
      return C.allFinite() && (C * C.transpose() - Mat3::Identity()).norm() < 1e-9;
    };
    while (r.next(rec)) {
      fuzz::require(std::isfinite(rec.t), "truth: finite time");
      if (rec.pos)
        fuzz::require(std::abs(rec.pos->lat) <= 1.5707963267948966 && std::isfinite(rec.pos->lon) &&
                          std::isfinite(rec.pos->h),
                      "truth: finite position within +-90 deg");
      if (rec.v_n) fuzz::require(rec.v_n->allFinite(), "truth: finite velocity");
      if (rec.C_n_b) fuzz::require(rotation(*rec.C_n_b), "truth: C_n_b a rotation");
      if (rec.C_n_p) fuzz::require(rotation(*rec.C_n_p), "truth: C_n_p a rotation");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
