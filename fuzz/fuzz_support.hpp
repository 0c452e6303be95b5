#pragma once
/// @file
/// What the fuzz targets share. Each target defines LLVMFuzzerTestOneInput; it is linked either
/// with libFuzzer (clang -fsanitize=fuzzer: the fuzz_* executables) or with replay_main.cpp
/// (any compiler: the replay_* executables that run the seed corpus and every input a fuzzer
/// ever found as a regression test in the default suite).
///
/// A reader may throw only io::InputError (or io::QuantityError for quantities): its message
/// names the file, line and field. Any other exception escapes the target and counts as a
/// finding, as do crashes, hangs, leaks and sanitizer reports.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "rinskit/imu/sample.hpp"
#include "rinskit/io/imu_reader.hpp"

namespace rinskit::fuzz {

/// The process's own temporary folder (mkdtemp), removed at exit.
inline const std::filesystem::path& scratch_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      std::string tmpl = (std::filesystem::temp_directory_path() / "rinskit_fuzz_XXXXXX").string();
      if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
      path = tmpl;
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir d;
  return d.path;
}

/// Write bytes to `name` in the scratch folder (replacing it) and return its path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string p = (scratch_dir() / name).string();
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return p;
}

inline void remove_input(const std::string& name) {
  std::error_code ec;
  std::filesystem::remove(scratch_dir() / name, ec);
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// What every reader promises of what it accepts; a broken promise is a finding (abort), as a
/// NaN or an infinity passed on would end as a NaN in a result.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
  }
}

/// A header and a stream of records as every IMU log reader promises them: dt > 0, finite times,
/// site and attitude; records with finite values, indices 1, 2, ... and times t0 + k·dt.
inline void read_all(io::ImuReader& r) {
  const io::ImuHeader& h = r.header();
  require(h.dt > 0.0 && std::isfinite(h.dt) && std::isfinite(h.t0), "header: dt > 0 and finite t0");
  if (h.site)
    require(std::isfinite(h.site->lat) && std::isfinite(h.site->lon) && std::isfinite(h.site->h) &&
                std::abs(h.site->lat) <= 1.5707963267948966,
            "header: a finite site within +-90 deg");
  if (h.att0) require(h.att0->allFinite(), "header: finite attitude");
  imu::ImuSample s;
  std::int64_t k = 0;
  while (r.next(s)) {
    ++k;
    require(s.index == k, "records: indices 1, 2, ...");
    require(std::isfinite(s.t) && s.dtheta.allFinite() && s.dv.allFinite(),
            "records: finite time and increments");
    require(std::abs(s.t - (h.t0 + static_cast<double>(k) * h.dt)) <= 1e-2 * h.dt + 1e-9 * std::abs(s.t),
            "records: t = t0 + k*dt");
  }
}

}  // namespace rinskit::fuzz
