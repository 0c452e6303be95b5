#pragma once
/// @file
/// Strapdown navigation of an IMU log (`rinskit navigate`), compared with a truth file or,
/// without one, with a static start (the start position, zero velocity and the body attitude
/// at the start of the navigation). The initial state comes from an alignment window of the
/// log or from the truth (or the log header). Streams: nothing is held per sample.
#include <optional>
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"

namespace rinskit::pipeline {

/// How a log is navigated.
struct LogNavigationOptions {
  std::string init = "align";       ///< "align" (from the window below) or "truth"
  AlignWindowOptions align;         ///< its samples_per_update also sets the navigator's
  nav::VerticalChannel vertical = nav::VerticalChannel::kHold;
  double output_interval = 1.0;     ///< [s] between epochs given to the sink, > 0
  /// @throws io::InputError (origin "navigation options", field = member name) if invalid.
  void validate() const;
};

/// What a log navigation found.
struct LogNavigationResult {
  ErrorStatistics stats;              ///< 1 Hz without a truth; every truth row with one
  bool against_truth = false;
  std::string init;
  int samples_per_update = 2;
  nav::VerticalChannel vertical = nav::VerticalChannel::kHold;
  double duration = 0.0;              ///< navigated time [s]
  nav::NavState final_state;
  std::optional<WindowAlignment> alignment;  ///< with init "align"
};

/// Navigate `log` (at its start) to its end.
/// @param origin  the log's name for messages
/// @param truth   a truth to compare with, or nullptr (then a static start is the reference)
/// @param sink    receives the first epoch and then one every output_interval (may be empty)
/// @throws io::InputError for bad options, a malformed log or truth, or a missing initial state;
///         Cancelled if progress returned false.
LogNavigationResult navigate_log(io::ImuReader& log, const std::string& origin, const earth::Geodetic& site,
                                 const GimbalAttitude& gimbal, io::TruthCsvReader* truth,
                                 const LogNavigationOptions& options, const EpochSink& sink = {},
                                 const ProgressFn& progress = {});

/// "hold", "damped", "free" ↔ VerticalChannel. @throws io::InputError (field "vertical").
nav::VerticalChannel parse_vertical_channel(const std::string& name);
const char* vertical_channel_name(nav::VerticalChannel v);

}  // namespace rinskit::pipeline
