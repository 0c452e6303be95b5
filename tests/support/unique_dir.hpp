#pragma once
// A fresh folder of its own for one test (mkdtemp), removed at the end.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace rinskit::test {

class UniqueDir {
 public:
  UniqueDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rinskit_test_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~UniqueDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  UniqueDir(const UniqueDir&) = delete;
  UniqueDir& operator=(const UniqueDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace rinskit::test
