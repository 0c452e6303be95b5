#pragma once
/// @file
/// The observability analysis of one scheme as `rinskit observability` and the study run it:
/// the scheme's segments at a site, the stripped observability matrix (ranks per position,
/// spectrum) and optionally the covariance analysis (analysis/observability.hpp).
#include <optional>
#include <string>
#include <vector>

#include "rinskit/analysis/observability.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::pipeline {

/// Where and how: site, SOM and covariance options.
struct ObservabilitySettings {
  analysis::SiteOptions site;
  analysis::SomOptions som;
  analysis::CovarianceOptions cov;
  bool covariance = true;  ///< run the covariance analysis too
};

/// The analysis of one scheme.
struct ObservabilityReport {
  std::string name;
  int sequences = 0;                      ///< sequences run
  std::vector<analysis::Segment> dwells;  ///< one per position
  analysis::SomResult som;
  std::optional<analysis::CovarianceResult> cov;
};

/// Run it. @throws io::InputError naming `origin` (the scheme's name or file) if the scheme
/// cannot be analysed (no dwell, a site outside ±90°); Cancelled if settings.cov.keep_going
/// said stop.
ObservabilityReport observe_scheme(const rotation::Scheme& scheme, const ObservabilitySettings& settings,
                                   const std::string& origin);

/// "velocity", "position" or "both".
const char* measure_name(filter::Measurement m);

}  // namespace rinskit::pipeline
