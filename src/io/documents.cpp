#include "rinskit/io/documents.hpp"

#include <fmt/format.h>

namespace rinskit::io {

std::string schema_id(const DocumentSchema& s) { return fmt::format("{}/{}", s.name, s.version); }

const std::vector<DocumentSchema>& document_schemas() {
  using namespace documents;
  static const std::vector<DocumentSchema> all = {
      kRun,         kRunMonteCarlo,      kSimulation,         kAlignment,    kNavigation,   kModulation,
      kObservability, kObservabilityList, kCalibration, kCalibrationMonteCarlo, kCalibrateNavigate,
      kRecalibration, kSchemeSearch,     kStudy,        kStudyResults, kJob, kInspection, kAllan, kAtSea,
      kVoyageObservability, kSeaRecalibration};
  return all;
}

}  // namespace rinskit::io
