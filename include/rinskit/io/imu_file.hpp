#pragma once
/// @file
/// rinskit IMU logs, streamed one record at a time (docs/simulation.md, "File formats"):
///  - text CSV: a '#' header that states the format, sampling interval, site and scheme with
///    units, a column line with units, then one record per line;
///  - the community's binary format: little-endian float64 records
///    t [s], dθx, dθy, dθz [rad], dvx, dvy, dvz [m/s], with no header, optionally followed by
///    the gimbal (encoder) angles inner, outer [rad] (9 float64, as the sidecar's columns say);
///    what it cannot say (columns, dt, t0, site, scheme) goes into a JSON sidecar PATH.json, or
///    comes from the caller (without a sidecar: 7 columns).
/// A truth CSV (attitude of IMU and body, velocity, position, gimbal angles) is written beside.
/// Writers write PATH's temporary sibling and rename it on commit(): an interrupted or failed
/// run leaves nothing. Readers throw InputError naming the file and the record (line).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/imu/sample.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/imu_reader.hpp"

namespace rinskit::io {

/// Free-form facts a writer records beside the header (key, value), e.g. {"errors", "fan2021-table6"}.
using LogInfo = std::vector<std::pair<std::string, std::string>>;

/// A streaming IMU log writer.
class ImuWriter {
 public:
  virtual ~ImuWriter() = default;
  virtual void write(const imu::ImuSample& s) = 0;
  /// Finish and rename into place. Nothing appears at the path before this.
  virtual void commit() = 0;
  virtual std::int64_t count() const = 0;
};

/// CSV log: header.dt is required; site, att0, scheme and has_gimbal are written if set.
/// @throws InputError if the file cannot be created.
std::unique_ptr<ImuWriter> create_imu_csv(const std::string& path, const ImuHeader& header, const LogInfo& info = {});
/// Binary log PATH plus its sidecar PATH.json (both renamed into place on commit): 9 columns
/// (with inner, outer [rad]) if header.has_gimbal, else 7; the sidecar's columns name them.
std::unique_ptr<ImuWriter> create_imu_bin(const std::string& path, const ImuHeader& header, const LogInfo& info = {});
/// By extension: .csv or .bin. @throws InputError for any other extension.
std::unique_ptr<ImuWriter> create_imu_log(const std::string& path, const ImuHeader& header, const LogInfo& info = {});

/// How strictly readers check time stamps.
struct ImuReadOptions {
  /// A step t_k − t_{k−1} must be within this fraction of dt (else it jumps or disagrees).
  double time_tolerance = 1e-3;
};

/// Open a rinskit CSV log. @throws InputError for a missing file or a malformed header.
std::unique_ptr<ImuReader> open_imu_csv(const std::string& path, const ImuReadOptions& options = {});

/// What a binary log's caller knows, for files without a sidecar (or to fill its gaps).
struct BinReadOptions {
  std::optional<double> dt;              ///< [s]; else the sidecar's, else t₂ − t₁
  std::optional<double> t0;              ///< [s]; else the sidecar's, else t₁ − dt
  std::optional<earth::Geodetic> site;   ///< overrides the sidecar's
  bool require_sidecar = false;          ///< fail if PATH.json is missing
  ImuReadOptions read;
};
/// Open a binary log, with its sidecar PATH.json if present. Its columns (7, or 9 with the
/// gimbal angles: header().has_gimbal) set the record size; without a sidecar, 7.
/// @throws InputError for a missing file, a size that is not whole records, a bad sidecar,
///         or a dt that disagrees with the sidecar's.
std::unique_ptr<ImuReader> open_imu_bin(const std::string& path, const BinReadOptions& options = {});

/// Truth CSV: one line per written epoch. Columns: t [s], q_n_p (w,x,y,z), q_n_b (w,x,y,z),
/// body pitch, roll, heading [deg], v_E, v_N, v_U [m/s], lat, lon [deg], h [m], inner,
/// outer [deg].
class TruthWriter {
 public:
  /// decimation: write samples whose index is a multiple of it (1 = every sample).
  /// @throws InputError if the file cannot be created or decimation < 1.
  TruthWriter(const std::string& path, const ImuHeader& header, std::int64_t decimation, const LogInfo& info = {});
  /// Whether sample `index` is to be written (so the caller computes the truth only then).
  bool wants(std::int64_t index) const { return index % decimation_ == 0; }
  void write(const imu::TruthState& s);
  void commit();

 private:
  AtomicFile file_;
  std::int64_t decimation_;
  std::string buf_;
};

}  // namespace rinskit::io
