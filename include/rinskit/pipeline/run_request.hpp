#pragma once
/// @file
/// The simulated run's request: everything `rinskit run`, `rinskit.run_simulation` and the
/// study's `navigation` jobs ask for, with its defaults and checks in one place, so that one
/// run gives the same numbers however it is asked for.
///
/// The JSON form:
///   run       a run configuration (run_config_json's keys: scheme, errors, error_terms,
///             duration_s, rate_hz, seed, noise, init, site, attitude, timing, sway)
///   options   {output_interval_s (10), check_interval_s (1), align_length_s (300),
///             coarse_length_s (60), samples_per_update (2), calibration (a calibration file
///             whose errors compensate the simulated IMU)}
/// With init "align" and no timing.start_after, the turntable rests for the alignment: an
/// alignment while the turntable turns has no scale-factor or misalignment states and costs
/// an order of magnitude in position (fan48, Table 6, 2 h: 11.7 nmi against 1.1 nmi parked).
/// A rest shorter than the alignment is allowed, with a warning in the notes saying what it
/// costs. "id", "type" and "series" (a study job's) are allowed beside them.
#include <string>
#include <vector>

#include "rinskit/io/run_config.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/request_reader.hpp"
#include "rinskit/pipeline/simulated_run.hpp"

namespace rinskit::pipeline {

struct RunRequest {
  std::string origin;             ///< for messages
  FieldName name;                 ///< the caller's spelling of the keys
  io::ResolvedRun run;            ///< loaded and checked (the parked rest applied)
  SimulatedRunOptions options;    ///< checked against the run's rate
  std::string calibration;        ///< the calibration file, or empty
  /// What the request chose that a user should know (the parked rest), or a warning.
  std::vector<std::string> notes;
};

/// Check a run request's JSON form and resolve it. A Scheme or ErrorModel in `objects` stands
/// for the run's "scheme" or "errors". @throws io::InputError naming `origin` and the field
/// (through `name`; the options' keys as "align_length_s", the run's as run_config_from_json
/// names them).
RunRequest run_request(const Json& j, const std::string& origin, const FieldName& name = {},
                       const RequestObjects* objects = nullptr);

/// The request's JSON form, every default written out (the parked rest as timing.start_after_s),
/// so that the form read again is the same run.
Json run_request_json(const RunRequest& r);

/// Run it (run_simulation), an option's error named as the request names it.
SimulatedRunResult run_request_simulation(const RunRequest& r, const EpochSink& sink = {},
                                          const ProgressFn& progress = {});

/// Run it over several seeds side by side (run_simulation_seeds; the run's own seed is not
/// used), an option's error named as the request names it.
std::vector<SimulatedRunResult> run_request_simulation_seeds(const RunRequest& r,
                                                             const std::vector<std::uint64_t>& seeds,
                                                             const SeedEpochSink& sink = {},
                                                             const ProgressFn& progress = {});

}  // namespace rinskit::pipeline
