#pragma once
/// @file
/// Streaming readers of IMU logs. Every format (rinskit CSV, rinskit binary, PSINS .imu)
/// yields the same header and ImuSample records, one at a time, in SI and in the IMU frame p.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/sample.hpp"

namespace rinskit::io {

/// What a log says about itself. Missing items are nullopt; commands fill them from flags.
struct ImuHeader {
  std::string format;                   ///< "csv", "bin", "psins-imu"
  double dt = 0.0;                      ///< sampling interval [s]
  double t0 = 0.0;                      ///< time of sample 0's start [s]
  std::optional<earth::Geodetic> site;  ///< rad, rad, m
  std::optional<Vec3> att0;             ///< body pitch, roll, yaw [rad] (math/conventions.hpp)
  std::optional<Vec3> vel0_n;           ///< initial velocity, ENU [m/s]
  std::optional<double> gravity;        ///< [m/s²] if the file states it
  std::string scheme;                   ///< rotation scheme the log was made with, if any
  bool has_gimbal = false;              ///< records carry encoder angles
};

/// A streaming reader. next() throws InputError naming the file and the record at fault.
class ImuReader : public imu::SampleSource {
 public:
  virtual const ImuHeader& header() const = 0;
  /// Read the next record; false at the end of the file.
  bool next(imu::ImuSample& out) override = 0;
  /// The number of records when the format says it before reading (a binary log), else
  /// nullopt: what lets an aid's times be checked against the record's end before any work.
  virtual std::optional<std::int64_t> records() const { return std::nullopt; }
};

/// Open a log, choosing the reader by extension (.csv, .bin, .imu) or content.
/// @throws InputError if the file cannot be opened or its header is malformed.
std::unique_ptr<ImuReader> open_imu_log(const std::string& path);

/// The same log with a calibration's errors removed from every record (imu::Compensator).
/// @throws InputError if the log states no sampling interval or the calibration is unusable.
std::unique_ptr<ImuReader> compensated(std::unique_ptr<ImuReader> log, const imu::ImuErrorModel& calibration,
                                       const std::string& origin);

}  // namespace rinskit::io
