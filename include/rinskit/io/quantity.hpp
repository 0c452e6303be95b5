#pragma once
/// @file
/// Quantities with units, as users write them in files and on the command line:
/// "9 deg/s", "60 s", "0.01 deg/h", "5 arcsec", "50 ug", "10 ppm", "3d". A bare number
/// where a unit is needed is an error that names the expected unit.
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rinskit::io {

/// Physical dimension of a quantity; each has an SI unit used inside rinskit.
enum class Dimension {
  kAngle,                ///< rad
  kAngularRate,          ///< rad/s
  kAngularAcceleration,  ///< rad/s²
  kTime,                 ///< s
  kLength,               ///< m
  kVelocity,             ///< m/s
  kAcceleration,         ///< m/s² (specific force, bias)
  kRatio,                ///< 1 (scale factor)
  kFrequency,            ///< Hz
  kAngleRandomWalk,      ///< rad/√s
  kVelocityRandomWalk,   ///< (m/s)/√s
  kRateRandomWalk,       ///< (rad/s)/√s
  kAccelRandomWalk,      ///< (m/s²)/√s
  kNonlinearity,         ///< 1/(m/s²): the coefficient of f² in a specific-force error
  kRatioRandomWalk,      ///< 1/√s: a scale factor's or misalignment's random walk
};

/// Thrown for a malformed quantity; what() says what was expected.
class QuantityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parse text such as "9 deg/s" into SI for the given dimension.
/// @throws QuantityError on a bare number, an unknown unit, a unit of another dimension,
///         or a non-finite number. The message lists the units accepted.
double parse_quantity(std::string_view text, Dimension dim);

/// A geographic angle on the command line (latitude, longitude, heading): a bare number is
/// taken as degrees, as this field writes them (`--latitude 34`); a unit may be given.
/// @throws QuantityError as parse_quantity.
double parse_degrees(std::string_view text);

/// The units accepted for a dimension, for messages and docs, e.g. "deg/s, rad/s, deg/h".
std::string accepted_units(Dimension dim);

/// Human name of a dimension ("angular rate").
std::string_view dimension_name(Dimension dim);

/// Value in the given unit (must be a unit of the dimension): SI / factor.
double to_unit(double value_si, std::string_view unit, Dimension dim);

}  // namespace rinskit::io
