#pragma once
/// @file
/// WGS-84 Earth model: constants, radii of curvature, Earth rate and transport rate in the
/// ENU navigation frame, and normal gravity (Somigliana with the WGS-84 height series).
/// Source: NIMA TR8350.2 (WGS-84), 3rd ed., sections 3 and 4.
#include "rinskit/math/types.hpp"

namespace rinskit::earth {

inline constexpr double kA = 6378137.0;                ///< semi-major axis [m]
inline constexpr double kF = 1.0 / 298.257223563;      ///< flattening
inline constexpr double kE2 = kF * (2.0 - kF);         ///< first eccentricity squared
inline constexpr double kB = kA * (1.0 - kF);          ///< semi-minor axis [m]
inline constexpr double kOmegaIe = 7.292115e-5;        ///< Earth rate [rad/s]
inline constexpr double kGm = 3.986004418e14;          ///< GM [m³/s²]
inline constexpr double kGammaE = 9.7803253359;        ///< normal gravity at the equator [m/s²]
inline constexpr double kGammaP = 9.8321849378;        ///< normal gravity at the pole [m/s²]
inline constexpr double kSomiglianaK = (kB * kGammaP) / (kA * kGammaE) - 1.0;
inline constexpr double kM = kOmegaIe * kOmegaIe * kA * kA * kB / kGm;

/// Geodetic position: latitude and longitude [rad], height above the ellipsoid [m].
struct Geodetic {
  double lat = 0.0;
  double lon = 0.0;
  double h = 0.0;
};

/// Meridian radius of curvature R_M (north-south) at latitude lat [m].
double meridian_radius(double lat);
/// Prime-vertical radius of curvature R_N (east-west) at latitude lat [m].
double prime_vertical_radius(double lat);
/// Normal gravity magnitude at latitude lat and height h [m/s²] (positive number).
double normal_gravity(double lat, double h);
/// Gravity vector in ENU: (0, 0, −γ).
Vec3 gravity_n(double lat, double h);
/// Earth rate in ENU: (0, Ω cos L, Ω sin L).
Vec3 w_ie_n(double lat);
/// Transport rate in ENU for ground velocity v_n: (−vN/(RM+h), vE/(RN+h), vE tanL/(RN+h)).
Vec3 w_en_n(const Geodetic& pos, const Vec3& v_n);
/// ECEF position of a geodetic point [m].
Vec3 geodetic_to_ecef(const Geodetic& pos);
/// C_e_n: ENU axes in ECEF coordinates at (lat, lon).
Mat3 C_e_n(double lat, double lon);

}  // namespace rinskit::earth
