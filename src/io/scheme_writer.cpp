#include "rinskit/io/scheme_writer.hpp"

#include <cmath>
#include <fmt/format.h>

#include "rinskit/io/toml_util.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::io {
namespace {

std::string number(double v) { return fmt::format("{:.12g}", v); }

// "x", "-y" / "N", "-U" for a unit vector along an axis.
std::string axis_name(const Vec3& v, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(v(j)) - 1.0) < 1e-9) return fmt::format("{}{}", v(j) < 0 ? "-" : "", names[j]);
  throw rotation::SchemeError(-1, "turntable", "a scheme file names gimbal axes along the frame axes only");
}

}  // namespace

std::string format_scheme(const rotation::Scheme& s, const std::vector<std::string>& comments) {
  const rotation::TurntableMotion motion(s);  // checks the scheme, resolves the gimbals
  std::string out;
  for (const std::string& c : comments) out += fmt::format("# {}\n", c);
  out += fmt::format("name = {}\n", toml_string(s.name));
  if (!s.description.empty()) out += fmt::format("description = {}\n", toml_string(s.description));
  if (!s.source.empty()) out += fmt::format("source = {}\n", toml_string(s.source));
  const rotation::Step first = s.steps.empty() ? rotation::Step{{}, 0.0, rotation::kDefaultRate,
                                                               rotation::kDefaultAcceleration, rotation::kDefaultDwell, 0}
                                               : s.steps.front();
  out += fmt::format("\n[defaults]\nrate = \"{} deg/s\"\nacceleration = \"{} deg/s^2\"\ndwell = \"{} s\"\n",
                     number(first.rate / units::deg), number(first.acceleration / units::deg), number(first.dwell));
  const rotation::Turntable& tt = s.turntable;
  std::string att;
  for (int k = 0; k < 3; ++k) {
    if (k > 0) att += ',';
    att += axis_name(tt.C_b_p0.col(k), "ENU");
  }
  out += fmt::format("\n[turntable]\ninner_axis = \"{}\"\nouter_axis = \"{}\"\ninitial_attitude = \"{}\"\n",
                     axis_name(tt.inner_axis_p, "xyz"), axis_name(tt.outer_axis_b, "ENU"), att);
  if (std::isfinite(tt.max_rate)) out += fmt::format("max_rate = \"{} deg/s\"\n", number(tt.max_rate / units::deg));
  if (std::isfinite(tt.max_acceleration))
    out += fmt::format("max_acceleration = \"{} deg/s^2\"\n", number(tt.max_acceleration / units::deg));
  if (tt.heading_isolation) out += "heading_isolation = true\n";
  for (size_t k = 0; k < s.steps.size(); ++k) {
    const rotation::Step& st = s.steps[k];
    const rotation::ResolvedStep& r = motion.steps()[k];
    out += fmt::format("\n[[step]]  # {}: {} gimbal {:+g} deg, then {}\naxis = \"{}\"\nangle = \"{} deg\"\n", k + 1,
                       r.gimbal == rotation::Gimbal::kInner ? "inner" : "outer", r.gimbal_delta / units::deg,
                       rotation::describe_attitude(r.C_b_p_end), rotation::to_string(st.axis), number(st.angle / units::deg));
    if (st.rate != first.rate) out += fmt::format("rate = \"{} deg/s\"\n", number(st.rate / units::deg));
    if (st.acceleration != first.acceleration)
      out += fmt::format("acceleration = \"{} deg/s^2\"\n", number(st.acceleration / units::deg));
    if (st.dwell != first.dwell) out += fmt::format("dwell = \"{} s\"\n", number(st.dwell));
  }
  return out;
}

}  // namespace rinskit::io
