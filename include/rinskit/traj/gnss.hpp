#pragma once
/// @file
/// Simulated GNSS fixes and a body-frame velocity log (a DVL or an electromagnetic log) along a
/// trajectory: the antenna's true position and velocity (with its lever arm), white Gaussian
/// noise from an explicit seed, outages. Free of IO (io/gnss_file.hpp writes the files).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rinskit/imu/noise.hpp"
#include "rinskit/traj/trajectory.hpp"

namespace rinskit::traj {

/// Options of the GNSS simulation. Defaults: 1 Hz, no noise, no lever arm, no outage.
struct GnssOptions {
  double rate = 1.0;             ///< fixes per second [Hz], > 0
  double position_noise = 0.0;   ///< 1σ of each ENU position component [m], ≥ 0
  double velocity_noise = 0.0;   ///< 1σ of each ENU velocity component [m/s], ≥ 0
  Vec3 lever_arm_b = Vec3::Zero();  ///< antenna from the reference point, body frame [m]
  /// Intervals [start, end) without fixes [s].
  std::vector<std::pair<double, double>> outages;
  std::uint64_t seed = 1;
  /// True if valid; otherwise false with the reason in *why.
  bool is_valid(std::string* why) const;
};

/// One fix: the antenna's position and ENU velocity at time t.
struct GnssFix {
  double t = 0.0;
  earth::Geodetic position;
  Vec3 v_n = Vec3::Zero();
};

/// The antenna's true position and velocity: p + C_n_b·l (as a geodetic offset) and
/// v_n + C_n_b·(ω_eb^b × l), ω_eb^b = C_b_n·ω_en^n + ω_nb^b.
GnssFix antenna_truth(const Trajectory& trajectory, const Vec3& lever_arm_b, double t);

/// The body-frame velocity of the reference point, v_b = C_b_n·v_n (what a log measures).
Vec3 body_velocity(const Trajectory& trajectory, double t);

/// Fixes k = 0, 1, … at t = k/rate, in order, with noise drawn from one seeded stream (three
/// position then three velocity draws per fix, also during outages, so an outage does not shift
/// the noise of later fixes).
class GnssSimulator {
 public:
  /// @throws std::invalid_argument if the options are invalid.
  GnssSimulator(std::shared_ptr<const Trajectory> trajectory, const GnssOptions& options);
  /// The next fix; false if it falls in an outage (then *out is untouched).
  bool next(GnssFix* out);
  /// Time of the next fix [s].
  double next_time() const { return static_cast<double>(k_) / options_.rate; }
  const GnssOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Trajectory> trajectory_;
  GnssOptions options_;
  imu::Rng rng_;
  std::int64_t k_ = 0;
};

/// The GNSS noise's seed of a simulation whose IMU draws from `seed`: its own stream, so the
/// IMU's noise does not change when fixes are added (`simulate --gnss`, `calibrate --simulate
/// --trajectory` and the at-sea study draw the same fixes from the same --seed).
constexpr std::uint64_t gnss_seed(std::uint64_t seed) { return seed ^ 0x676e7373ULL; }  // "gnss"

/// Every fix from t = 0 up to t_end [s] (+ 1 ns of rounding), in order, outages left out.
/// @throws std::invalid_argument as GnssSimulator.
std::vector<GnssFix> simulate_fixes(std::shared_ptr<const Trajectory> trajectory, const GnssOptions& options,
                                    double t_end);

}  // namespace rinskit::traj
