#pragma once
/// @file
/// `rinskit inspect`: read an IMU log with its time stamps unchecked (the inspection reports
/// their faults instead of stopping at the first), inspect it (analysis/record_inspection.hpp),
/// and write the findings as the JSON document "rinskit.inspection/1" (docs/inspect.md).
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "rinskit/analysis/record_inspection.hpp"

namespace rinskit::pipeline {

/// A log's inspection and what the file said about itself.
struct LogInspection {
  std::string record;  ///< the path given
  std::string format;  ///< "csv", "bin", "psins-imu"
  bool has_gimbal = false;
  analysis::RecordInspection result;
};

/// Inspect the log at `path`; with a non-empty `scheme` (a built-in name or a scheme file), match
/// its turns with the scheme's moves. @throws io::InputError for an unreadable log, a record
/// that is not numbers, or an unknown scheme; std::invalid_argument for invalid options.
LogInspection inspect_log(const std::string& path, const std::string& scheme,
                          const analysis::InspectionOptions& options = {});

/// The document: "schema": "rinskit.inspection/1", then the record, time, channels, motion and
/// (with a scheme) moves, every key with its unit (docs/inspect.md lists them).
nlohmann::ordered_json inspection_json(const LogInspection& inspection);

}  // namespace rinskit::pipeline
