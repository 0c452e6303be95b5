#include "rinskit/io/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "rinskit/io/errors.hpp"

namespace rinskit::io {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const std::filesystem::path p(path_);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::string tmpl = (dir / ("." + p.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0)
    throw InputError(path_, 0, "", fmt::format("cannot create a file in '{}': {}", dir.string(), std::strerror(errno)));
  ::fchmod(fd, 0644);
  tmp_ = tmpl;
  f_ = ::fdopen(fd, "wb");
  if (f_ == nullptr) {
    ::close(fd);
    std::remove(tmp_.c_str());
    throw InputError(path_, 0, "", "cannot open the temporary file for writing");
  }
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() { abandon(); }

void AtomicFile::abandon() {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (f_ == nullptr) throw InputError(path_, 0, "", "write after commit");
  if (size && std::fwrite(data, 1, size, f_) != size)
    throw InputError(path_, 0, "", fmt::format("write error: {}", std::strerror(errno)));
}

void AtomicFile::commit() {
  if (f_ == nullptr) throw InputError(path_, 0, "", "committed twice");
  const bool ok = std::fflush(f_) == 0 && !std::ferror(f_);
  std::fclose(f_);
  f_ = nullptr;
  if (!ok) {
    std::remove(tmp_.c_str());
    throw InputError(path_, 0, "", fmt::format("write error: {}", std::strerror(errno)));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    throw InputError(path_, 0, "", fmt::format("cannot rename the finished file into place: {}", std::strerror(errno)));
  }
}

void write_file_atomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

}  // namespace rinskit::io
