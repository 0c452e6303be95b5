#pragma once
/// @file
/// GNSS fix files and body-frame velocity logs (CSV, docs/trajectories.md "GNSS and velocity
/// logs"): a magic first line, `# key = value` header lines as in IMU CSV logs, a column line.
/// Writers write PATH's temporary sibling and rename it on commit(); readers stream one row at a
/// time and throw InputError naming the file, the line, the field and what was expected.
#include <limits>
#include <memory>
#include <string>

#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::io {

/// Writes `# rinskit gnss 1`, the header (the antenna lever arm, then `info`), the columns
/// `t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]` and one line per fix.
/// Nothing appears at `path` before commit().
class GnssWriter {
 public:
  GnssWriter(const std::string& path, const Vec3& lever_arm_b, const LogInfo& info);
  void write(const traj::GnssFix& f);
  /// @throws InputError on a write error.
  void commit();

 private:
  AtomicFile file_;
  std::string buf_;
};

/// Writes `# rinskit velocity 1`, the header, `t [s],v_x [m/s],v_y [m/s],v_z [m/s]` (body frame).
class VelocityLogWriter {
 public:
  VelocityLogWriter(const std::string& path, const LogInfo& info);
  void write(double t, const Vec3& v_b);
  void commit();

 private:
  AtomicFile file_;
  std::string buf_;
};

/// Reads a GNSS fix file, one fix at a time. Accepts `# rinskit gnss 1`, `# key = value` header
/// lines (`lever_arm = x y z m`, body frame, metres, zero if absent; `lever_arm_frame`, which
/// must start with `body`; any other key goes to info()), then exactly the columns
/// `t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]` or, without velocity,
/// `t [s],lat [deg],lon [deg],h [m]` (v_n is then zero). Rows: finite numbers, time strictly
/// increasing and within [t_begin, t_end], |lat| ≤ 90°, |lon| ≤ 360°, h in [−12000, 1e6] m.
/// A file with a header and no fix is valid: next() returns false at once.
class GnssReader {
 public:
  /// t_begin, t_end: the IMU record's time span [s]; a fix outside it is an error.
  /// @throws InputError if the file cannot be opened or its header or column line is wrong;
  ///         std::invalid_argument if t_begin > t_end or either is NaN.
  explicit GnssReader(const std::string& path, double t_begin = -std::numeric_limits<double>::infinity(),
                      double t_end = std::numeric_limits<double>::infinity());
  ~GnssReader();
  GnssReader(GnssReader&&) noexcept;
  GnssReader& operator=(GnssReader&&) noexcept;
  /// The next fix (position in rad, rad, m; v_n ENU [m/s]); false at the end of the file.
  /// @throws InputError on a malformed row (line and column named).
  bool next(traj::GnssFix* f);
  /// Antenna from the reference point, body frame [m].
  const Vec3& lever_arm_b() const;
  /// Whether the file has the columns v_E, v_N, v_U.
  bool has_velocity() const;
  /// The header's other `# key = value` lines, in order.
  const LogInfo& info() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a body-frame velocity log, one sample at a time. Accepts `# rinskit velocity 1`,
/// `# key = value` header lines (`frame`, if present, must start with `body`; any other key goes
/// to info()), then exactly the columns `t [s],v_x [m/s],v_y [m/s],v_z [m/s]`. Rows: finite
/// numbers, time strictly increasing and within [t_begin, t_end], speed ≤ 1000 m/s.
class VelocityLogReader {
 public:
  /// @throws InputError if the file cannot be opened or its header or column line is wrong;
  ///         std::invalid_argument if t_begin > t_end or either is NaN.
  explicit VelocityLogReader(const std::string& path,
                             double t_begin = -std::numeric_limits<double>::infinity(),
                             double t_end = std::numeric_limits<double>::infinity());
  ~VelocityLogReader();
  VelocityLogReader(VelocityLogReader&&) noexcept;
  VelocityLogReader& operator=(VelocityLogReader&&) noexcept;
  /// The next sample: time [s] and body-frame velocity [m/s]; false at the end of the file.
  /// @throws InputError on a malformed row (line and column named).
  bool next(double* t, Vec3* v_b);
  const LogInfo& info() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rinskit::io
