#pragma once
/// @file
/// Exact IMU increment generators for the navigation tests (no simulator needed):
///  - a static base on the rotating Earth: ω_ip^p = C_p_n·ω_ie^n and f^p = C_p_n·(0,0,γ) are
///    constant, so Δθ = ω·dt and Δv = f·dt exactly;
///  - an IMU turning at a constant rate r about a fixed IMU axis u on a static base:
///    C_n_p(t) = C_n_p0·R(u, r·t), ω_ip^p = r·u + R(u,−rt)·C_p_n0·ω_ie^n, f^p = R(u,−rt)·C_p_n0·g_up,
///    integrated in closed form over each interval (∫R(u,−rt)dt by Rodrigues' formula).
#include <cmath>
#include <cstdint>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/types.hpp"

namespace rinskit::test {

/// Static IMU at `site` with attitude C_n_p.
struct StaticMotion {
  earth::Geodetic site;
  Mat3 C_n_p = Mat3::Identity();
  double dt = 0.01;

  Vec3 dtheta() const { return C_n_p.transpose() * earth::w_ie_n(site.lat) * dt; }
  Vec3 dv() const { return C_n_p.transpose() * Vec3(0.0, 0.0, earth::normal_gravity(site.lat, site.h)) * dt; }
};

/// IMU turning at rate r [rad/s] about the unit IMU axis u on a static base.
struct RotatingMotion {
  earth::Geodetic site;
  Mat3 C_n_p0 = Mat3::Identity();
  Vec3 axis_p = Vec3::UnitX();
  double rate = 0.0;
  double dt = 0.01;

  /// True C_n_p at the end of sample k (time (k+1)·dt).
  Mat3 C_n_p(std::int64_t k) const {
    return C_n_p0 * rotation_matrix(axis_p, rate * dt * static_cast<double>(k + 1));
  }
  /// ∫ R(u, −r t) dt over sample k, evaluated without cancellation.
  Mat3 integral_R(std::int64_t k) const {
    const Mat3 K = skew(axis_p);
    const double h = dt;
    const double am = rate * dt * (static_cast<double>(k) + 0.5);  // r·t at mid-interval
    const double x = 0.5 * rate * h;
    const double x2 = x * x;
    // sinc x and 1 − sinc x by series when small.
    const double one_minus_sinc = std::abs(x) < 1e-2
                                      ? x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0)))
                                      : 1.0 - std::sin(x) / x;
    const double sinc = 1.0 - one_minus_sinc;
    const double cm = std::cos(am), sm = std::sin(am);
    const double s_half = std::sin(0.5 * am);
    const double int_sin = -h * sm * sinc;                                       // ∫ sin(−rt)
    const double int_1mcos = h * (2.0 * s_half * s_half + cm * one_minus_sinc);  // ∫ 1 − cos(rt)
    return h * Mat3::Identity() + int_sin * K + int_1mcos * K * K;
  }
  void increments(std::int64_t k, Vec3& dtheta, Vec3& dv) const {
    const Mat3 I = integral_R(k);
    const Mat3 C_p_n0 = C_n_p0.transpose();
    dtheta = rate * dt * axis_p + I * (C_p_n0 * earth::w_ie_n(site.lat));
    dv = I * (C_p_n0 * Vec3(0.0, 0.0, earth::normal_gravity(site.lat, site.h)));
  }
};

/// A swaying base (moored ship): pitch, roll and yaw oscillate, att(t) = att0 + A·sin(2πt/P),
/// C_n_p(t) = a2m(att(t)) with the IMU fixed in the body and at the origin, so f^p = C_p_n·(0,0,γ)
/// and ω_ip^p = C_p_n·ω_ie^n + ω_nb^b from the analytic Euler rates. Increments by 5-point
/// Gauss–Legendre over each interval (the integrands are smooth; error ≪ 1e-16 relative).
struct SwayingMotion {
  earth::Geodetic site;
  Vec3 att0 = Vec3::Zero();             // pitch, roll, yaw [rad]
  Vec3 amplitude = Vec3::Zero();        // [rad]
  Vec3 period = Vec3(10.0, 8.0, 12.0);  // [s]
  double dt = 0.01;

  Vec3 att(double t, Vec3* rate = nullptr) const {
    Vec3 a;
    for (int i = 0; i < 3; ++i) {
      const double w = 2.0 * M_PI / period(i);
      a(i) = att0(i) + amplitude(i) * std::sin(w * t);
      if (rate) (*rate)(i) = amplitude(i) * w * std::cos(w * t);
    }
    return a;
  }
  Mat3 C_n_p_at(double t) const { return a2m(att(t)); }
  Mat3 C_n_p(std::int64_t k) const { return C_n_p_at(static_cast<double>(k + 1) * dt); }
  void increments(std::int64_t k, Vec3& dtheta, Vec3& dv) const {
    static constexpr double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                    0.9061798459386640};
    static constexpr double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                    0.4786286704993665, 0.2369268850561891};
    const Vec3 w_ie = earth::w_ie_n(site.lat);
    const Vec3 g_up(0.0, 0.0, earth::normal_gravity(site.lat, site.h));
    const double mid = (static_cast<double>(k) + 0.5) * dt, half = 0.5 * dt;
    dtheta.setZero();
    dv.setZero();
    for (int j = 0; j < 5; ++j) {
      const double t = mid + half * x[j];
      Vec3 r;
      const Vec3 a = att(t, &r);
      const double sp = std::sin(a.x()), cp = std::cos(a.x()), sr = std::sin(a.y()), cr = std::cos(a.y());
      const Vec3 w_nb_b(cr * r.x() - sr * cp * r.z(), r.y() + sp * r.z(), sr * r.x() + cr * cp * r.z());
      const Mat3 C_p_n = a2m(a).transpose();
      dtheta += (half * w[j]) * (C_p_n * w_ie + w_nb_b);
      dv += (half * w[j]) * (C_p_n * g_up);
    }
  }
};

}  // namespace rinskit::test
