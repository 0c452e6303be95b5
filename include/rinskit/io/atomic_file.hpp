#pragma once
/// @file
/// Whole-file writes that never leave a half-written file: write a temporary beside the
/// target, then rename it over the target.
#include <string>

namespace rinskit::io {

/// Write `text` to `path` atomically. @throws InputError if the file cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace rinskit::io
