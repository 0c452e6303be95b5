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

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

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

}  // namespace rinskit::fuzz
