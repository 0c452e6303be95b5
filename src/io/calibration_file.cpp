#include "rinskit/io/calibration_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/toml_util.hpp"

namespace rinskit::io {
namespace {

constexpr const char* kAxes = "xyz";

std::string q(double si, double unit_si, const char* unit) { return fmt::format("\"{:.17g} {}\"", si / unit_si, unit); }

std::string triple(const Vec3& v, double unit_si, const char* unit) {
  return fmt::format("[{}, {}, {}]", q(v(0), unit_si, unit), q(v(1), unit_si, unit), q(v(2), unit_si, unit));
}

// "misalignment = { yx = ..., ... }" of the non-zero off-diagonal terms.
std::string misalignment_table(const Mat3& M) {
  std::string items;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (i == j || M(i, j) == 0.0) continue;
      if (!items.empty()) items += ", ";
      items += fmt::format("{}{} = {}", kAxes[i], kAxes[j], q(M(i, j), units::arcsec, "arcsec"));
    }
  return "{ " + items + " }";
}

// The file unit and dimension of a sensor state, by its name (the rule of calib::state_unit).
struct SensorUnit {
  const char* unit = nullptr;
  Dimension dim = Dimension::kRatio;
};
SensorUnit sensor_unit(const std::string& n) {
  auto starts = [&](const char* p) { return n.rfind(p, 0) == 0; };
  if (starts("eps_") && n.size() == 5) return {"deg/h", Dimension::kAngularRate};
  if (starts("nabla_") && n.size() == 7) return {"ug", Dimension::kAcceleration};
  if ((starts("dSg") || starts("dSa")) && n.size() == 4) return {"ppm", Dimension::kRatio};
  if ((starts("dMg") || starts("dMa")) && n.size() == 5) return {"arcsec", Dimension::kAngle};
  if (starts("Ka2_") && n.size() == 5) return {"ug/g^2", Dimension::kNonlinearity};
  if (n.size() == 4 && n[0] == 'r' && n[2] == '_') return {"cm", Dimension::kLength};
  if (n == "tGA") return {"ms", Dimension::kTime};
  return {};
}

std::string option_name(int k) {
  static const char* names[] = {"nonlinearity", "lever-arms", "time-offset"};
  return names[k];
}

}  // namespace

std::string format_error_model(const imu::ImuErrorModel& m) {
  std::string out;
  out += fmt::format("name = {}\n", toml_string(m.name));
  if (!m.description.empty()) out += fmt::format("description = {}\n", toml_string(m.description));
  if (!m.source.empty()) out += fmt::format("source = {}\n", toml_string(m.source));
  // Terms that carry values but are masked off.
  const imu::ErrorMask nonzero = [&] {
    imu::ImuErrorModel all = m;
    all.mask = imu::kAllTerms;
    return all.active();
  }();
  std::string disabled;
  for (imu::ErrorTerm t : imu::kAllTermList)
    if ((nonzero & t) != 0 && !m.enabled(t))
      disabled += fmt::format("{}\"{}\"", disabled.empty() ? "" : ", ", imu::term_name(t));
  if (!disabled.empty()) out += fmt::format("disable = [{}]\n", disabled);
  auto has = [&](imu::ErrorTerm t) { return (nonzero & t) != 0; };

  const imu::GyroErrors& g = m.gyro;
  out += "\n[gyro]\n";
  if (has(imu::kGyroBias)) out += fmt::format("bias = {}\n", triple(g.bias, units::deg_per_h, "deg/h"));
  if (has(imu::kGyroScaleFactor))
    out += fmt::format("scale_factor = {}\n", triple(g.E.diagonal(), units::ppm, "ppm"));
  if (has(imu::kGyroMisalignment)) out += fmt::format("misalignment = {}\n", misalignment_table(g.E));
  if (has(imu::kGyroAsymmetry)) out += fmt::format("asymmetry = {}\n", triple(g.asymmetry, units::ppm, "ppm"));
  if (has(imu::kGyroAngleRandomWalk))
    out += fmt::format("angle_random_walk = {}\n", triple(g.angle_random_walk, units::deg_per_sqrt_h, "deg/sqrt(h)"));
  if (has(imu::kGyroBiasInstability)) {
    out += fmt::format("bias_instability = {}\n", triple(g.bias_instability, units::deg_per_h, "deg/h"));
    out += fmt::format("correlation_time = {}\n", triple(g.correlation_time, 1.0, "s"));
  }
  if (has(imu::kGyroRateRandomWalk))
    out += fmt::format("rate_random_walk = {}\n",
                       triple(g.rate_random_walk, units::deg_per_h / 60.0, "deg/h/sqrt(h)"));
  if (has(imu::kGyroQuantization)) out += fmt::format("quantum = {}\n", triple(g.quantum, units::arcsec, "arcsec"));

  const imu::AccelErrors& a = m.accel;
  out += "\n[accel]\n";
  if (has(imu::kAccelBias)) out += fmt::format("bias = {}\n", triple(a.bias, units::ug, "ug"));
  if (has(imu::kAccelScaleFactor))
    out += fmt::format("scale_factor = {}\n", triple(a.K.diagonal(), units::ppm, "ppm"));
  if (has(imu::kAccelMisalignment)) out += fmt::format("misalignment = {}\n", misalignment_table(a.K));
  if (has(imu::kAccelNonlinearity))
    out += fmt::format("nonlinearity = {}\n", triple(a.nonlinearity, units::ug_per_g2, "ug/g^2"));
  if (has(imu::kAccelAsymmetry)) out += fmt::format("asymmetry = {}\n", triple(a.asymmetry, units::ppm, "ppm"));
  if (has(imu::kAccelVelocityRandomWalk))
    out += fmt::format("velocity_random_walk = {}\n", triple(a.velocity_random_walk, units::ug, "ug/sqrt(Hz)"));
  if (has(imu::kAccelBiasInstability)) {
    out += fmt::format("bias_instability = {}\n", triple(a.bias_instability, units::ug, "ug"));
    out += fmt::format("correlation_time = {}\n", triple(a.correlation_time, 1.0, "s"));
  }
  if (has(imu::kAccelRandomWalk))
    out += fmt::format("random_walk = {}\n", triple(a.random_walk, units::ug / 60.0, "ug/sqrt(h)"));
  if (has(imu::kAccelQuantization)) out += fmt::format("quantum = {}\n", triple(a.quantum, 1.0, "m/s"));
  if (has(imu::kAccelLeverArm))
    out += fmt::format("lever_arm = {{ x = {}, y = {}, z = {} }}\n", triple(a.lever_arm.col(0), units::cm, "cm"),
                       triple(a.lever_arm.col(1), units::cm, "cm"), triple(a.lever_arm.col(2), units::cm, "cm"));
  if (has(imu::kAccelTimeOffset)) out += fmt::format("time_offset = {}\n", q(a.time_offset, 1e-3, "ms"));
  return out;
}

std::vector<std::string> layout_option_names(const filter::LayoutOptions& o) {
  std::vector<std::string> v;
  if (o.nonlinearity) v.push_back(option_name(0));
  if (o.lever_arms) v.push_back(option_name(1));
  if (o.time_offset) v.push_back(option_name(2));
  return v;
}

void parse_layout_options(const std::string& list, filter::LayoutOptions* o) {
  if (list == "none") return;  // (and "": no optional state either)
  size_t i = 0;
  while (i <= list.size()) {
    const size_t j = std::min(list.find(',', i), list.size());
    std::string item = list.substr(i, j - i);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (item == "nonlinearity") {
      o->nonlinearity = true;
    } else if (item == "lever-arms") {
      o->lever_arms = true;
    } else if (item == "time-offset") {
      o->time_offset = true;
    } else if (item == "all") {
      o->nonlinearity = o->lever_arms = o->time_offset = true;
    } else if (!item.empty()) {
      throw std::invalid_argument(fmt::format("unknown option '{}': expected a comma-separated list of nonlinearity, "
                                              "lever-arms, time-offset, all, or none",
                                              item));
    }
    i = j + 1;
  }
}

std::string format_calibration(const calib::CalibrationResult& r, const std::string& scheme) {
  imu::ImuErrorModel m = r.calibration;
  m.name = "calibration";
  m.description = fmt::format("rinskit calibrate of {}{}", r.record.name, scheme.empty() ? "" : " (" + scheme + ")");
  m.source = fmt::format("rinskit {} passes, {}", r.passes.size(), r.converged ? "converged" : "not converged");
  std::string out =
      "# A calibration: the sensor's errors in the error model's sign (measured - true); compensation\n"
      "# removes them. An error-model file: `rinskit simulate --errors` reads it too. docs/calibration.md.\n";
  out += format_error_model(m);
  const filter::StateLayout& L = r.layout;
  const calib::CalibrationOptions& o = r.options;
  out += "\n[calibration]\n";
  out += fmt::format("record = {}\n", toml_string(r.record.name));
  if (!scheme.empty()) out += fmt::format("scheme = {}\n", toml_string(scheme));
  out += fmt::format("reference = \"{}\"\n", o.states.reference == filter::ReferenceTriad::kGyro ? "gyro" : "accel");
  if (o.states.lever_arms) out += fmt::format("lever_reference = \"{}\"\n", kAxes[o.states.lever_reference]);
  std::string opts;
  for (const std::string& s : layout_option_names(o.states)) opts += fmt::format("{}\"{}\"", opts.empty() ? "" : ", ", s);
  out += fmt::format("options = [{}]\n", opts);
  std::string states;
  for (int i = L.num_nav(); i < L.size(); ++i) states += fmt::format("{}\"{}\"", states.empty() ? "" : ", ", L.name(i));
  out += fmt::format("states = [{}]\n", states);
  if (o.site)
    out += fmt::format("site = {{ latitude = {}, longitude = {}, height = {} }}\n", q(o.site->lat, units::deg, "deg"),
                       q(o.site->lon, units::deg, "deg"), q(o.site->h, 1.0, "m"));
  out += fmt::format("gravity = {}\n", q(o.gravity, 1.0, "m/s^2"));
  out += fmt::format("static_start = [{}, {}]\n", q(r.static_begin, 1.0, "s"), q(r.static_end, 1.0, "s"));
  out += fmt::format("duration = {}\n", q(r.duration, 1.0, "s"));
  std::string passes;
  for (const calib::PassSummary& p : r.passes)
    passes += fmt::format("{}{:.6g}", passes.empty() ? "" : ", ", p.correction);
  out += fmt::format("corrections = [{}]  # per pass: largest |correction| / sigma\n", passes);
  out += fmt::format("converged = {}\n", r.converged ? "true" : "false");
  out += "\n[calibration.sigma]  # 1 sigma of every estimated state\n";
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    out += fmt::format("{} = {}\n", L.name(i), q(r.sigma(i), u.si, u.name));
  }
  return out;
}

CalibrationFile parse_calibration(const std::string& text, const std::string& origin) {
  CalibrationFile f;
  f.errors = parse_error_model(text, origin);
  TomlDoc doc(text, origin);
  const toml::table* c = doc.get_table(doc.root(), "calibration", "");
  if (c == nullptr) return f;
  const std::string p = "calibration.";
  doc.check_keys(*c,
                 {"record", "scheme", "reference", "lever_reference", "options", "states", "site", "gravity",
                  "static_start", "duration", "corrections", "converged", "sigma"},
                 p);
  CalibrationInfo& info = f.info;
  info.record = doc.get_string(*c, "record", p, "");
  info.scheme = doc.get_string(*c, "scheme", p, "");
  info.reference = doc.get_string(*c, "reference", p, "gyro");
  if (info.reference != "gyro" && info.reference != "accel")
    doc.fail(*c, "reference", p, "expected \"gyro\" or \"accel\"");
  info.converged = doc.get_bool(*c, "converged", p, false);
  auto strings = [&](const char* key, std::vector<std::string>* out) {
    const toml::node* n = c->get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) doc.fail(*c, key, p, "expected an array of names");
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (!e.is_string()) doc.fail_at(e, fmt::format("{}{}[{}]", p, key, i), "expected a name in quotes");
      out->push_back(std::string(e.as_string()->get()));
    }
  };
  strings("options", &info.options);
  strings("states", &info.states);
  if (const toml::node* n = c->get("corrections")) {
    const toml::array* a = n->as_array();
    if (a == nullptr) doc.fail(*c, "corrections", p, "expected an array of numbers");
    for (size_t i = 0; i < a->size(); ++i) {
      const std::optional<double> v = a->get(i)->value<double>();
      if (!v) doc.fail_at(*a->get(i), fmt::format("{}corrections[{}]", p, i), "expected a number");
      info.corrections.push_back(*v);
    }
  }
  if (const toml::table* s = doc.get_table(*c, "sigma", p)) {
    for (const auto& [k, v] : *s) {
      const std::string name(k.str());
      const std::string field = p + "sigma." + name;
      const SensorUnit u = sensor_unit(name);
      if (u.unit == nullptr)
        doc.fail_at(v, field, "not a sensor state (e.g. eps_x, nabla_y, dSgx, dMayx, Ka2_z, rx_y, tGA)");
      if (!v.is_string()) doc.fail_at(v, field, fmt::format("expected a string with a unit, e.g. \"0.001 {}\"", u.unit));
      try {
        info.sigma[name] = parse_quantity(v.as_string()->get(), u.dim);
      } catch (const QuantityError& e) {
        doc.fail_at(v, field, e.what());
      }
    }
  }
  return f;
}

CalibrationFile load_calibration(const std::string& path) {
  const NamedText t = builtin_or_file("errors", path, "calibration");
  return parse_calibration(t.text, t.origin);
}

std::map<std::string, double> errors_against(const calib::CalibrationResult& r, const imu::ImuErrorModel& truth) {
  const filter::LayoutVec t = calib::sensor_states(calib::in_layout_form(truth, r.layout.options()), r.layout);
  std::map<std::string, double> out;
  for (int i = r.layout.num_nav(); i < r.layout.size(); ++i)
    out[r.layout.name(i)] = (r.estimate(i) - t(i)) / calib::state_unit(r.layout, i).si;
  return out;
}

void write_calibration_curves(const std::string& path, const calib::CalibrationResult& r) {
  const filter::StateLayout& L = r.layout;
  std::string out = "t [s]";
  for (int i = 0; i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    out += fmt::format(",{0} [{1}],{0}_sigma [{1}]", L.name(i), u.name);
  }
  out += '\n';
  const calib::ConvergenceCurves& c = r.curves;
  for (size_t k = 0; k < c.t.size(); ++k) {
    out += fmt::format("{:.3f}", c.t[k]);
    for (int i = 0; i < L.size(); ++i) {
      const double si = calib::state_unit(L, i).si;
      out += fmt::format(",{:.10g},{:.10g}", c.estimate[k](i) / si, c.sigma[k](i) / si);
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

}  // namespace rinskit::io
