#pragma once
/// @file
/// The calibration request: everything `rinskit calibrate`, the study's calibration jobs and
/// `rinskit.calibrate` ask for, with its defaults and checks in one place. Every entry point
/// fills the same JSON form (the study's job spec is it) and calls run_calibration(), so one
/// record calibrates the same, to the last bit, however it is asked for.
///
/// The JSON form (SI values, the unit in each key; all keys optional unless said):
///   record              path of a recorded file (any format `navigate` reads); absent: simulate
///   scheme              the record's scheme (a simulation's, default fan48; a file's, its name)
///   errors              a simulation's true errors (default fan2021-table7); for a file, a truth
///                       to compare the estimates with
///   timing              {dwell_s, turn_rate_deg_s, turn_acceleration_deg_s2}     simulation only
///   start_after_s       the rest before the scheme starts (default 300)          simulation only
///   duration_s          the whole record, rest included (default 3900)           simulation only
///   rate_hz, noise, seed                     (100, true, 1)                      simulation only
///   attitude            {pitch_deg, roll_deg, heading_deg} of the base (0, 0, 0)  simulation only
///   site                {latitude_deg, longitude_deg, height_m}: a simulation's (default 34° N,
///                       0° E, 0 m); for a file it replaces the file's own
///   gravity_m_s2        the filter's gravity (default: the file's, else WGS-84; a simulation's
///                       truth is WGS-84: another value makes a gravity error on purpose)
///   with                optional states, "nonlinearity,lever-arms,time-offset" or "all" or "";
///                       absent: for a simulation the optional terms its truth has, for a file none
///   reference           "gyro" (default) or "accel";  lever_reference  "x", "y" or "z" (default z)
///   max_passes, min_passes, tolerance        (5, 1, 0.01)
///   align_start_s, align_length_s            the rest at the start (0 s; length: to where the
///                                            IMU first turns, detected)
///   rest_threshold_deg_h (20), measure_rate_hz (1), measure_position (false),
///   measure_while_turning (false), velocity_noise_mps (1e-4), position_noise_m (0.1),
///   noise_model (an error model's random walks as the filter's process noise; default Table 6's
///   ARW and 5 ug/sqrt(Hz)), propagation ("fast" or "exact"), samples_per_update (2),
///   curve_interval_s (0: no curves)
///   runs, first_seed, threads,               the Monte Carlo (run_calibration_monte_carlo only;
///   seeds_per_covariance                     calib::MonteCarloOptions)
///   gnss                a recorded file's GNSS fixes: calibrate it in service (docs/aiding.md)
///   trajectory          a simulation's moving base (a built-in name or a trajectory file; site
///                       and attitude come from its start; duration default: 3900 s or the
///                       trajectory's length if shorter): simulated with GNSS fixes at 1 Hz and
///                       calibrated in service, from the simulation's truth at t = 0 (or an
///                       alignment on the move when align_start_s/align_length_s are given)
///   gnss_position_noise_m, gnss_velocity_noise_mps  in service: each fix's 1σ (1, 0.05), what the
///                       filter assumes and, with a trajectory, what the simulation draws
///   truth_file          a recorded file's truth CSV, whose first row starts the navigation
///   gyro_bias_random_walk_deg_h_per_sqrt_h, accel_bias_random_walk_ug_per_sqrt_h,
///   gyro_matrix_random_walk_ppm_per_sqrt_h, accel_matrix_random_walk_ppm_per_sqrt_h
///                       random walks of the sensor states (default: the noise model's bias
///                       random walks, constant matrices): a filter that keeps re-calibrating
/// A key that does not apply (a simulation key with a record) is an
/// error naming it, as is an unknown key ("id" and "type", a study job's, are allowed).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/request_reader.hpp"

namespace rinskit::pipeline {

/// Objects that stand for names in a request (Python's arrays, Scheme and ErrorModel objects):
/// each one, when set, takes the place of its key, and the request resolves exactly as it would
/// on the named thing.
struct RequestObjects {
  std::optional<rotation::Scheme> scheme;    ///< for "scheme"; "timing" still applies
  std::optional<imu::ImuErrorModel> errors;  ///< for "errors"
  std::string record_name;                   ///< the record's name (for messages and the result)
  /// For "record": a reader from the record's first sample, every call; empty: none.
  std::function<std::unique_ptr<io::ImuReader>()> open_record;
};

/// A checked calibration request: what to calibrate and how.
struct CalibrationRequest {
  std::string record;                      ///< a file (or an object's name); empty: the simulation below
  /// How to read the record (the file, or the object handed in); empty for a simulation.
  std::function<std::unique_ptr<io::ImuReader>()> open_record;
  std::string scheme;                      ///< the record's scheme ("" for a file that names none)
  std::optional<calib::SimulatedRecordSpec> simulation;  ///< set exactly when record is empty
  std::optional<imu::ImuErrorModel> truth; ///< the simulation's errors, or a file's given truth
  calib::CalibrationOptions options;       ///< site and gravity resolved, everything checked
  calib::RecordInfo info;                  ///< the record's name, dt, t0
  /// What the request chose that a user should know (the optional states it took from the
  /// truth, truth terms the filter does not estimate, the site taken from the file).
  std::vector<std::string> notes;
  /// In service (docs/aiding.md "Calibration in service"): a moving-base record calibrated by
  /// the aided filter with the fixes of this GNSS file instead of zero-velocity updates.
  std::string gnss;
  /// True for a calibration in service: a file with `gnss`, or a simulation on a `trajectory`.
  bool in_service = false;
  std::string trajectory;             ///< the simulation's trajectory (name or file), or empty
  /// In service: align on the move over the window (a file without truth_file, or a simulation
  /// given align_start_s/align_length_s); else start from the truth.
  bool align_on_the_move = false;
  double gnss_position_noise = 1.0;   ///< [m]
  double gnss_velocity_noise = 0.05;  ///< [m/s]
  /// A truth CSV whose first row starts the navigation; empty: an alignment on the move over
  /// align_start_s/align_length_s (default the first 10 min).
  std::string truth_file;
  /// The request's JSON form (calibration_request_json).
  Json form;
  // The Monte Carlo's (only run_calibration_monte_carlo reads them).
  int runs = 0;
  std::uint64_t first_seed = 1;
  int threads = 0;
  int seeds_per_covariance = calib::MonteCarloOptions{}.seeds_per_covariance;
};

/// Check a request's JSON form and resolve it (open the file's header, load the scheme and
/// the error models). @throws io::InputError naming `origin` and the field at fault.
CalibrationRequest calibration_request(const Json& j, const std::string& origin, const FieldName& name = {},
                                       const RequestObjects* objects = nullptr);

/// The calibration filter's keys of a request (the calibration request's and the
/// re-calibration request's): reference, lever_reference, max_passes, min_passes, tolerance,
/// align_start_s, align_length_s, rest_threshold_deg_h, measure_rate_hz, measure_position,
/// measure_while_turning, velocity_noise_mps, position_noise_m, noise_model, the four
/// *_random_walk_* keys, propagation, samples_per_update, curve_interval_s. An absent key keeps
/// the value *o has. ("with", the site and gravity are the caller's.) @throws io::InputError.
void read_filter_options(const RequestReader& r, calib::CalibrationOptions* o);

/// The request's JSON form: the keys given, as given, and every default the request chose
/// written out (a record or Scheme object by its name), so that the form read again is the
/// same request and writes the same form.
Json calibration_request_json(const CalibrationRequest& r);

/// The JSON form's keys, for callers that build it (the command line, Python).
const std::vector<std::string>& calibration_request_keys();

/// An opener of the request's record (the file, or the simulation afresh).
calib::RecordOpener record_opener(const CalibrationRequest& r);

/// Calibrate: calib::calibrate on the request's record. `keep_going` returning false stops it
/// (pipeline::Cancelled); `progress` gets the fraction done. @throws calib::CalibrationError.
calib::CalibrationResult run_calibration(const CalibrationRequest& r, const std::function<bool()>& keep_going = {},
                                         const std::function<void(double)>& progress = {});

/// In service: the sensor states the voyage did not observe, those whose 1σ at the end is
/// above half their prior's (their estimate is then little more than the prior's zero, and the
/// calibration file states it with that 1σ). Empty for a calibration on the bench, whose
/// passes and checks are its own (calibrate refuses a record without the rests it needs).
std::vector<std::string> unobserved_states(const CalibrationRequest& request, const calib::CalibrationResult& result);

/// The request's document: calibration_json with its truth and its notes (and in service the
/// `unobserved` states).
Json calibration_document(const CalibrationRequest& request, const calib::CalibrationResult& result);

/// The Monte Carlo of a simulated request over seeds first_seed … first_seed + runs − 1.
/// @throws io::InputError for a recorded file or runs < 2.
/// `keep_going` returning false stops every run (it is called from the workers).
calib::MonteCarloResult run_calibration_monte_carlo(const CalibrationRequest& r,
                                                    const std::function<void(int, int)>& progress = {},
                                                    const std::function<bool()>& keep_going = {});

}  // namespace rinskit::pipeline
