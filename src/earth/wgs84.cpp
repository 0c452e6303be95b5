#include "rinskit/earth/wgs84.hpp"

#include <cmath>

namespace rinskit::earth {

double meridian_radius(double lat) {
  const double s = std::sin(lat);
  const double w = 1.0 - kE2 * s * s;
  return kA * (1.0 - kE2) / (w * std::sqrt(w));
}

double prime_vertical_radius(double lat) {
  const double s = std::sin(lat);
  return kA / std::sqrt(1.0 - kE2 * s * s);
}

double normal_gravity(double lat, double h) {
  const double s2 = std::sin(lat) * std::sin(lat);
  const double g0 = kGammaE * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kE2 * s2);
  // TR8350.2 eq. 4-3: second-order expansion in height.
  return g0 * (1.0 - 2.0 / kA * (1.0 + kF + kM - 2.0 * kF * s2) * h + 3.0 / (kA * kA) * h * h);
}

Vec3 gravity_n(double lat, double h) { return Vec3(0.0, 0.0, -normal_gravity(lat, h)); }

Vec3 w_ie_n(double lat) { return Vec3(0.0, kOmegaIe * std::cos(lat), kOmegaIe * std::sin(lat)); }

Vec3 w_en_n(const Geodetic& pos, const Vec3& v_n) {
  const double rm = meridian_radius(pos.lat) + pos.h;
  const double rn = prime_vertical_radius(pos.lat) + pos.h;
  return Vec3(-v_n.y() / rm, v_n.x() / rn, v_n.x() * std::tan(pos.lat) / rn);
}

Vec3 geodetic_to_ecef(const Geodetic& pos) {
  const double rn = prime_vertical_radius(pos.lat);
  const double cl = std::cos(pos.lat);
  return Vec3((rn + pos.h) * cl * std::cos(pos.lon), (rn + pos.h) * cl * std::sin(pos.lon),
              (rn * (1.0 - kE2) + pos.h) * std::sin(pos.lat));
}

Mat3 C_e_n(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Mat3 C;
  // Columns: East, North, Up in ECEF.
  C << -so, -sl * co, cl * co,  //
      co, -sl * so, cl * so,    //
      0.0, cl, sl;
  return C;
}

}  // namespace rinskit::earth
