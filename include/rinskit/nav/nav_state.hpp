#pragma once
/// @file
/// The navigation state of a strapdown INS whose computation runs in the IMU frame p, and the
/// error measures used to compare it with a truth (math/conventions.hpp for frames and signs).
#include <cstdint>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::nav {

/// State after `index` samples: attitude of p in n (ENU), ground velocity in n, geodetic position.
/// Invariant: q_n_p is a unit quaternion. Time is t0 + index·dt (never accumulated).
struct NavState {
  std::int64_t index = 0;         ///< samples integrated since the navigation started
  Quat q_n_p = Quat::Identity();  ///< v_n = q_n_p · v_p · q_n_p*
  Vec3 v_n = Vec3::Zero();        ///< ground velocity, ENU [m/s]
  earth::Geodetic pos;            ///< latitude, longitude [rad], height [m]
};

/// Body attitude from the IMU attitude and the gimbal attitude: C_n_b = C_n_p · C_b_pᵀ.
Mat3 body_attitude(const Quat& q_n_p, const Mat3& C_b_p);

/// Misalignment φ [rad] of an estimated attitude against the truth, in n, with the sign of
/// math/conventions.hpp: C_n'_p = (I − [φ×])·C_n_p, so φ = −log(C_n'_p · C_n_pᵀ).
Vec3 misalignment(const Mat3& C_n_p_est, const Mat3& C_n_p_true);

/// Position error (estimate − truth) in local ENU metres at the truth's position:
/// (Δlon·(R_N+h)·cos L, Δlat·(R_M+h), Δh). Accurate for errors ≪ the Earth radius.
Vec3 position_error_enu(const earth::Geodetic& est, const earth::Geodetic& truth);

/// The position d_enu [m] (E, N, U) away from p, to first order (the inverse of
/// position_error_enu at p: exact to (|d|/R)², 1e-13 of |d| for a lever arm of metres).
earth::Geodetic offset_enu(const earth::Geodetic& p, const Vec3& d_enu);

}  // namespace rinskit::nav
