#pragma once
/// @file
/// IMU samples held in memory (Python's numpy arrays), read like a log: the same header and
/// ImuSample records a rinskit .bin log of the same numbers gives, to the last digit (the
/// .bin format stores float64 exactly). The arrays are checked once, before any reading.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "rinskit/io/imu_reader.hpp"

namespace rinskit::io {

/// Rows of samples, not owned (the caller keeps them alive and unchanged while they are read).
struct ImuArrays {
  std::int64_t n = 0;              ///< number of samples
  const double* t = nullptr;       ///< (n): end of each sample's interval [s]
  const double* dtheta = nullptr;  ///< (n, 3) row-major: angle increments [rad]
  const double* dv = nullptr;      ///< (n, 3) row-major: velocity increments [m/s]
};

/// A record in memory that can be read any number of times from its start.
class MemoryImuLog {
 public:
  /// Check the arrays and complete the header: dt = `dt` if given (it must agree with the time
  /// stamps), else t₂ − t₁, and t0 = t₁ − dt, as a .bin log without a sidecar.
  /// @throws InputError naming `origin` and the field ("t", "dtheta", "dv", "rate") for a
  ///         non-finite value, fewer than two samples without a rate, a non-positive interval,
  ///         or a time stamp off t0 + k·dt by more than `time_tolerance`·dt.
  MemoryImuLog(const ImuArrays& data, ImuHeader header, std::optional<double> dt, std::string origin,
               double time_tolerance = 1e-3);
  const ImuHeader& header() const { return header_; }
  const std::string& origin() const { return origin_; }
  std::int64_t size() const { return data_.n; }
  /// A reader from the first sample (header().format is "arrays").
  std::unique_ptr<ImuReader> open() const;

 private:
  ImuArrays data_;
  ImuHeader header_;
  std::string origin_;
};

}  // namespace rinskit::io
