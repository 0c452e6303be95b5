// rinskit inspect IMU [--scheme NAME|FILE] [--json]: what a user checks before trusting a record
// (docs/inspect.md). The library inspects (analysis/record_inspection.hpp, pipeline/inspection.hpp);
// this file parses, calls and prints.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/inspection.hpp"

namespace rinskit::cli {
namespace {

struct InspectArgs {
  std::string imu, scheme;
  bool json = false;
  bool all = false;
};

double deg(double rad) { return rad / units::deg; }

std::string vec_text(const Vec3& v, double unit, const char* f = "{:+8.2f}") {
  return fmt::format(fmt::runtime(std::string(f) + " " + f + " " + f), v.x() / unit, v.y() / unit,
                     v.z() / unit);
}

void print_table(const pipeline::LogInspection& li, bool all) {
  const analysis::RecordInspection& r = li.result;
  const size_t shown = all ? r.motion.turns.size() + r.moves.size() : 12;
  fmt::print("record      {} ({}, {:g} Hz, dt {:g} s{})\n", li.record, li.format, 1.0 / r.dt, r.dt,
             li.has_gimbal ? ", encoder angles" : "");
  fmt::print("span        {} records, t = {:.2f} .. {:.2f} s ({:.2f} s)\n", r.samples, r.start, r.end,
             r.duration());
  if (r.explicit_time)
    fmt::print("time        {} gaps, {} repeated, {} backward time stamps\n", r.gaps, r.repeated, r.backward);
  else
    fmt::print("time        implicit (t = t0 + k·dt): gaps and order cannot be checked in this format\n");
  for (const analysis::TimeFault& f : r.time_faults)
    fmt::print("  record {:>9}  t = {:12.4f} s  step {:+.4g} s{}\n", f.record, f.t, f.step,
               f.kind == analysis::TimeFault::Kind::kGap
                   ? fmt::format(" (about {:.0f} records missing)", f.missing)
               : f.kind == analysis::TimeFault::Kind::kRepeated ? " (repeated)"
                                                                : " (backward)");
  fmt::print("peaks       rate {} deg/s, specific force {} m/s^2\n",
             vec_text(r.peak_rate, units::deg, "{:.3g}"), vec_text(r.peak_force, 1.0, "{:.3g}"));
  fmt::print("saturation  {}\n",
             r.saturation.empty()
                 ? std::string("none")
                 : fmt::format("{} runs, {} records", r.saturation.size(), r.saturated_samples));
  for (const analysis::Saturation& s : r.saturation)
    fmt::print("  {:<8} records {}..{} (t = {:.2f} s) held at {:.6g} {}\n", analysis::channel_name(s.channel),
               s.first_record, s.first_record + s.length - 1, s.t, s.channel < 3 ? deg(s.value) : s.value,
               s.channel < 3 ? "deg/s" : "m/s^2");
  fmt::print("spikes      {}\n", r.spike_count == 0 ? std::string("none") : fmt::format("{}", r.spike_count));
  for (const analysis::Spike& s : r.spikes)
    fmt::print("  {:<8} record {} (t = {:.2f} s): {:.6g} {} against a median of {:.6g}\n",
               analysis::channel_name(s.channel), s.record, s.t, s.channel < 3 ? deg(s.value) : s.value,
               s.channel < 3 ? "deg/s" : "m/s^2", s.channel < 3 ? deg(s.median) : s.median);
  fmt::print("motion      {} rests, {} turns{}\n", r.motion.rests.size(), r.motion.turns.size(),
             r.motion.starts_at_rest()
                 ? fmt::format(" (at rest until t = {:.2f} s)", r.motion.initial_rest_end())
                 : std::string(" (turning from the start)"));
  if (!r.motion.turns.empty()) {
    fmt::print("  turn   start_s     end_s  angle_deg  rotation in p at its start [deg]\n");
    for (size_t i = 0; i < r.motion.turns.size() && i < shown; ++i) {
      const imu::Turn& t = r.motion.turns[i];
      fmt::print("  {:>4} {:9.2f} {:9.2f} {:10.3f}  {}\n", i + 1, t.start, t.end, deg(t.angle()),
                 vec_text(t.rotation_p, units::deg));
    }
    if (r.motion.turns.size() > shown) fmt::print("  ... {} more (--all)\n", r.motion.turns.size() - shown);
  }
  if (r.scheme_checked) {
    fmt::print("scheme      {}: {} matched, {} missing, {} wrong, {} unexpected\n", r.scheme, r.matched,
               r.missing, r.wrong, r.unexpected);
    fmt::print("  step turn  status      axis_err  angle_err  dwell found/expected  what\n");
    size_t printed = 0;
    for (const analysis::MoveCheck& c : r.moves) {
      // Matched moves are summarised unless --all; every other status is listed.
      if (c.status == analysis::MoveCheck::Status::kMatched && !all && printed >= 6) continue;
      ++printed;
      const std::string step = c.step >= 0 ? fmt::format("{}", c.step + 1) : "-";
      const std::string turn = c.turn >= 0 ? fmt::format("{}", c.turn + 1) : "-";
      const bool both = c.step >= 0 && c.turn >= 0;
      fmt::print("  {:>4} {:>4}  {:<10} {:>9} {:>10} {:>21}  {}\n", step, turn,
                 analysis::status_name(c.status), both ? fmt::format("{:.2f}", deg(c.axis_error)) : "",
                 both ? fmt::format("{:+.3f}", deg(c.angle_error)) : "",
                 both && c.dwell_known ? fmt::format("{:.2f}/{:.2f} s", c.dwell_found, c.dwell_expected) : "",
                 c.what);
    }
    if (!all && static_cast<int>(printed) < r.matched + r.missing + r.wrong + r.unexpected)
      fmt::print("  ... the other matched moves (--all)\n");
  }
  fmt::print("verdict     {}\n", r.sound() ? "sound" : "findings above (exit code 2)");
}

void run_inspect(const InspectArgs& a) {
  const pipeline::LogInspection li = pipeline::inspect_log(a.imu, a.scheme);
  if (a.json)
    fmt::print("{}\n", pipeline::inspection_json(li).dump(2));
  else
    print_table(li, a.all);
  if (!li.result.sound()) throw ExitCode{2};
}

}  // namespace

void register_inspect(CLI::App& app) {
  static InspectArgs a;
  CLI::App* c = app.add_subcommand(
      "inspect",
      "Check an IMU record before trusting it: rate, length, time-stamp gaps and order, saturation, spikes, "
      "rests and turns, and with --scheme each move matched, missing or wrong. Exit codes: 0 the record is "
      "sound, "
      "2 findings (listed), 1 the record or a flag cannot be read");
  c->add_option("imu", a.imu, "IMU log (PSINS .imu, rinskit .csv or .bin)")->required();
  c->add_option("--scheme", a.scheme, "scheme the turntable was told to run (built-in name or scheme file)");
  c->add_flag("--json", a.json, "print the document rinskit.inspection/1 (docs/inspect.md)");
  c->add_flag("--all", a.all,
              "list every turn and move (default: the first 12 turns, findings, 6 matched moves)");
  on_run(c, [] { run_inspect(a); });
}

}  // namespace rinskit::cli
