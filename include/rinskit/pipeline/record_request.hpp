#pragma once
/// @file
/// The alignment and navigation requests of a recorded IMU log: everything `rinskit align` /
/// `rinskit navigate`, `rinskit.align_log` / `rinskit.navigate_log` and the study's
/// `alignment` / `log_navigation` jobs ask for, with its defaults and checks in one place. Every
/// entry point fills the same JSON form (a study job's spec is it, with "id" and "type") and
/// calls run_alignment() or run_navigation(), so one log aligns and navigates the same, to the
/// last bit, however it is asked for.
///
/// The JSON form (SI values, the unit in each key; all keys optional unless said):
///   record             path of the log (PSINS .imu, rinskit .csv or .bin); required unless a
///                      record object is handed in (RequestObjects)
///   scheme             the scheme whose turntable maps the log's encoder angles to C_b_p
///                      (default: the one the log names; a log without angles is a fixed IMU)
///   calibration        a calibration file (rinskit calibrate --out) whose errors are removed first
///   site               {latitude_deg, longitude_deg, height_m}: replaces the log's own; required
///                      when the log states none
///   gravity_m_s2       surveyed gravity at the site, 9.7-9.9 (default: the log's, else WGS-84
///                      normal gravity; its variation with latitude and height is kept)
///   truth              a truth CSV: align reports the error at the window end, navigate
///                      compares with it (else with a static start)
///   align_start_s      the alignment window's start (0)
///   align_length_s     its length (default 300 s, ended where the IMU starts to turn if the log
///                      has no encoder angles; a given length that holds a turn is an error)
///   coarse_length_s    the coarse (static) part at the window's start (60)
///   samples_per_update strapdown samples per update, 1-4 (2)
/// The navigation request also has:
///   init               "align" (default), "truth" (the truth's first row) or "gnss" (an
///                      alignment on the move over the window by the fixes' velocities)
///   output_interval_s  time between the epochs given to the sink (1)
///   and the aiding keys of apply_aiding_request (gnss, velocity_log, damping, smooth,
///   vertical, zero_velocity_s, ...; docs/aiding.md).
/// A key of the other request, or an unknown key, is an error naming it ("id" and "type", a
/// study job's, are allowed).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rinskit/io/imu_reader.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
#include "rinskit/pipeline/request_reader.hpp"

namespace rinskit::pipeline {

/// What an alignment and a navigation of a log share: the log, its site and the window.
struct LogRequest {
  std::string origin;                  ///< the request's origin, for messages
  FieldName name;                      ///< the caller's spelling of the keys, for messages
  std::string record;                  ///< the log's path (or the object's name)
  bool record_object = false;          ///< the log was handed in, not named
  /// The log from its first sample, with the calibration's errors removed, every call.
  std::function<std::unique_ptr<io::ImuReader>()> open_record;
  std::string scheme;                  ///< as given ("" : the log's own)
  std::optional<rotation::Scheme> scheme_object;  ///< a Scheme handed in for "scheme"
  std::string calibration, truth;      ///< files, or empty
  std::optional<earth::Geodetic> site_given;       ///< "site"
  earth::Geodetic site;                ///< resolved: the given one, else the log's
  std::optional<double> gravity_given; ///< "gravity_m_s2" [m/s²]
  std::optional<double> gravity;       ///< resolved: the given one, else the log's [m/s²]
  bool align_length_given = false;     ///< a given length: a turn inside it is an error
  AlignWindowOptions window;           ///< the window (gravity_offset resolved)
  std::vector<std::string> notes;      ///< what the request chose that a user should know
  /// The log's turntable (from the scheme or the log's name) for its encoder angles.
  GimbalAttitude gimbal;
};

struct AlignmentRequest : LogRequest {};

struct NavigationRequest : LogRequest {
  LogNavigationOptions options;        ///< checked; options.align is the window
  std::string noise_model;             ///< as given ("" : the default noise)
  std::string vertical;                ///< as given ("" : free with GNSS, else hold)
};

/// Check an alignment request's JSON form and resolve it (open the log's header, load the
/// scheme and the calibration). @throws io::InputError naming `origin` and the field at fault
/// (through `name`).
AlignmentRequest alignment_request(const Json& j, const std::string& origin, const FieldName& name = {},
                                   const RequestObjects* objects = nullptr);
/// The same for a navigation request.
NavigationRequest navigation_request(const Json& j, const std::string& origin, const FieldName& name = {},
                                     const RequestObjects* objects = nullptr);

/// The request's JSON form: every key with its resolved value (defaults written out), so that
/// a request read back from it is the same request. A record object is written by its name.
Json alignment_request_json(const AlignmentRequest& r);
Json navigation_request_json(const NavigationRequest& r);

/// An alignment of a log and, with a truth, its error.
struct AlignmentRun {
  WindowAlignment alignment;
  std::optional<Vec3> error;  ///< pitch, roll, heading errors against the truth [rad]
};

/// Align. @throws io::InputError (a window over a turn, a log too short, a truth without the
/// window's end) naming the request's field; Cancelled if progress returned false.
AlignmentRun run_alignment(const AlignmentRequest& r, const ProgressFn& progress = {});

/// Its document (rinskit.alignment): window_alignment_json with the record's file name, the
/// window's start, the request's notes and the request itself.
Json alignment_document(const AlignmentRequest& r, const AlignmentRun& run);

/// Navigate. @throws as navigate_log, each field named as the request names it.
LogNavigationResult run_navigation(const NavigationRequest& r, const EpochSink& sink = {},
                                   const ProgressFn& progress = {});

/// Its document (rinskit.navigation): log_navigation_json with the record's file name, the
/// request's notes and the request itself.
Json navigation_document(const NavigationRequest& r, const LogNavigationResult& result);

}  // namespace rinskit::pipeline
