#include "rinskit/io/trajectory_file.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/toml_util.hpp"

namespace rinskit::io {
namespace {
using traj::Segment;
using traj::SegmentKind;

std::vector<traj::Sinusoid> parse_sinusoids(const TomlDoc& doc, const toml::table& sea, const char* key, bool angle) {
  std::vector<traj::Sinusoid> out;
  const toml::array* a = sea[key].as_array();
  if (a == nullptr)
    doc.fail(sea, key, "sea.", "expected an array of { amplitude = ..., period = ..., phase = ... } tables");
  int k = 0;
  for (const toml::node& n : *a) {
    ++k;
    const std::string prefix = fmt::format("sea.{}[{}].", key, k);
    const toml::table* t = n.as_table();
    if (t == nullptr) doc.fail_at(n, prefix, "expected an inline table { amplitude = ..., period = ..., phase = ... }");
    doc.check_keys(*t, {"amplitude", "period", "phase"}, prefix);
    traj::Sinusoid s;
    s.amplitude = doc.require_quantity(*t, "amplitude", prefix, angle ? Dimension::kAngle : Dimension::kLength);
    s.period = doc.require_quantity(*t, "period", prefix, Dimension::kTime);
    s.phase = doc.get_quantity(*t, "phase", prefix, Dimension::kAngle, 0.0);
    out.push_back(s);
  }
  return out;
}

}  // namespace

std::shared_ptr<const traj::Trajectory> parse_trajectory(const std::string& text, const std::string& origin) {
  TomlDoc doc(text, origin);
  const toml::table& root = doc.root();
  doc.check_keys(root, {"name", "description", "ramp", "bank", "start", "vehicle", "sea", "segment"}, "");
  traj::TrajectorySpec spec;
  spec.name = doc.get_string(root, "name", "", std::filesystem::path(origin).stem().string());
  spec.description = doc.get_string(root, "description", "", "");
  spec.ramp = doc.get_quantity(root, "ramp", "", Dimension::kTime, spec.ramp);
  if (root.contains("bank")) {
    const std::string b = doc.get_string(root, "bank", "", "");
    if (b != "none" && b != "coordinated") doc.fail(root, "bank", "", fmt::format("expected \"none\" or \"coordinated\", got '{}'", b));
    spec.coordinated_bank = b == "coordinated";
  }

  const toml::table* start = doc.get_table(root, "start", "");
  if (start == nullptr) doc.fail(root, "start", "", "expected a [start] table (latitude, longitude, height, heading, speed)");
  doc.check_keys(*start, {"latitude", "longitude", "height", "heading", "speed"}, "start.");
  spec.start.position.lat = doc.require_quantity(*start, "latitude", "start.", Dimension::kAngle);
  spec.start.position.lon = doc.require_quantity(*start, "longitude", "start.", Dimension::kAngle);
  spec.start.position.h = doc.get_quantity(*start, "height", "start.", Dimension::kLength, 0.0);
  spec.start.heading = doc.get_quantity(*start, "heading", "start.", Dimension::kAngle, 0.0);
  spec.start.speed = doc.get_quantity(*start, "speed", "start.", Dimension::kVelocity, 0.0);

  const toml::table* veh = doc.get_table(root, "vehicle", "");
  if (veh != nullptr) {
    doc.check_keys(*veh, {"max_speed", "max_acceleration", "max_turn_rate", "max_climb_rate", "max_pitch"}, "vehicle.");
    traj::VehicleLimits& l = spec.limits;
    l.max_speed = doc.get_quantity(*veh, "max_speed", "vehicle.", Dimension::kVelocity, l.max_speed);
    l.max_acceleration = doc.get_quantity(*veh, "max_acceleration", "vehicle.", Dimension::kAcceleration, l.max_acceleration);
    l.max_turn_rate = doc.get_quantity(*veh, "max_turn_rate", "vehicle.", Dimension::kAngularRate, l.max_turn_rate);
    l.max_climb_rate = doc.get_quantity(*veh, "max_climb_rate", "vehicle.", Dimension::kVelocity, l.max_climb_rate);
    l.max_pitch = doc.get_quantity(*veh, "max_pitch", "vehicle.", Dimension::kAngle, l.max_pitch);
  }

  const toml::table* sea = doc.get_table(root, "sea", "");
  if (sea != nullptr) {
    doc.check_keys(*sea, {"state", "roll", "pitch", "heading", "heave"}, "sea.");
    if (sea->contains("state")) {
      const std::string name = doc.get_string(*sea, "state", "sea.", "");
      if (!traj::named_sea_state(name, &spec.sea)) {
        std::string names;
        for (const std::string& n : traj::sea_state_names()) names += (names.empty() ? "" : ", ") + n;
        doc.fail(*sea, "state", "sea.", fmt::format("unknown sea state '{}'; expected one of {}", name, names));
      }
    }
    // A channel given explicitly replaces the named state's.
    if (sea->contains("roll")) spec.sea.roll = parse_sinusoids(doc, *sea, "roll", true);
    if (sea->contains("pitch")) spec.sea.pitch = parse_sinusoids(doc, *sea, "pitch", true);
    if (sea->contains("heading")) spec.sea.heading = parse_sinusoids(doc, *sea, "heading", true);
    if (sea->contains("heave")) spec.sea.heave = parse_sinusoids(doc, *sea, "heave", false);
  }

  std::vector<const toml::table*> tables;
  if (root.contains("segment")) {
    const toml::array* segs = root["segment"].as_array();
    if (segs == nullptr) doc.fail(root, "segment", "", "expected an array of [[segment]] tables");
    int k = 0;
    for (const toml::node& node : *segs) {
      ++k;
      const std::string prefix = fmt::format("segment[{}].", k);
      const toml::table* st = node.as_table();
      if (st == nullptr) doc.fail_at(node, "segment", "expected a [[segment]] table");
      doc.check_keys(*st, {"kind", "duration", "speed", "distance", "angle", "rate", "radius", "height", "ramp"}, prefix);
      const std::string kind = doc.require_string(*st, "kind", prefix);
      Segment g;
      bool dive = false;
      if (kind == "rest") {
        g.kind = SegmentKind::kRest;
      } else if (kind == "accelerate" || kind == "decelerate") {
        g.kind = SegmentKind::kAccelerate;
      } else if (kind == "cruise") {
        g.kind = SegmentKind::kCruise;
      } else if (kind == "turn") {
        g.kind = SegmentKind::kTurn;
      } else if (kind == "climb" || kind == "dive") {
        g.kind = SegmentKind::kClimb;
        dive = kind == "dive";
      } else {
        doc.fail(*st, "kind", prefix,
                 fmt::format("expected rest, accelerate, decelerate, cruise, turn, climb or dive; got '{}'", kind));
      }
      const auto q = [&](const char* key, Dimension dim) {
        return doc.get_quantity(*st, key, prefix, dim, Segment::kUnset);
      };
      g.duration = q("duration", Dimension::kTime);
      g.speed = q("speed", Dimension::kVelocity);
      g.distance = q("distance", Dimension::kLength);
      g.angle = q("angle", Dimension::kAngle);
      g.radius = q("radius", Dimension::kLength);
      g.height = q("height", Dimension::kLength);
      g.ramp = q("ramp", Dimension::kTime);
      g.rate = q("rate", g.kind == SegmentKind::kClimb ? Dimension::kVelocity : Dimension::kAngularRate);
      if (dive && !std::isnan(g.height)) {
        if (!(g.height > 0)) doc.fail(*st, "height", prefix, "a dive's height is the depth gained, > 0");
        g.height = -g.height;
      }
      if (g.kind == SegmentKind::kClimb && !std::isnan(g.height) && !dive && !(g.height > 0))
        doc.fail(*st, "height", prefix, "a climb's height is the height gained, > 0 (use kind = \"dive\" to descend)");
      spec.segments.push_back(g);
      tables.push_back(st);
    }
  }

  try {
    return std::make_shared<const traj::Trajectory>(spec);
  } catch (const traj::TrajectoryError& e) {
    const int i = e.segment();
    const std::string& f = e.field();
    if (i >= 0 && i < static_cast<int>(tables.size())) {
      const toml::table& st = *tables[static_cast<std::size_t>(i)];
      throw InputError(origin, doc.line_of(st, f.c_str()), fmt::format("segment[{}].{}", i + 1, f), e.what());
    }
    if (i == -2 && sea != nullptr) throw InputError(origin, doc.line_of(*sea, f.c_str()), "sea." + f, e.what());
    if (f == "ramp" || f == "segment") throw InputError(origin, doc.line_of(root, f.c_str()), f, e.what());
    const char* key = f == "position" ? "latitude" : f.c_str();
    throw InputError(origin, doc.line_of(*start, key), "start." + std::string(key), e.what());
  }
}

std::vector<std::string> builtin_trajectory_names() { return builtin_names("trajectories"); }

std::string trajectory_text(const std::string& name_or_path) {
  return builtin_or_file("trajectories", name_or_path, "trajectory").text;
}

std::shared_ptr<const traj::Trajectory> load_trajectory(const std::string& name_or_path) {
  const NamedText t = builtin_or_file("trajectories", name_or_path, "trajectory");
  return parse_trajectory(t.text, t.origin);
}

}  // namespace rinskit::io
