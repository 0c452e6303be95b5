#include "rinskit/pipeline/observability_run.hpp"

#include <stdexcept>

#include "rinskit/io/errors.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"

namespace rinskit::pipeline {

const char* measure_name(filter::Measurement m) {
  switch (m) {
    case filter::Measurement::kVelocity: return "velocity";
    case filter::Measurement::kPosition: return "position";
    case filter::Measurement::kBoth: break;
  }
  return "both";
}

ObservabilityReport observe_scheme(const rotation::Scheme& scheme, const ObservabilitySettings& c,
                                   const std::string& origin) {
  ObservabilityReport r;
  r.name = scheme.name;
  r.sequences = c.site.sequences > 0 ? c.site.sequences : static_cast<int>(scheme.steps.size());
  try {
    const std::vector<analysis::Segment> segs = analysis::scheme_segments(scheme, c.site, c.som.rotation_step);
    for (const auto& s : segs)
      if (!s.rotating) r.dwells.push_back(s);
    r.som = analysis::analyze_som(segs, c.site, c.som);
    if (c.covariance) {
      const std::vector<analysis::Segment> cs = c.cov.rotation_step == c.som.rotation_step
                                                    ? segs
                                                    : analysis::scheme_segments(scheme, c.site, c.cov.rotation_step);
      r.cov = analysis::analyze_covariance(cs, c.site, c.cov);
    }
  } catch (const std::invalid_argument& e) {
    throw io::InputError(origin, 0, "", e.what());
  } catch (const analysis::AnalysisStopped&) {
    throw Cancelled();
  }
  return r;
}

}  // namespace rinskit::pipeline
