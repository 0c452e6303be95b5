#pragma once
/// @file
/// Writing a scheme as a scheme file (docs/scheme-file.md) that io::parse_scheme reads back.
#include <string>
#include <vector>

#include "rinskit/rotation/scheme.hpp"

namespace rinskit::io {

/// The text of a scheme file for `s`: name, description, source, the turntable, the timing as
/// [defaults] (that of the first step), and one [[step]] per step with its axis as the scheme
/// names it, a comment with the gimbal it turns and the attitude it reaches, and its own
/// timing where it differs from the defaults. Values keep 12 significant digits.
/// `comments` become # lines at the top.
/// @throws rotation::SchemeError if the scheme cannot run.
std::string format_scheme(const rotation::Scheme& s, const std::vector<std::string>& comments = {});

}  // namespace rinskit::io
