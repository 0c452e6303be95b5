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
///  - "alignment": a window of a recorded log (the spec is the alignment request,
///    pipeline/record_request.hpp);
///  - "log_navigation": a recorded log navigated (the spec is the navigation request);
///  - "calibration": the multi-pass calibration of a simulated record or a file (Table 7, Fig. 8);
///  - "calibration_monte_carlo": the calibration over seeds, with the NEES and its bounds;
///  - "calibrate_navigate": calibrate with one scheme, navigate with another (Fig. 6-7);
///  - "recalibration": the IMU's errors step on a running scheme, re-calibrated on it;
///  - "psins_record": another tool's record calibrated beside that tool's own estimate;
///  - "at_sea": a voyage, pure inertial, damped and GNSS-aided on the same samples, or one
///    modulation run of the vehicle's motion (pipeline/at_sea.hpp);
///  - "sea_recalibration": continuous re-calibration at sea, the IMU's errors stepping on the
///    voyage, the filter with random walks beside constant states and the lab's values
///    (pipeline/sea_recalibration.hpp). A calibration at sea is a "calibration" job with a
///    `trajectory` (the calibration request's keys).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>  // specs are held by value

#include "rinskit/imu/error_model.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::study {

using pipeline::Json;

/// The job types run_job knows.
std::vector<std::string> job_types();

/// Return false to stop a running job (it then throws pipeline::Cancelled).
using KeepGoing = std::function<bool()>;

/// Run one job. @throws io::InputError for a malformed spec or bad input (naming the job's id),
///         JobUnavailable for a type that is not available yet, pipeline::Cancelled.
Json run_job(const Json& spec, const KeepGoing& keep_going = {});
/// A record handed to a job in place of its spec's "record" path (e.g. Python's arrays).
struct RecordSource {
  std::string name;                                      ///< for messages and the result's "record"
  std::function<std::unique_ptr<io::ImuReader>()> open;  ///< a reader from the first sample, every call
};

/// What a caller (Python) can hand a job in place of names in its spec: each one, when set,
/// stands for that key, and the job runs exactly as it would on the named thing.
struct JobInputs {
  std::optional<rotation::Scheme> scheme;    ///< for "scheme" (a name or file); "timing" still applies
  std::optional<imu::ImuErrorModel> errors;  ///< for "errors" (a name or file)
  std::optional<RecordSource> record;        ///< for "record" (types "calibration", "alignment", "log_navigation")
};

/// run_job with objects in place of names. @throws as run_job.
Json run_job_with(const Json& spec, const JobInputs& inputs, const KeepGoing& keep_going = {});

/// The same on JSON text (for children and Python).
std::string run_job_text(const std::string& spec_text);

/// A job type that this build knows but cannot run (none today; the runner and Python report it as such).
class JobUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rinskit::study
