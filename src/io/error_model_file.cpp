#include "rinskit/io/error_model_file.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/toml_util.hpp"

namespace rinskit::io {
namespace {
using imu::ErrorTerm;

// Reads the [gyro] and [accel] tables: per-axis quantities, misalignment, lever arms.
class Reader {
 public:
  Reader(const TomlDoc& doc) : doc_(doc) {}

  double scalar(const toml::node& n, const std::string& field, Dimension dim) const {
    if (n.is_number())
      doc_.fail_at(n, field,
                   fmt::format("a bare number has no unit: write it as a string with a unit of {} ({})",
                               dimension_name(dim), accepted_units(dim)));
    if (!n.is_string())
      doc_.fail_at(n, field, fmt::format("expected a string with a unit of {} ({})", dimension_name(dim),
                                         accepted_units(dim)));
    try {
      return parse_quantity(n.as_string()->get(), dim);
    } catch (const QuantityError& e) {
      doc_.fail_at(n, field, e.what());
    }
  }

  /// One quantity for all three axes, or an array of three (x, y, z).
  Vec3 per_axis(const toml::table& t, const char* key, const std::string& prefix, Dimension dim,
                const Vec3& fallback) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return fallback;
    const std::string field = prefix + key;
    if (const toml::array* a = n->as_array()) {
      if (a->size() != 3)
        doc_.fail_at(*n, field, fmt::format("expected one quantity or an array of three (x, y, z), got {} values",
                                            a->size()));
      Vec3 v;
      for (int k = 0; k < 3; ++k) v(k) = scalar(*a->get(k), fmt::format("{}[{}]", field, k), dim);
      return v;
    }
    return Vec3::Constant(scalar(*n, field, dim));
  }

  /// Off-diagonal terms: one angle for all six, or a table of named terms (row = sensor axis,
  /// column = input axis: "yx" is the y sensor's sensitivity about x). Writes into *M.
  void misalignment(const toml::table& t, const std::string& prefix, Mat3* M) const {
    const toml::node* n = t.get("misalignment");
    if (n == nullptr) return;
    const std::string field = prefix + "misalignment";
    if (const toml::table* m = n->as_table()) {
      doc_.check_keys(*m, {"xy", "xz", "yx", "yz", "zx", "zy"}, field + ".");
      for (const auto& [k, v] : *m) {
        const std::string name(k.str());
        const int i = name[0] - 'x', j = name[1] - 'x';
        (*M)(i, j) = scalar(v, field + "." + name, Dimension::kAngle);
      }
      return;
    }
    const double a = scalar(*n, field, Dimension::kAngle);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) (*M)(i, j) = a;
  }

  /// Lever arms: a table { x = [...], y = [...], z = [...] }, each the position of that
  /// accelerometer from the rotation centre in IMU axes (three lengths).
  Mat3 lever_arm(const toml::table& t, const std::string& prefix) const {
    Mat3 r = Mat3::Zero();
    const toml::node* n = t.get("lever_arm");
    if (n == nullptr) return r;
    const std::string field = prefix + "lever_arm";
    const toml::table* m = n->as_table();
    if (m == nullptr)
      doc_.fail_at(*n, field, "expected a table { x = [3 lengths], y = [...], z = [...] }");
    doc_.check_keys(*m, {"x", "y", "z"}, field + ".");
    for (const auto& [k, v] : *m) {
      const std::string name(k.str());
      const toml::array* a = v.as_array();
      if (a == nullptr || a->size() != 3)
        doc_.fail_at(v, field + "." + name, "expected an array of three lengths (x, y, z in the IMU frame)");
      for (int i = 0; i < 3; ++i)
        r(i, name[0] - 'x') = scalar(*a->get(i), fmt::format("{}.{}[{}]", field, name, i), Dimension::kLength);
    }
    return r;
  }

 private:
  const TomlDoc& doc_;
};

}  // namespace

ErrorTerm parse_error_term(const std::string& name) {
  std::string list;
  for (ErrorTerm t : imu::kAllTermList) {
    if (name == imu::term_name(t)) return t;
    list += (list.empty() ? "" : ", ") + std::string(imu::term_name(t));
  }
  throw InputError("term", 0, name, fmt::format("unknown error term; expected one of: {}", list));
}

imu::ImuErrorModel parse_error_model(const std::string& text, const std::string& origin) {
  TomlDoc doc(text, origin);
  const toml::table& root = doc.root();
  // [calibration]: what a calibration file says of its origin (io/calibration_file.hpp).
  doc.check_keys(root, {"name", "description", "source", "disable", "gyro", "accel", "calibration"}, "");
  imu::ImuErrorModel m;
  m.name = doc.get_string(root, "name", "", std::filesystem::path(origin).stem().string());
  m.description = doc.get_string(root, "description", "", "");
  m.source = doc.get_string(root, "source", "", "");
  Reader rd(doc);

  if (const toml::table* g = doc.get_table(root, "gyro", "")) {
    const std::string p = "gyro.";
    doc.check_keys(*g, {"bias", "scale_factor", "misalignment", "asymmetry", "angle_random_walk", "bias_instability",
                        "correlation_time", "rate_random_walk", "quantum"},
                   p);
    imu::GyroErrors& e = m.gyro;
    e.bias = rd.per_axis(*g, "bias", p, Dimension::kAngularRate, e.bias);
    e.E.diagonal() = rd.per_axis(*g, "scale_factor", p, Dimension::kRatio, Vec3::Zero());
    rd.misalignment(*g, p, &e.E);
    e.asymmetry = rd.per_axis(*g, "asymmetry", p, Dimension::kRatio, e.asymmetry);
    e.angle_random_walk = rd.per_axis(*g, "angle_random_walk", p, Dimension::kAngleRandomWalk, e.angle_random_walk);
    e.bias_instability = rd.per_axis(*g, "bias_instability", p, Dimension::kAngularRate, e.bias_instability);
    if (!e.bias_instability.isZero(0.0) && !g->contains("correlation_time"))
      doc.fail(*g, "bias_instability", p, "a bias instability needs its correlation_time (e.g. \"3600 s\")");
    e.correlation_time = rd.per_axis(*g, "correlation_time", p, Dimension::kTime, e.correlation_time);
    e.rate_random_walk = rd.per_axis(*g, "rate_random_walk", p, Dimension::kRateRandomWalk, e.rate_random_walk);
    e.quantum = rd.per_axis(*g, "quantum", p, Dimension::kAngle, e.quantum);
  }
  if (const toml::table* a = doc.get_table(root, "accel", "")) {
    const std::string p = "accel.";
    doc.check_keys(*a, {"bias", "scale_factor", "misalignment", "nonlinearity", "asymmetry", "velocity_random_walk",
                        "bias_instability", "correlation_time", "random_walk", "quantum", "lever_arm", "time_offset"},
                   p);
    imu::AccelErrors& e = m.accel;
    e.bias = rd.per_axis(*a, "bias", p, Dimension::kAcceleration, e.bias);
    e.K.diagonal() = rd.per_axis(*a, "scale_factor", p, Dimension::kRatio, Vec3::Zero());
    rd.misalignment(*a, p, &e.K);
    e.nonlinearity = rd.per_axis(*a, "nonlinearity", p, Dimension::kNonlinearity, e.nonlinearity);
    e.asymmetry = rd.per_axis(*a, "asymmetry", p, Dimension::kRatio, e.asymmetry);
    e.velocity_random_walk =
        rd.per_axis(*a, "velocity_random_walk", p, Dimension::kVelocityRandomWalk, e.velocity_random_walk);
    e.bias_instability = rd.per_axis(*a, "bias_instability", p, Dimension::kAcceleration, e.bias_instability);
    if (!e.bias_instability.isZero(0.0) && !a->contains("correlation_time"))
      doc.fail(*a, "bias_instability", p, "a bias instability needs its correlation_time (e.g. \"3600 s\")");
    e.correlation_time = rd.per_axis(*a, "correlation_time", p, Dimension::kTime, e.correlation_time);
    e.random_walk = rd.per_axis(*a, "random_walk", p, Dimension::kAccelRandomWalk, e.random_walk);
    e.quantum = rd.per_axis(*a, "quantum", p, Dimension::kVelocity, e.quantum);
    e.lever_arm = rd.lever_arm(*a, p);
    e.time_offset = doc.get_quantity(*a, "time_offset", p, Dimension::kTime, 0.0);
  }
  if (const toml::node* d = root.get("disable")) {
    const toml::array* arr = d->as_array();
    if (arr == nullptr) doc.fail_at(*d, "disable", "expected an array of term names, e.g. [\"gyro.misalignment\"]");
    for (size_t i = 0; i < arr->size(); ++i) {
      const toml::node& n = *arr->get(i);
      const std::string field = fmt::format("disable[{}]", i);
      if (!n.is_string()) doc.fail_at(n, field, "expected a term name in quotes");
      try {
        m.mask &= ~parse_error_term(std::string(n.as_string()->get()));
      } catch (const InputError& e) {
        doc.fail_at(n, field, e.what());
      }
    }
  }
  std::string why;
  if (!m.is_valid(&why)) throw InputError(origin, 0, "", why);
  return m;
}

std::vector<std::string> builtin_error_model_names() { return builtin_names("errors"); }

imu::ImuErrorModel load_error_model(const std::string& name_or_path) {
  const NamedText t = builtin_or_file("errors", name_or_path, "error model");
  return parse_error_model(t.text, t.origin);
}

}  // namespace rinskit::io
