#pragma once
/// @file
/// Reader of the PSINS toolbox's text `.imu` format (Yan Gongmin, NWPU): lines starting with '%'
/// are comments; then three header lines
///   1. pitch, roll, yaw [deg] (PSINS yaw: counter-clockwise from North, as rinskit's yaw),
///      velocity E, N, U [m/s];
///   2. latitude [deg], longitude [deg], height [m], t0 [s], sampling interval [ms], g [m/s²];
///   3. gyro quanta x, y, z [arcsec] and accelerometer quanta x, y, z [µg·s];
/// then one record per line: six integers, the angle increments of gyros x, y, z and the velocity
/// increments of accelerometers x, y, z over one sampling interval, in those quanta.
/// The "g" of µg is the file's own g (line 2; PSINS writes its glv.g0 = 9.7803267715 m/s², gravity
/// at the equator, there whatever the site): it scales the quanta only, and the header reports no
/// gravity (ImuHeader::gravity stays empty). Record k = 1, 2, …
/// covers (t0 + (k−1)·dt, t0 + k·dt], as every rinskit log. The file is read line by line, never
/// held in memory.
#include <memory>
#include <string>

#include "rinskit/io/imu_reader.hpp"

namespace rinskit::io {

/// Open a PSINS `.imu` file and read its header.
/// @throws InputError naming the file and line if it cannot be opened, a header field is
///         missing, not a finite number or out of range (interval and quanta must be > 0).
///         Records are checked as they are read: next() throws on a truncated or corrupt
///         record (a field count other than six, a token that is not an integer).
std::unique_ptr<ImuReader> open_psins_imu(const std::string& path);

}  // namespace rinskit::io
