#pragma once
/// @file
/// Unit constants: multiply a value in the named unit to get SI, divide to get it back.
/// These are the only unit conversions in rinskit; files are parsed by io/quantity.hpp.
#include <numbers>

namespace rinskit::units {

inline constexpr double pi = std::numbers::pi;
inline constexpr double rad = 1.0;
inline constexpr double deg = pi / 180.0;
inline constexpr double arcmin = deg / 60.0;
inline constexpr double arcsec = deg / 3600.0;
inline constexpr double s = 1.0;
inline constexpr double minute = 60.0;
inline constexpr double hour = 3600.0;
inline constexpr double day = 86400.0;
inline constexpr double m = 1.0;
inline constexpr double cm = 0.01;
inline constexpr double mm = 0.001;
inline constexpr double km = 1000.0;
inline constexpr double nmi = 1852.0;
/// Conventional standard gravity, used only for g, mg and µg as units (not for navigation).
inline constexpr double g0 = 9.80665;
inline constexpr double mg = 1e-3 * g0;
inline constexpr double ug = 1e-6 * g0;
inline constexpr double ppm = 1e-6;
inline constexpr double deg_per_s = deg / s;
inline constexpr double deg_per_h = deg / hour;
inline constexpr double deg_per_sqrt_h = deg / 60.0;  // deg/√h = deg/√(3600 s) = (deg/60)/√s
inline constexpr double ug_per_sqrt_hz = ug;          // (m/s²)/√Hz = (m/s)/√s
inline constexpr double ug_per_g2 = ug / (g0 * g0);

}  // namespace rinskit::units
