// rinskit trajectory list|show|dump: the built-in trajectories and trajectory files.
#include <fmt/format.h>

#include "commands.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::cli {
namespace {

std::string duration_text(double s) {
  if (s >= 2 * units::day) return fmt::format("{:.2f} d", s / units::day);
  if (s >= 2 * units::hour) return fmt::format("{:.2f} h", s / units::hour);
  return fmt::format("{:.0f} s", s);
}

void show(const std::string& name) {
  const auto tr = io::load_trajectory(name);
  const traj::TrajectorySpec& sp = tr->spec();
  fmt::print("trajectory {}: {}\n", sp.name, sp.description);
  fmt::print("start: {:.6f} deg, {:.6f} deg, {:.1f} m, heading {:.1f} deg, speed {:.2f} m/s\n",
             sp.start.position.lat / units::deg, sp.start.position.lon / units::deg, sp.start.position.h,
             sp.start.heading / units::deg, sp.start.speed);
  fmt::print("duration: {} ({:.0f} s), sea state: {}\n\n", duration_text(tr->duration()), tr->duration(),
             sp.sea.active() ? (sp.sea.name.empty() ? "custom" : sp.sea.name) : "none");
  fmt::print("{:>4}  {:<10}  {:>9}  {:>9}  {:>10}  {:>9}  {:>9}  {:>9}  {:>9}\n", "seg", "kind", "start [s]", "end [s]",
             "dist [m]", "v [m/s]", "a [m/s2]", "r [deg/s]", "w [m/s]");
  double total = 0;
  for (std::size_t i = 0; i < tr->summaries().size(); ++i) {
    const traj::SegmentSummary& s = tr->summaries()[i];
    total += s.distance;
    fmt::print("{:>4}  {:<10}  {:>9.1f}  {:>9.1f}  {:>10.1f}  {:>9.2f}  {:>9.3f}  {:>9.3f}  {:>9.2f}\n", i + 1,
               traj::segment_kind_name(s.kind), s.t_start, s.t_end, s.distance, s.max_speed, s.max_acceleration,
               s.max_turn_rate / units::deg, s.max_climb_rate);
  }
  const earth::Geodetic lo = tr->min_position(), hi = tr->max_position();
  fmt::print("\ndistance: {:.3f} km; yaw rate up to {:.3f} deg/s, yaw acceleration up to {:.3f} deg/s^2\n", total / 1000.0,
             tr->max_yaw_rate() / units::deg, tr->max_yaw_acceleration() / units::deg);
  fmt::print("bounding box: latitude {:.6f}..{:.6f} deg, longitude {:.6f}..{:.6f} deg, height {:.1f}..{:.1f} m\n",
             lo.lat / units::deg, hi.lat / units::deg, lo.lon / units::deg, hi.lon / units::deg, lo.h, hi.h);
}

}  // namespace

void register_trajectory(CLI::App& app) {
  CLI::App* t = app.add_subcommand("trajectory", "Vehicle trajectories: list, show, dump");
  t->require_subcommand(1);

  CLI::App* list = t->add_subcommand("list", "List the built-in trajectories");
  on_run(list, [] {
    for (const auto& n : io::builtin_trajectory_names()) {
      const auto tr = io::load_trajectory(n);
      fmt::print("{:<10} {:>8}  {}\n", n, duration_text(tr->duration()), tr->spec().description);
    }
  });

  static std::string show_name;
  CLI::App* sh = t->add_subcommand("show", "Print a trajectory's segments, their times, distances and rates");
  sh->add_option("trajectory", show_name, "built-in name or trajectory file")->required();
  on_run(sh, [] { show(show_name); });

  static std::string dump_name;
  CLI::App* dump = t->add_subcommand("dump", "Print a trajectory as a file you can edit and load back");
  dump->add_option("trajectory", dump_name, "built-in name or trajectory file")->required();
  on_run(dump, [] { fmt::print("{}", io::trajectory_text(dump_name)); });
}

}  // namespace rinskit::cli
