#pragma once
/// @file
/// Input errors: every message names the file, the line, the field, and what was expected.
#include <stdexcept>
#include <string>

namespace rinskit::io {

/// A user's input is wrong. what() is one line: "FILE:LINE: field 'F': MESSAGE".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string field, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  std::string field_;
};

}  // namespace rinskit::io
