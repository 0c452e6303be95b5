#pragma once
// Helpers for the imu tests: small schemes, and a brute-force reference integration of the
// truth that uses only RinsScenario::at() (the lead's TurntableMotion kinematics), composite
// Gauss–Legendre on pieces split at every breakpoint.
#include <algorithm>
#include <cmath>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/increments.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::imu::test {

inline rotation::Step make_step(rotation::AxisSpec axis, double angle, double rate, double acc, double dwell) {
  rotation::Step s;
  s.axis = axis;
  s.angle = angle;
  s.rate = rate;
  s.acceleration = acc;
  s.dwell = dwell;
  return s;
}

/// A turntable with the inner axis along IMU x and the outer axis along body `outer`.
inline rotation::Scheme make_scheme(std::vector<rotation::Step> steps, Vec3 outer = Vec3::UnitY()) {
  rotation::Scheme s;
  s.name = "test";
  s.turntable.inner_axis_p = Vec3::UnitX();
  s.turntable.outer_axis_b = outer;
  s.steps = std::move(steps);
  return s;
}

inline BaseMotion site(double lat_deg = 34.0) {
  BaseMotion b;
  b.position.lat = lat_deg * units::deg;
  b.position.lon = 108.0 * units::deg;
  b.position.h = 400.0;
  return b;
}

/// Every time in (ta, tb) where the turntable's motion is not smooth.
inline std::vector<double> breakpoints(const RinsScenario& sc, double ta, double tb) {
  std::vector<double> out{ta, tb};
  const auto& tm = sc.turntable();
  const double T = tm.period();
  if (T > 0) {
    for (long p = static_cast<long>(std::floor(ta / T)); p * T <= tb; ++p) {
      for (const auto& r : tm.steps()) {
        const double t0 = p * T + r.t_start;
        for (double b : {t0, t0 + r.profile.t_accel, t0 + r.profile.t_accel + r.profile.t_cruise,
                         p * T + r.t_dwell, p * T + r.t_end})
          if (b > ta && b < tb) out.push_back(b);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// ∫ of the truth over [ta, tb] with `sub` sub-intervals of 8-point GL per smooth piece.
inline IntervalIntegrals brute_force(const RinsScenario& sc, double ta, double tb, const Mat3& lever = Mat3::Zero(),
                                     int sub = 4) {
  IntervalIntegrals acc;
  const GaussLegendre& g = gauss_legendre(8);
  const std::vector<double> b = breakpoints(sc, ta, tb);
  for (size_t i = 0; i + 1 < b.size(); ++i) {
    const double h = (b[i + 1] - b[i]) / sub;
    for (int s = 0; s < sub; ++s) {
      const double a = b[i] + s * h;
      for (int j = 0; j < g.n; ++j) {
        const double w = 0.5 * h * g.w[j];
        const TruthState st = sc.at(a + 0.5 * h * (1.0 + g.x[j]));
        acc.dtheta += w * st.w_ip_p;
        acc.dv += w * st.f_ip_p;
        for (int k = 0; k < 3; ++k) {
          const Vec3 r = lever.col(k);
          const Vec3 l = st.dw_ip_p.cross(r) + st.w_ip_p.cross(st.w_ip_p.cross(r));
          acc.dv_lever.col(k) += w * l;
          const double fk = st.f_ip_p(k) + l(k);
          acc.f2(k) += w * fk * fk;
        }
      }
    }
  }
  return acc;
}

}  // namespace rinskit::imu::test
