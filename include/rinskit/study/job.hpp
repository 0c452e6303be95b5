#pragma once
/// @file
/// A study's unit of work: a job spec (JSON: "id", "type" and the type's parameters, SI values
/// in keys named with their unit) in, a result (JSON) out. run_job() is a pure function of the
/// spec: the same spec gives the same result in this process, in a child (`rinskit job`), or on
/// a Dask worker (Python `rinskit.run_job`), on any machine.
///
/// Types and what their result holds (docs/study.md):
///  - "modulation": `scheme analyze` JSON, the step table (Table 2), the drift vector's track
///    on the cube (Fig. 2) and the sawtooth velocity errors in m/s for the study's IMU;
///  - "misalignment": φ(t) from gyro errors over a run (Fig. 3);
///  - "observability": ranks, spectrum, covariance (Tables 4-5), with σ series if asked;
///  - "navigation": a simulated run (Fig. 4, dwell sweep, error terms, Monte Carlo) with its
///    error series;
///  - "alignment": a window of a recorded log;
///  - "calibration", "calibrate_navigate": the system calibration (not available yet).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>  // specs are held by value

#include "rinskit/pipeline/json.hpp"

namespace rinskit::study {

using pipeline::Json;

/// The job types run_job knows.
std::vector<std::string> job_types();

/// Return false to stop a running job (it then throws pipeline::Cancelled).
using KeepGoing = std::function<bool()>;

/// Run one job. @throws io::InputError for a malformed spec or bad input (naming the job's id),
///         JobUnavailable for a type that is not available yet, pipeline::Cancelled.
Json run_job(const Json& spec, const KeepGoing& keep_going = {});
/// The same on JSON text (for children and Python).
std::string run_job_text(const std::string& spec_text);

/// A job type that this build cannot run yet (the calibration before its stage lands).
class JobUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rinskit::study
