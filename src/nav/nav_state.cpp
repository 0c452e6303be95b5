#include "rinskit/nav/nav_state.hpp"

#include <cmath>

#include "rinskit/math/so3.hpp"

namespace rinskit::nav {

Mat3 body_attitude(const Quat& q_n_p, const Mat3& C_b_p) {
  return q_n_p.toRotationMatrix() * C_b_p.transpose();
}

Vec3 misalignment(const Mat3& C_n_p_est, const Mat3& C_n_p_true) {
  return -m2rv(C_n_p_est * C_n_p_true.transpose());
}

Vec3 position_error_enu(const earth::Geodetic& est, const earth::Geodetic& truth) {
  const double rm = earth::meridian_radius(truth.lat) + truth.h;
  const double rn = earth::prime_vertical_radius(truth.lat) + truth.h;
  const double dlon = std::remainder(est.lon - truth.lon, 2.0 * M_PI);
  return Vec3(dlon * rn * std::cos(truth.lat), (est.lat - truth.lat) * rm, est.h - truth.h);
}

earth::Geodetic offset_enu(const earth::Geodetic& p, const Vec3& d) {
  const double rm = earth::meridian_radius(p.lat) + p.h;
  const double rn = earth::prime_vertical_radius(p.lat) + p.h;
  return {p.lat + d.y() / rm, p.lon + d.x() / (rn * std::cos(p.lat)), p.h + d.z()};
}

}  // namespace rinskit::nav
