#include "rinskit/io/quantity.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fmt/format.h>

#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
namespace u = rinskit::units;

struct UnitDef {
  std::string_view name;
  Dimension dim;
  double factor;  // SI value of one unit
};

// The first entry of each dimension is its preferred unit in messages.
constexpr double kSqrtH = 60.0;  // √(3600 s)
const UnitDef kUnits[] = {
    {"deg", Dimension::kAngle, u::deg},
    {"rad", Dimension::kAngle, 1.0},
    {"mrad", Dimension::kAngle, 1e-3},
    {"urad", Dimension::kAngle, 1e-6},
    {"arcmin", Dimension::kAngle, u::arcmin},
    {"arcsec", Dimension::kAngle, u::arcsec},
    {"deg/s", Dimension::kAngularRate, u::deg},
    {"rad/s", Dimension::kAngularRate, 1.0},
    {"deg/min", Dimension::kAngularRate, u::deg / 60.0},
    {"deg/h", Dimension::kAngularRate, u::deg_per_h},
    {"arcsec/s", Dimension::kAngularRate, u::arcsec},
    {"deg/s^2", Dimension::kAngularAcceleration, u::deg},
    {"rad/s^2", Dimension::kAngularAcceleration, 1.0},
    {"s", Dimension::kTime, 1.0},
    {"ms", Dimension::kTime, 1e-3},
    {"min", Dimension::kTime, u::minute},
    {"h", Dimension::kTime, u::hour},
    {"d", Dimension::kTime, u::day},
    {"m", Dimension::kLength, 1.0},
    {"cm", Dimension::kLength, u::cm},
    {"mm", Dimension::kLength, u::mm},
    {"km", Dimension::kLength, u::km},
    {"nmi", Dimension::kLength, u::nmi},
    {"m/s", Dimension::kVelocity, 1.0},
    {"km/h", Dimension::kVelocity, 1000.0 / 3600.0},
    {"kn", Dimension::kVelocity, u::nmi / 3600.0},
    {"ug", Dimension::kAcceleration, u::ug},
    {"mg", Dimension::kAcceleration, u::mg},
    {"g", Dimension::kAcceleration, u::g0},
    {"m/s^2", Dimension::kAcceleration, 1.0},
    {"ppm", Dimension::kRatio, u::ppm},
    {"ppb", Dimension::kRatio, 1e-9},
    {"%", Dimension::kRatio, 1e-2},
    {"1", Dimension::kRatio, 1.0},
    {"Hz", Dimension::kFrequency, 1.0},
    {"kHz", Dimension::kFrequency, 1e3},
    {"deg/sqrt(h)", Dimension::kAngleRandomWalk, u::deg / kSqrtH},
    {"rad/sqrt(s)", Dimension::kAngleRandomWalk, 1.0},
    {"deg/h/sqrt(Hz)", Dimension::kAngleRandomWalk, u::deg_per_h},
    {"ug/sqrt(Hz)", Dimension::kVelocityRandomWalk, u::ug},
    {"m/s/sqrt(h)", Dimension::kVelocityRandomWalk, 1.0 / kSqrtH},
    {"m/s/sqrt(s)", Dimension::kVelocityRandomWalk, 1.0},
    {"deg/h/sqrt(h)", Dimension::kRateRandomWalk, u::deg_per_h / kSqrtH},
    {"rad/s/sqrt(s)", Dimension::kRateRandomWalk, 1.0},
    {"ug/sqrt(h)", Dimension::kAccelRandomWalk, u::ug / kSqrtH},
    {"m/s^2/sqrt(s)", Dimension::kAccelRandomWalk, 1.0},
    {"ppm/sqrt(h)", Dimension::kRatioRandomWalk, u::ppm / kSqrtH},
    {"ppm/sqrt(s)", Dimension::kRatioRandomWalk, u::ppm},
    {"1/sqrt(s)", Dimension::kRatioRandomWalk, 1.0},
    {"ug/g^2", Dimension::kNonlinearity, u::ug_per_g2},
    {"1/(m/s^2)", Dimension::kNonlinearity, 1.0},
};

// Spellings users type that mean the same unit.
std::string normalize_unit(std::string_view in) {
  std::string s;
  for (size_t i = 0; i < in.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(in[i]);
    if (c == ' ' || c == '\t') continue;
    // UTF-8 µ (C2 B5), μ (CE BC), ° (C2 B0), ″ (E2 80 B3), ′ (E2 80 B2), √ (E2 88 9A), ² (C2 B2)
    auto rest = in.substr(i);
    if (rest.starts_with("\xC2\xB5") || rest.starts_with("\xCE\xBC")) { s += 'u'; ++i; continue; }
    if (rest.starts_with("\xC2\xB0")) { s += "deg"; ++i; continue; }
    if (rest.starts_with("\xC2\xB2")) { s += "^2"; ++i; continue; }
    if (rest.starts_with("\xE2\x80\xB3")) { s += "arcsec"; i += 2; continue; }
    if (rest.starts_with("\xE2\x80\xB2")) { s += "arcmin"; i += 2; continue; }
    if (rest.starts_with("\xE2\x88\x9A")) {  // √h → sqrt(h)
      i += 3;
      std::string arg;
      while (i < in.size() && std::isalpha(static_cast<unsigned char>(in[i]))) arg += in[i++];
      --i;
      s += "sqrt(" + arg + ")";
      continue;
    }
    s += static_cast<char>(c);
  }
  static const std::pair<std::string_view, std::string_view> kAlias[] = {
      {"degrees", "deg"}, {"degree", "deg"}, {"dph", "deg/h"}, {"dps", "deg/s"},
      {"sec", "s"}, {"hr", "h"}, {"hour", "h"}, {"hours", "h"}, {"day", "d"}, {"days", "d"},
      {"minutes", "min"}, {"deg/hr", "deg/h"}, {"m/s2", "m/s^2"}, {"deg/s2", "deg/s^2"},
      {"rad/s2", "rad/s^2"}, {"dpsh", "deg/sqrt(h)"}, {"ugpsHz", "ug/sqrt(Hz)"},
      {"arcseconds", "arcsec"}, {"as", "arcsec"}, {"\"", "arcsec"}, {"'", "arcmin"},
      {"hz", "Hz"}, {"deg/sqrt(hr)", "deg/sqrt(h)"}, {"ug/sqrt(hz)", "ug/sqrt(Hz)"},
  };
  for (const auto& [from, to] : kAlias)
    if (s == from) return std::string(to);
  return s;
}

const UnitDef* find_unit(std::string_view name) {
  for (const auto& d : kUnits)
    if (d.name == name) return &d;
  return nullptr;
}
}  // namespace

std::string_view dimension_name(Dimension dim) {
  switch (dim) {
    case Dimension::kAngle: return "angle";
    case Dimension::kAngularRate: return "angular rate";
    case Dimension::kAngularAcceleration: return "angular acceleration";
    case Dimension::kTime: return "time";
    case Dimension::kLength: return "length";
    case Dimension::kVelocity: return "velocity";
    case Dimension::kAcceleration: return "acceleration";
    case Dimension::kRatio: return "ratio";
    case Dimension::kFrequency: return "frequency";
    case Dimension::kAngleRandomWalk: return "angle random walk";
    case Dimension::kVelocityRandomWalk: return "velocity random walk";
    case Dimension::kRateRandomWalk: return "rate random walk";
    case Dimension::kAccelRandomWalk: return "acceleration random walk";
    case Dimension::kNonlinearity: return "second-order nonlinearity";
    case Dimension::kRatioRandomWalk: return "scale-factor random walk";
  }
  return "?";
}

std::string accepted_units(Dimension dim) {
  std::string out;
  for (const auto& d : kUnits) {
    if (d.dim != dim) continue;
    if (!out.empty()) out += ", ";
    out += d.name;
  }
  return out;
}

double parse_quantity(std::string_view text, Dimension dim) {
  size_t b = 0;
  while (b < text.size() && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  std::string_view t = text.substr(b);
  double value = 0.0;
  // from_chars does not accept a leading '+'.
  std::string_view num = t;
  bool plus = false;
  if (!num.empty() && num.front() == '+') { num.remove_prefix(1); plus = true; }
  auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), value);
  if (ec != std::errc() || (plus && num.empty())) {
    throw QuantityError(fmt::format("expected a number with a unit of {} ({}), got '{}'",
                                    dimension_name(dim), accepted_units(dim), text));
  }
  if (!std::isfinite(value)) {
    throw QuantityError(fmt::format("expected a finite number, got '{}'", text));
  }
  const std::string unit = normalize_unit(std::string_view(ptr, num.data() + num.size() - ptr));
  if (unit.empty()) {
    throw QuantityError(fmt::format("'{}' has no unit: expected a unit of {} ({})", text,
                                    dimension_name(dim), accepted_units(dim)));
  }
  const UnitDef* d = find_unit(unit);
  if (d == nullptr) {
    throw QuantityError(fmt::format("unknown unit '{}' in '{}': expected a unit of {} ({})", unit,
                                    text, dimension_name(dim), accepted_units(dim)));
  }
  if (d->dim != dim) {
    throw QuantityError(fmt::format("unit '{}' is a unit of {}, expected a unit of {} ({})", unit,
                                    dimension_name(d->dim), dimension_name(dim),
                                    accepted_units(dim)));
  }
  const double si = value * d->factor;
  // A finite number can overflow in SI ("1e308 km"): an infinity must not pass as a value.
  if (!std::isfinite(si))
    throw QuantityError(fmt::format("'{}' is out of range: {} {} is not a finite number in SI units", text, value, d->name));
  return si;
}

double parse_degrees(std::string_view text) {
  std::string_view t = text;
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
  std::string_view num = t;
  if (!num.empty() && num.front() == '+') num.remove_prefix(1);
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), v);
  if (ec == std::errc() && ptr == num.data() + num.size()) {
    if (!std::isfinite(v)) throw QuantityError(fmt::format("expected a finite angle, got '{}'", text));
    return v * units::deg;
  }
  return parse_quantity(text, Dimension::kAngle);
}

double to_unit(double value_si, std::string_view unit, Dimension dim) {
  const UnitDef* d = find_unit(normalize_unit(unit));
  if (d == nullptr || d->dim != dim)
    throw QuantityError(fmt::format("'{}' is not a unit of {}", unit, dimension_name(dim)));
  return value_si / d->factor;
}

}  // namespace rinskit::io
