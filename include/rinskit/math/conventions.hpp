#pragma once
/// @file
/// The conventions of rinskit, fixed once. docs/conventions.md explains them at length.
///
/// Frames
///  - i: inertial; e: Earth (ECEF); n: navigation, local level ENU (x East, y North, z Up).
///  - b: body (vehicle / turntable base), x right, y forward, z up. When the body is level
///    with heading North, b coincides with n, so its axes are also called E, N, U.
///  - p: IMU (platform) frame, the sensitive axes of the gyro/accelerometer triad.
///  - Gimbals: the outer axis is fixed in b, the inner axis is fixed in p, so
///    C_b_p(θo, θi) = R(a_outer_b, θo) · C_b_p0 · R(u_inner_p, θi).
/// Rotation matrices
///  - C_a_b is the paper's C_b^a: it maps coordinates in b to coordinates in a,
///    v_a = C_a_b · v_b. C_n_p is C_p^n. Chains read left to right: C_n_p = C_n_b · C_b_p.
///  - R(u, α) is the active right-handed rotation by α about unit axis u (Rodrigues).
///    A rotation of the IMU about an axis fixed in p post-multiplies: C_n_p ← C_n_p·R(u,α);
///    about an axis fixed in n or b it pre-multiplies: C_n_p ← R(a,α)·C_n_p.
/// Quaternions
///  - Hamilton, q_n_p rotates p-coordinates into n: v_n = q_n_p · v_p · q_n_p*.
///    Files write [w, x, y, z].
/// Angular rates
///  - w_ab_c is the rate of frame b relative to a, resolved in c (paper ω_ab^c).
/// Attitude angles (body or IMU relative to n), PSINS/Chinese-textbook order:
///  - pitch θ about x, roll γ about y, yaw ψ about z: C_n_b = Rz(ψ)·Rx(θ)·Ry(γ).
///  - yaw ψ is counter-clockwise (towards West) from North; heading = −ψ is clockwise from
///    North (towards East), in [0°, 360°). Users see heading; yaw is used internally.
/// Misalignment φ (attitude error)
///  - the computed frame n' relates to the true n by C_n'_p = (I − [φ×])·C_n_p, φ in n.
///    So φ̇ = −w_in_n×φ + δw_in_n − C_n_p·δw_ip_p (Titterton & Weston; paper eq. 1).
/// Velocity and position errors are computed minus true.
/// Units: SI inside (rad, rad/s, m/s², s, m; scale factors as plain ratios). User units
/// appear only in files and output (see math/units.hpp).
namespace rinskit::conventions {

/// Index of the navigation axes in ENU.
inline constexpr int kEast = 0;
inline constexpr int kNorth = 1;
inline constexpr int kUp = 2;

}  // namespace rinskit::conventions
