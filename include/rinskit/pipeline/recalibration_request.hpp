#pragma once
/// @file
/// The re-calibration request: everything `rinskit recalibrate` and the study's
/// "recalibration" jobs ask for (pipeline::recalibration: a long static-base run on one running
/// scheme in which the IMU's errors step part-way, re-calibrated on a window of the same
/// running scheme), with its defaults and checks in one place. Both fill the same JSON form
/// (the study's job spec is it) and call run_recalibration(). docs/calibration.md.
///
/// The JSON form (SI values, the unit in each key; all keys optional but one of errors_after
/// and step):
///   scheme              the running scheme, a built-in name or a file (fan48)
///   timing              {dwell_s, turn_rate_deg_s, turn_acceleration_deg_s2, start_after_s}
///   errors              the IMU's errors before the change (fan2021-table7)
///   errors_after        the IMU's errors after the change: an error model or calibration file
///   step                or the errors plus a step: {gyro_bias_deg_h, gyro_scale_factor_ppm,
///                       accel_bias_ug, accel_scale_factor_ppm}, 3 numbers (x, y, z) each
///   calibration_before  what the system compensates with at first (default: the errors)
///   site                {latitude_deg (34), longitude_deg (0), height_m (0)}
///   attitude            {pitch_deg, roll_deg, heading_deg} of the static base (0, 0, 0)
///   rate_hz, noise, seed                     (100, true, 1)
///   duration_s          the whole run (3 d)
///   change_at_s         the errors step here (1 d)
///   recalibrate_at_s    the re-calibration window starts here (change_at_s + 1 h)
///   window_s            and lasts this long (2 h)
///   output_interval_s   the series step (100 s; `rinskit recalibrate` asks for 60 s, its row a minute)
///   series              the series in the document (true)
///   with, reference, max_passes (3), min_passes (1), tolerance, curve_interval_s,
///   gravity_m_s2, align_start_s, align_length_s, rest_threshold_deg_h, measure_rate_hz,
///   measure_position, measure_while_turning, velocity_noise_mps, position_noise_m,
///   noise_model, propagation, samples_per_update
///                       the re-calibration's filter, as the calibration request's keys
/// Checks: 0 <= change_at_s <= recalibrate_at_s, window_s > 0, recalibrate_at_s + window_s <
/// duration_s, output_interval_s >= one sample, max_passes 1..20. An unknown key is an error
/// naming it ("id" and "type", a study job's, are allowed).
#include <functional>
#include <string>

#include "rinskit/pipeline/calibration_experiments.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/pipeline/json.hpp"

namespace rinskit::pipeline {

/// A checked re-calibration request.
struct RecalibrationRequest {
  RecalibrationSpec spec;  ///< everything resolved and checked
  bool series = true;      ///< the series in the document
  /// The request's JSON form as resolved: every key with the value it took, in its unit.
  Json form;
};

/// The IMU's errors after a step: `before` plus the step object's terms (every key optional, 3
/// numbers (x, y, z) each, in its unit: gyro_bias_deg_h, gyro_scale_factor_ppm, accel_bias_ug,
/// accel_scale_factor_ppm), named "<before> after the step". The re-calibration experiments on
/// the bench and at sea take it. @throws io::InputError naming `origin` and the key.
imu::ImuErrorModel after_the_step(const Json& step, const imu::ImuErrorModel& before, const std::string& origin,
                                  const FieldName& name = {});

/// Check a re-calibration request's JSON form and resolve it (load the scheme and the error
/// models). @throws io::InputError naming `origin` and the field at fault (through `name`).
RecalibrationRequest recalibration_request(const Json& j, const std::string& origin, const FieldName& name = {},
                                           const RequestObjects* objects = nullptr);

/// The request's JSON form, every key written: recalibration_request of it gives the same request.
Json recalibration_request_json(const RecalibrationRequest& r);

/// Run it (pipeline::recalibration). `progress` as recalibration's; `keep_going` returning
/// false stops the re-calibration's filter too (pipeline::Cancelled).
/// @throws calib::CalibrationError.
RecalibrationResult run_recalibration(const RecalibrationRequest& r, const ProgressFn& progress = {},
                                      const std::function<bool()>& keep_going = {});

/// The result's document (recalibration_json, with the series if the request asks).
Json recalibration_document(const RecalibrationRequest& r, const RecalibrationResult& result);

}  // namespace rinskit::pipeline
