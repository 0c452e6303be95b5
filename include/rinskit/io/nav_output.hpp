#pragma once
/// @file
/// Navigation outputs and truth input: the decimated navigation CSV (written whole or not at
/// all, through io::AtomicFile), and a reader of truth CSV files (time, position, velocity,
/// attitude) to compare a navigation with, such as those of io::TruthWriter.
#include <optional>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::io {

/// Axes of the output: ENU (x East, y North, z Up) or NED.
enum class NavFrame { kEnu, kNed };

/// One output epoch of a navigation.
struct NavRecord {
  double t = 0.0;                ///< [s]
  earth::Geodetic pos;           ///< rad, rad, m
  Vec3 v_n = Vec3::Zero();       ///< ENU [m/s]
  Vec3 att_b = Vec3::Zero();     ///< body pitch, roll, yaw [rad] (math/conventions.hpp)
  bool has_error = false;        ///< the error columns below are filled
  Vec3 dpos_enu = Vec3::Zero();  ///< position error, ENU [m]
  Vec3 dv_n = Vec3::Zero();      ///< velocity error, ENU [m/s]
  double att_error = 0.0;        ///< attitude error angle [rad]
  bool has_sigma = false;        ///< an aided navigation's 1σ columns below are filled
  Vec3 sigma_pos_enu = Vec3::Zero();  ///< 1σ of the position, ENU [m]
  Vec3 sigma_v_n = Vec3::Zero();      ///< 1σ of the velocity, ENU [m/s]
  Vec3 sigma_phi = Vec3::Zero();      ///< 1σ of the attitude error φ_E, φ_N, φ_U [rad]
};

/// Streaming writer of the navigation CSV. Columns (with units in the header):
/// t [s], lat [deg], lon [deg], h [m], velocity (vE vN vU or vN vE vD) [m/s],
/// pitch, roll, heading [deg] (math/conventions.hpp; heading clockwise from North), and with
/// errors: position error (dE dN dU or dN dE dD) [m], velocity error [m/s], attitude error [arcsec],
/// left empty at epochs with no reference (a truth file without a row at that time); and with
/// sigma (an aided navigation): the filter's 1σ of the position [m], velocity [m/s] and
/// attitude error about each axis [arcsec], in the same axes.
class NavCsvWriter {
 public:
  NavCsvWriter(const std::string& path, NavFrame frame, bool with_errors, bool with_sigma = false);
  void write(const NavRecord& r);
  void commit() { file_.commit(); }

 private:
  AtomicFile file_;
  NavFrame frame_;
  bool with_errors_;
  bool with_sigma_ = false;
};

/// One row of a truth file. Attitudes are optional: a file may give the body, the IMU, or both.
struct TruthRecord {
  double t = 0.0;
  std::optional<earth::Geodetic> pos;
  std::optional<Vec3> v_n;
  std::optional<Mat3> C_n_b;
  std::optional<Mat3> C_n_p;
};

/// Reader of truth CSV files. '#' lines are comments; the first other line names the columns,
/// each with its unit in brackets, e.g. "t [s]". Recognised columns (case-insensitive):
/// t; lat, lon [deg|rad], h [m]; vE, vN, vU or v_E, v_N, v_U [m/s]; body attitude as pitch,
/// roll and yaw or heading [deg|rad], or q_n_b_w..z; IMU attitude as q_n_p_w, q_n_p_x, q_n_p_y,
/// q_n_p_z or pitch_p, roll_p, yaw_p. The body quaternion wins over the angles.
/// Other columns are ignored. Rows stream; nothing is held.
class TruthCsvReader {
 public:
  /// @throws InputError naming the file if it cannot be opened, has no time column, or a
  ///         recognised column has no or a wrong unit.
  explicit TruthCsvReader(const std::string& path);
  ~TruthCsvReader();
  TruthCsvReader(const TruthCsvReader&) = delete;
  TruthCsvReader& operator=(const TruthCsvReader&) = delete;
  /// Next row; false at the end. @throws InputError on a malformed row (line and column named).
  bool next(TruthRecord& out);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace rinskit::io
