#pragma once
/// @file
/// The body rate of a body whose attitude is given by PSINS-order Euler angles
/// (math/conventions.hpp: C_n_b = Rz(ψ)·Rx(θ)·Ry(γ), att = (pitch θ, roll γ, yaw ψ)), from the
/// angles' first and second time derivatives: one formula for every analytic motion (the
/// swaying base, the vehicle on a trajectory).
#include "rinskit/math/types.hpp"

namespace rinskit {

/// ω_nb^b = Ry(γ)ᵀ[Rx(θ)ᵀ(0,0,ψ̇) + (θ̇,0,0)] + (0,γ̇,0) and its time derivative.
/// @param att, datt, ddatt  (θ, γ, ψ) [rad], their rates [rad/s] and accelerations [rad/s²]
void euler_body_rate(const Vec3& att, const Vec3& datt, const Vec3& ddatt, Vec3* w_nb_b, Vec3* dw_nb_b);

}  // namespace rinskit
