#pragma once
/// @file
/// Whole-file writes that never leave a half-written file: write a temporary beside the
/// target, then rename it over the target.
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace rinskit::io {

/// A file written under a temporary name in the same folder and renamed onto its path by
/// commit(). Destroyed without commit(), it removes the temporary file.
class AtomicFile {
 public:
  /// @throws InputError if the temporary file cannot be created.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// @throws InputError on a write error (disk full...).
  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  /// Flush, close and rename onto path(). @throws InputError on failure.
  void commit();
  /// Give up: close and remove the temporary file (also done by the destructor).
  void abandon();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

/// Write `text` to `path` atomically (an AtomicFile written and committed at once). @throws InputError if the file cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace rinskit::io
