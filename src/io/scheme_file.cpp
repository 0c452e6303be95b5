#include "rinskit/io/scheme_file.hpp"

#include <filesystem>
#include <map>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/toml_util.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::io {
namespace {
using rotation::AxisKind;
using rotation::Scheme;
using rotation::Step;

Vec3 axis_vector(const rotation::AxisSpec& a) { return a.sign * Vec3::Unit(a.index); }

// Where a step's value was written: the line and the field name, for messages about values
// that are checked only once the whole scheme is known (limits, gimbal axes).
struct FieldOrigin {
  int line = 0;
  std::string field;
};
using StepOrigins = std::map<std::string, FieldOrigin>;

}  // namespace

std::string read_text_file(const std::string& path) {
  // A device or a pipe (/dev/zero, /dev/stdin) is no configuration file: reading it whole could
  // take all memory or wait forever.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(path, 0, "", "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "", "read error");
  return ss.str();
}

rotation::Turntable parse_turntable(const TomlDoc& doc, const toml::table& t, const std::string& prefix) {
  rotation::Turntable tt;
  auto gimbal_axis = [&](const char* key, AxisKind want, Vec3 fallback) {
    if (!t.contains(key)) return fallback;
    const std::string v = doc.get_string(t, key, prefix, "");
    auto a = rotation::parse_axis(v);
    if (!a || a->kind != want) {
      doc.fail(t, key, prefix,
               want == AxisKind::kImu ? fmt::format("expected an IMU-frame axis (x, y, z, -x, ...), got '{}'", v)
                                      : fmt::format("expected a body-frame axis (E, N, U, -E, ...), got '{}'", v));
    }
    return axis_vector(*a);
  };
  tt.inner_axis_p = gimbal_axis("inner_axis", AxisKind::kImu, tt.inner_axis_p);
  tt.outer_axis_b = gimbal_axis("outer_axis", AxisKind::kBody, tt.outer_axis_b);
  if (t.contains("initial_attitude")) {
    const std::string v = doc.get_string(t, "initial_attitude", prefix, "");
    if (!rotation::attitude_from_axes(v, &tt.C_b_p0))
      doc.fail(t, "initial_attitude", prefix,
               fmt::format("expected the body directions of IMU x, y, z as a right-handed "
                           "triple such as \"E,N,U\" or \"U,E,N\", got '{}'", v));
  }
  tt.max_rate = doc.get_quantity(t, "max_rate", prefix, Dimension::kAngularRate, tt.max_rate);
  tt.max_acceleration =
      doc.get_quantity(t, "max_acceleration", prefix, Dimension::kAngularAcceleration, tt.max_acceleration);
  tt.heading_isolation = doc.get_bool(t, "heading_isolation", prefix, tt.heading_isolation);
  return tt;
}

Scheme parse_scheme(const std::string& text, const std::string& origin) {
  TomlDoc doc(text, origin);
  const toml::table& root = doc.root();
  doc.check_keys(root, {"name", "description", "source", "start_after", "defaults", "turntable", "step"}, "");
  Scheme s;
  s.name = doc.get_string(root, "name", "", std::filesystem::path(origin).stem().string());
  s.description = doc.get_string(root, "description", "", "");
  s.source = doc.get_string(root, "source", "", "");
  s.start_after = doc.get_quantity(root, "start_after", "", Dimension::kTime, 0.0);

  double def_rate = rotation::kDefaultRate;
  double def_acc = rotation::kDefaultAcceleration;
  double def_dwell = rotation::kDefaultDwell;
  const toml::table* defaults = doc.get_table(root, "defaults", "");
  if (const toml::table* d = defaults) {
    doc.check_keys(*d, {"rate", "acceleration", "dwell"}, "defaults.");
    def_rate = doc.get_quantity(*d, "rate", "defaults.", Dimension::kAngularRate, def_rate);
    def_acc = doc.get_quantity(*d, "acceleration", "defaults.", Dimension::kAngularAcceleration, def_acc);
    def_dwell = doc.get_quantity(*d, "dwell", "defaults.", Dimension::kTime, def_dwell);
  }

  if (const toml::table* t = doc.get_table(root, "turntable", "")) {
    doc.check_keys(*t, {"inner_axis", "outer_axis", "initial_attitude", "max_rate", "max_acceleration",
                    "heading_isolation"},
                   "turntable.");
    s.turntable = parse_turntable(doc, *t, "turntable.");
  }

  // Origin of a timing value of a step: its own key, else [defaults], else the built-in default.
  std::vector<StepOrigins> origins;
  auto origin_of = [&](const toml::table& st, const char* key, const std::string& prefix) {
    if (st.contains(key)) return FieldOrigin{doc.line_of(st, key), prefix + key};
    if (defaults != nullptr && defaults->contains(key)) return FieldOrigin{doc.line_of(*defaults, key), std::string("defaults.") + key};
    return FieldOrigin{doc.line_of(st, key), prefix + key + " (not given; the built-in default)"};
  };

  if (root.contains("step")) {
    const toml::array* steps = root["step"].as_array();
    if (steps == nullptr) doc.fail(root, "step", "", "expected an array of [[step]] tables");
    int k = 0;
    for (const toml::node& node : *steps) {
      ++k;
      const std::string prefix = fmt::format("step[{}].", k);
      const toml::table* st = node.as_table();
      if (st == nullptr) doc.fail_at(node, "step", "expected a [[step]] table");
      doc.check_keys(*st, {"axis", "angle", "rate", "acceleration", "dwell", "repeat", "inverse"}, prefix);
      const int line = static_cast<int>(st->source().begin.line);
      if (st->contains("inverse")) {
        if (st->contains("axis") || st->contains("angle") || st->contains("repeat"))
          doc.fail(*st, "inverse", prefix, "an inverse-path step takes no axis, angle or repeat");
        const std::string r = doc.get_string(*st, "inverse", prefix, "");
        int a = 0, b = 0;
        char dash = 0;
        std::istringstream is(r);
        if (!(is >> a >> dash >> b) || dash != '-' || !is.eof())
          doc.fail(*st, "inverse", prefix,
                   fmt::format("expected a range of sequence numbers such as \"1-12\", got '{}'", r));
        try {
          auto inv = rotation::inverse_path(s.steps, a, b);  // at most as many steps as exist
          if (s.steps.size() + inv.size() > static_cast<size_t>(rotation::kMaxSteps))
            doc.fail(*st, "inverse", prefix,
                     fmt::format("the scheme would have {} steps; at most {}", s.steps.size() + inv.size(),
                                 rotation::kMaxSteps));
          for (int i = b; i >= a; --i) {
            StepOrigins o = origins[static_cast<size_t>(i - 1)];
            for (const char* key : {"rate", "acceleration", "dwell"})
              if (st->contains(key)) o[key] = FieldOrigin{doc.line_of(*st, key), prefix + key};
            o["inverse"] = FieldOrigin{doc.line_of(*st, "inverse"), prefix + "inverse"};
            origins.push_back(o);
          }
          for (Step& x : inv) {
            x.source_line = line;
            x.rate = doc.get_quantity(*st, "rate", prefix, Dimension::kAngularRate, x.rate);
            x.acceleration = doc.get_quantity(*st, "acceleration", prefix,
                                              Dimension::kAngularAcceleration, x.acceleration);
            x.dwell = doc.get_quantity(*st, "dwell", prefix, Dimension::kTime, x.dwell);
          }
          s.steps.insert(s.steps.end(), inv.begin(), inv.end());
        } catch (const rotation::SchemeError& e) {
          doc.fail(*st, "inverse", prefix, e.what());
        }
        continue;
      }
      Step step;
      step.source_line = line;
      const std::string ax = doc.require_string(*st, "axis", prefix);
      auto a = rotation::parse_axis(ax);
      if (!a)
        doc.fail(*st, "axis", prefix,
                 fmt::format("expected an axis: +x, -y, +z (IMU frame), +E, -N, +U (body frame), "
                             "+inner or -outer; got '{}'", ax));
      step.axis = *a;
      step.angle = doc.require_quantity(*st, "angle", prefix, Dimension::kAngle);
      step.rate = doc.get_quantity(*st, "rate", prefix, Dimension::kAngularRate, def_rate);
      step.acceleration = doc.get_quantity(*st, "acceleration", prefix, Dimension::kAngularAcceleration, def_acc);
      step.dwell = doc.get_quantity(*st, "dwell", prefix, Dimension::kTime, def_dwell);
      const int repeat = doc.get_int(*st, "repeat", prefix, 1);
      if (repeat < 1) doc.fail(*st, "repeat", prefix, "expected a whole number of at least 1");
      if (s.steps.size() + static_cast<size_t>(repeat) > static_cast<size_t>(rotation::kMaxSteps))
        doc.fail(*st, "repeat", prefix,
                 fmt::format("the scheme would have {} steps; at most {}", s.steps.size() + repeat, rotation::kMaxSteps));
      StepOrigins o;
      o["axis"] = FieldOrigin{doc.line_of(*st, "axis"), prefix + "axis"};
      o["angle"] = FieldOrigin{doc.line_of(*st, "angle"), prefix + "angle"};
      for (const char* key : {"rate", "acceleration", "dwell"}) o[key] = origin_of(*st, key, prefix);
      for (int i = 0; i < repeat; ++i) {
        s.steps.push_back(step);
        origins.push_back(o);
      }
    }
  }

  // Semantic checks: values, limits, and axes the gimbals can realise.
  try {
    rotation::TurntableMotion check(s);
  } catch (const rotation::SchemeError& e) {
    if (e.field() == "start_after") throw InputError(origin, doc.line_of(root, "start_after"), "start_after", e.what());
    if (e.step() < 0 || e.step() >= static_cast<int>(s.steps.size())) {
      const toml::table* t = doc.get_table(root, "turntable", "");
      const int line = t != nullptr ? doc.line_of(*t, e.field().c_str()) : doc.line_of(root, "turntable");
      throw InputError(origin, line, "turntable." + e.field(), e.what());
    }
    const Step& st = s.steps[e.step()];
    const StepOrigins& o = origins[static_cast<size_t>(e.step())];
    const auto it = o.find(e.field());
    if (it != o.end())
      throw InputError(origin, it->second.line, it->second.field,
                       fmt::format("{} (sequence {})", e.what(), e.step() + 1));
    throw InputError(origin, st.source_line, fmt::format("sequence {}: {}", e.step() + 1, e.field()), e.what());
  }
  return s;
}

std::vector<std::string> builtin_scheme_names() { return builtin_names("schemes"); }

std::string scheme_text(const std::string& name_or_path) {
  return builtin_or_file("schemes", name_or_path, "scheme").text;
}

Scheme load_scheme(const std::string& name_or_path) {
  const NamedText t = builtin_or_file("schemes", name_or_path, "scheme");
  return parse_scheme(t.text, t.origin);
}

}  // namespace rinskit::io
