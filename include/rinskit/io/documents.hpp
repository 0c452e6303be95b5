#pragma once
/// @file
/// Every JSON document rinskit writes, by name and version: a document's first keys are
/// "schema" ("rinskit.NAME/VERSION") and "rinskit_version" (rinskit/version.hpp). A version grows
/// when a key changes meaning or disappears. docs/results.md lists each document's keys; a test
/// checks that it names every schema here.
#include <string>
#include <vector>

namespace rinskit::io {

struct DocumentSchema {
  const char* name;     ///< "rinskit.calibration"
  int version;          ///< 2
  const char* written;  ///< which command or file writes it
};

/// "rinskit.calibration/2".
std::string schema_id(const DocumentSchema& s);

namespace documents {
inline constexpr DocumentSchema kRun{"rinskit.run", 2, "rinskit run --summary (summary.json), rinskit.run_simulation"};
inline constexpr DocumentSchema kRunMonteCarlo{"rinskit.run-monte-carlo", 1,
                                              "rinskit run --monte-carlo, the study's navigation_monte_carlo jobs"};
inline constexpr DocumentSchema kSimulation{"rinskit.simulation", 1, "rinskit simulate --summary"};
inline constexpr DocumentSchema kAlignment{"rinskit.alignment", 2, "rinskit align --json, rinskit.align_log"};
inline constexpr DocumentSchema kNavigation{"rinskit.navigation", 2, "rinskit navigate --summary, rinskit.navigate_log"};
inline constexpr DocumentSchema kModulation{"rinskit.modulation", 2, "rinskit scheme analyze --json, rinskit.analyze"};
inline constexpr DocumentSchema kObservability{"rinskit.observability", 2,
                                               "rinskit observability --json (one scheme), rinskit.observability"};
inline constexpr DocumentSchema kObservabilityList{"rinskit.observability-list", 2,
                                                   "rinskit observability --json (several schemes)"};
inline constexpr DocumentSchema kCalibration{"rinskit.calibration", 2, "rinskit calibrate --json, rinskit.calibrate"};
inline constexpr DocumentSchema kCalibrationMonteCarlo{"rinskit.calibration-monte-carlo", 2,
                                                       "rinskit calibrate --monte-carlo N --json"};
inline constexpr DocumentSchema kCalibrateNavigate{"rinskit.calibrate-navigate", 2,
                                                   "the study's calibrate_navigate jobs (experiments a-c)"};
inline constexpr DocumentSchema kRecalibration{"rinskit.recalibration", 2,
                                               "rinskit recalibrate --json (recalibration.json)"};
inline constexpr DocumentSchema kAtSea{"rinskit.at-sea", 1, "the study's at_sea jobs (pipeline::at_sea_json)"};
inline constexpr DocumentSchema kSeaRecalibration{"rinskit.sea-recalibration", 1,
                                                  "the study's sea_recalibration jobs (pipeline::sea_recalibration_json)"};
inline constexpr DocumentSchema kVoyageObservability{"rinskit.voyage-observability", 1,
                                                     "rinskit observability --trajectory --json"};
inline constexpr DocumentSchema kSchemeSearch{"rinskit.scheme-search", 2, "rinskit scheme search (search.json)"};
inline constexpr DocumentSchema kStudy{"rinskit.study", 2, "rinskit study (OUT/study.json)"};
inline constexpr DocumentSchema kStudyResults{"rinskit.study-results", 2, "rinskit study (OUT/results.json)"};
inline constexpr DocumentSchema kAllan{"rinskit.allan", 1, "rinskit allan --json (OUT/allan.json), rinskit.allan"};
inline constexpr DocumentSchema kInspection{"rinskit.inspection", 1, "rinskit inspect --json"};
inline constexpr DocumentSchema kJob{"rinskit.job", 2, "rinskit study (OUT/jobs/ID.json), rinskit job"};
}  // namespace documents

/// Every schema above, in this order.
const std::vector<DocumentSchema>& document_schemas();

}  // namespace rinskit::io
