#pragma once
/// @file
/// SO(3) primitives as free functions: skew, Rodrigues, exp/log maps for DCMs and Hamilton
/// quaternions, and the pitch-roll-yaw attitude angles of math/conventions.hpp.
#include "rinskit/math/types.hpp"

namespace rinskit {

/// [v×], so that skew(a)·b = a × b.
Mat3 skew(const Vec3& v);

/// R(u, α): active right-handed rotation by angle α [rad] about the unit axis u.
Mat3 rotation_matrix(const Vec3& unit_axis, double angle);

/// exp map: the DCM of rotation vector rv (axis·angle). Exact, with a series near 0.
Mat3 rv2m(const Vec3& rv);
/// log map: the rotation vector of a DCM, |rv| ≤ π. Robust near 0 and near π.
Vec3 m2rv(const Mat3& C);
/// exp map to a Hamilton quaternion with w ≥ 0 for |rv| ≤ π.
Quat rv2q(const Vec3& rv);
/// log map of a unit quaternion, |rv| ≤ π (q and −q give the same vector).
Vec3 q2rv(const Quat& q);
/// Quaternion of a DCM (Shepperd's method), normalised, w ≥ 0.
Quat m2q(const Mat3& C);
/// DCM of a unit quaternion.
Mat3 q2m(const Quat& q);

/// Attitude angles att = (pitch θ, roll γ, yaw ψ) [rad] → C_n_b = Rz(ψ)·Rx(θ)·Ry(γ).
Mat3 a2m(const Vec3& att);
/// Inverse of a2m: pitch in [−π/2, π/2], roll and yaw in (−π, π].
Vec3 m2a(const Mat3& C_n_b);
/// Heading (clockwise from North, [0, 2π)) from yaw (counter-clockwise from North).
double yaw_to_heading(double yaw);
/// Yaw in (−π, π] from heading (clockwise from North).
double heading_to_yaw(double heading);

/// Nearest orthonormal matrix (polar decomposition by SVD).
Mat3 orthonormalize(const Mat3& C);
/// Largest |C^T C − I| element: how far C is from orthonormal.
double orthonormality_error(const Mat3& C);

/// Wrap an angle to (−π, π].
double wrap_pi(double angle);

}  // namespace rinskit
