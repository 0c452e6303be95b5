#pragma once
/// @file
/// Where tests read and write: a fresh temporary folder of their own (mkdtemp, so that two
/// checkouts tested at once on one machine never share a name), and the recordings the
/// repository carries (data/recordings/, found through RINSKIT_SOURCE_DIR).
#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rinskit::test {

/// A fresh, empty temporary folder for one test, removed with everything in it at the end.
class TempDir {
 public:
  /// `name` only helps a person find a folder left by a crash; uniqueness comes from mkdtemp.
  explicit TempDir(const std::string& name = "test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / ("rinskit_" + name + "_XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::runtime_error("mkdtemp(" + tmpl + "): " + std::strerror(errno));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// A file of data/recordings/ (the real recordings the repository carries).
inline std::string recording(const std::string& name) {
  return std::string(RINSKIT_SOURCE_DIR) + "/data/recordings/" + name;
}

}  // namespace rinskit::test
