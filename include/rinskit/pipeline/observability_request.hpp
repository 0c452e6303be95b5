#pragma once
/// @file
/// The observability request: everything `rinskit observability SCHEME`, the study's
/// observability jobs and `rinskit.observability` ask for on a static base, with its defaults
/// and checks in one place. Every entry point fills the same JSON form (the study's job spec is
/// it) and calls observability_document(), so one scheme's analysis is the same, to the last
/// bit, however it is asked for. docs/observability.md.
///
/// The JSON form (SI values, the unit in each key; all keys optional but the scheme):
///   scheme              a built-in scheme's name or a scheme file (or a Scheme object)
///   timing              {dwell_s, turn_rate_deg_s, turn_acceleration_deg_s2, start_after_s}:
///                       the scheme's timing replaced (default: the scheme's own)
///   site                {latitude_deg (28.2, the paper's Changsha), height_m (0),
///                        gravity_m_s2 (default: WGS-84 normal gravity at the site),
///                        start (the IMU's start attitude, the directions of IMU x, y, z,
///                        e.g. "N,E,D"; default the scheme's own)}
///   sequences           run the scheme on, repeating it, to this many sequences (0: one period)
///   measure             "velocity", "position" or "both" (both)
///   rank_tolerance      the SOM's relative rank tolerance, in (0, 1) (1e-12)
///   som_rotation_step_s the rotations in the SOM, sampled every step (0: dwells only, default)
///   covariance          run the covariance analysis too (true)
///   update_interval_s   covariance: time between measurement updates (1)
///   velocity_noise_mps  covariance: the zero-velocity measurement's 1σ (0.01)
///   position_noise_m    covariance: the position measurement's 1σ (0.1)
///   gyro_arw_rad_sqrt_s covariance: gyro angle random walk (Table 6's 0.002 deg/sqrt(h))
///   accel_vrw_m_s_sqrt_s covariance: accelerometer velocity random walk (5 ug/sqrt(Hz))
///   cov_rotation_step_s covariance: the rotations sampled every step (0.2; 0: dwells only)
///   settle_band         covariance: settled within this fraction of the final σ, in (0, 1) (0.1)
///   sigma0_si           covariance: initial σ of some states, {STATE: value} in SI (rad, m/s,
///                       rad/s, m/s², ratios; the position errors dL, dlambda, dh in m);
///                       the others keep analysis::default_initial_sigma
///   series              the covariance's σ ratio over time in the document (false)
/// On a moving base (pipeline/voyage_observability.hpp, docs/observability.md "On a moving
/// base"), with these keys instead of the static base's (site ... settle_band, sigma0_si and
/// series are then errors, as the voyage's are without a trajectory):
///   trajectory          the voyage: a built-in trajectory's name or a trajectory file
///   heading_isolation   the outer gimbal takes the vehicle's yaw out (false)
///   duration_s          how much of the voyage (8 h; at most the trajectory's length)
///   rate_hz             the IMU rate of the truth run (20)
///   gnss_rate_hz        fixes per second (1; at most half rate_hz)
///   gnss_position_noise_m, gnss_velocity_noise_mps   each fix's 1σ (1, 0.05)
///   gyro_arw_rad_sqrt_s, accel_vrw_m_s_sqrt_s        the process noise, as above
/// An unknown key is an error naming it ("id" and "type", a study job's, are allowed).
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/io/quantity.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/voyage_observability.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::pipeline {

/// A checked observability request.
struct ObservabilityRequest {
  std::string scheme_name;                ///< as asked ("scheme", or the object's name)
  rotation::Scheme scheme;                ///< loaded, the timing applied, checked
  rotation::TimingOverride timing;        ///< as asked
  std::string start;                      ///< site.start as asked ("": the scheme's own)
  /// sigma0_si as asked, in the JSON's units (state name, value), in the order given.
  std::vector<std::pair<std::string, double>> sigma0;
  ObservabilitySettings settings;         ///< everything resolved (sigma0 at the site's latitude)
  bool series = false;
  /// On a moving base (the request's `trajectory`): the voyage's analysis, checked, instead.
  std::optional<VoyageObservabilityOptions> voyage;
};

/// Check an observability request's JSON form and resolve it (load the scheme).
/// @throws io::InputError naming `origin` and the field at fault (its name through `name`).
ObservabilityRequest observability_request(const Json& j, const std::string& origin, const FieldName& name = {},
                                           const RequestObjects* objects = nullptr);

/// The request's JSON form, every key written: observability_request of it gives the same request.
Json observability_request_json(const ObservabilityRequest& r);

/// Run it: observe_scheme on the request's scheme (a static base; for a voyage, observe_voyage
/// on *voyage). `keep_going` returning false stops it (pipeline::Cancelled).
ObservabilityReport run_observability(const ObservabilityRequest& r, const std::function<bool()>& keep_going = {});

/// Run it and return its document: observability_json (with the series if asked), or for a
/// voyage voyage_observability_json.
Json observability_document(const ObservabilityRequest& r, const std::function<bool()>& keep_going = {});

/// How a state's σ is given and shown: its dimension, display unit and SI per display unit
/// (the position errors dL, dlambda as lengths: radians per metre at `latitude`).
struct ObservabilityStateUnit {
  io::Dimension dim;
  const char* unit;
  double factor;
};
ObservabilityStateUnit observability_state_unit(int state, double latitude);

}  // namespace rinskit::pipeline
