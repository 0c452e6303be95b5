#pragma once
/// @file
/// IMU error-model files (TOML, docs/error-models.md) and the built-in profiles
/// (data/errors/*.toml: perfect, fan2021-table6, fan2021-table6-lower, fan2021-table7).
/// Every value is a string with a unit ("0.01 deg/h", "5 arcsec", "10 ug", "1 ppm").
#include <string>
#include <vector>

#include "rinskit/imu/error_model.hpp"

namespace rinskit::io {

/// Parse error-model text; `origin` names the file in messages.
/// @throws InputError naming the file, line and field for unknown keys, bare numbers, wrong
///         units, wrong shapes or invalid values.
imu::ImuErrorModel parse_error_model(const std::string& text, const std::string& origin);
/// A built-in profile by name, or else a file by path.
/// @throws InputError if neither exists or the file is invalid.
imu::ImuErrorModel load_error_model(const std::string& name_or_path);
/// Names of the built-in profiles.
std::vector<std::string> builtin_error_model_names();
/// The term named as in files ("gyro.bias", "accel.lever_arm").
/// @throws InputError (origin "term") listing the names if unknown.
imu::ErrorTerm parse_error_term(const std::string& name);

}  // namespace rinskit::io
