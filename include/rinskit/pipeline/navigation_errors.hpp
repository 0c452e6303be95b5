#pragma once
/// @file
/// What a navigation pipeline reports against its reference (a truth, or a static start):
/// one epoch of the navigation with its errors, and the running maxima over the run.
/// Errors are estimate − reference: position in local ENU metres, velocity in ENU m/s, and the
/// misalignment φ in n [rad] with the sign of math/conventions.hpp.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>

#include "rinskit/imu/scenario.hpp"
#include "rinskit/math/types.hpp"
#include "rinskit/nav/nav_state.hpp"

namespace rinskit::pipeline {

/// One output epoch of a navigation.
struct NavEpoch {
  double t = 0.0;                  ///< [s]
  nav::NavState state;             ///< the navigator's state (IMU attitude q_n_p)
  Mat3 C_b_p = Mat3::Identity();   ///< gimbal attitude at t (identity for a fixed IMU)
  bool has_error = false;          ///< the errors below are filled (a reference exists at t)
  Vec3 dpos_enu = Vec3::Zero();    ///< [m]
  Vec3 dv_n = Vec3::Zero();        ///< [m/s]
  Vec3 phi = Vec3::Zero();         ///< attitude error in n [rad]
  /// An aided navigation's 1σ of φ [rad], δv [m/s] and position in ENU [m].
  std::optional<Vec<9>> sigma;
  /// The body attitude C_n_b = C_n_p·C_b_pᵀ.
  Mat3 C_n_b() const { return nav::body_attitude(state.q_n_p, C_b_p); }
};

/// The epoch of a navigator's state at time t against a simulation's truth at t.
NavEpoch epoch_against(double t, const nav::NavState& state, const imu::TruthState& truth);

/// Called with each output epoch (rows of a CSV, a series in memory).
using EpochSink = std::function<void(const NavEpoch&)>;
/// Called now and then with samples done and the total (0 if unknown); return false to stop,
/// and the pipeline throws Cancelled.
using ProgressFn = std::function<bool(std::int64_t done, std::int64_t total)>;

/// A pipeline stopped by its ProgressFn.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Running maxima of the errors.
struct ErrorStatistics {
  Vec3 max_abs_dv = Vec3::Zero();    ///< per ENU axis [m/s]
  double max_horizontal = 0.0;       ///< max horizontal position error [m]
  double final_horizontal = 0.0;     ///< at the last comparison [m]
  double max_att = 0.0;              ///< max |φ| [rad]
  Vec3 max_abs_phi = Vec3::Zero();   ///< per ENU axis [rad]
  std::int64_t compared = 0;         ///< comparisons made
  void add(const Vec3& dpos_enu, const Vec3& dv_n, const Vec3& phi);
};

}  // namespace rinskit::pipeline
