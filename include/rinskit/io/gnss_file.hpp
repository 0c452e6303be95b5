#pragma once
/// @file
/// GNSS fix files and body-frame velocity logs (CSV, docs/trajectories.md "GNSS and velocity
/// logs"): a magic first line, `# key = value` header lines as in IMU CSV logs, a column line.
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

}  // namespace rinskit::io
