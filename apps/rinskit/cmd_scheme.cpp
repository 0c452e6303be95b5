// rinskit scheme list|show|dump|analyze|misalignment
#include <fmt/format.h>

#include "commands.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::cli {
namespace {

void show(const std::string& name) {
  const rotation::Scheme s = io::load_scheme(name);
  const rotation::TurntableMotion m(s);
  fmt::print("scheme {}: {}\nsource: {}\n", s.name, s.description, s.source);
  fmt::print("sequences: {}, period: {:.1f} s\n\n", s.steps.size(), m.period());
  fmt::print("{:>4}  {:>8}  {:>10}  {:>10}  {:>6}  {:>8}  {:>8}  {:>7}  {}\n", "seq", "IMU axis",
             "nav axis", "angle/deg", "gimbal", "rate/dps", "dwell/s", "t0/s", "position after");
  for (size_t i = 0; i < m.steps().size(); ++i) {
    const auto& r = m.steps()[i];
    std::string nav = "oblique";
    for (int j = 0; j < 3; ++j)
      if (std::abs(std::abs(r.axis_b(j)) - 1.0) < 1e-9) nav = fmt::format("{}{}", r.axis_b(j) > 0 ? '+' : '-', "ENU"[j]);
    std::string imu = "oblique";
    for (int j = 0; j < 3; ++j)
      if (std::abs(std::abs(r.axis_p(j)) - 1.0) < 1e-9) imu = fmt::format("{}{}", r.axis_p(j) > 0 ? '+' : '-', "xyz"[j]);
    fmt::print("{:>4}  {:>8}  {:>10}  {:>+10.1f}  {:>6}  {:>8.2f}  {:>8.1f}  {:>7.1f}  {}\n", i + 1, imu, nav,
               r.step.angle / units::deg, r.gimbal == rotation::Gimbal::kInner ? "inner" : "outer",
               r.step.rate / units::deg, r.step.dwell, r.t_start, rotation::describe_attitude(r.C_b_p_end));
  }
  fmt::print("\ncable wrap over a period: inner {:+.0f}..{:+.0f} deg, outer {:+.0f}..{:+.0f} deg\n",
             m.inner_min() / units::deg, m.inner_max() / units::deg, m.outer_min() / units::deg,
             m.outer_max() / units::deg);
}

}  // namespace

void register_scheme(CLI::App& app) {
  CLI::App* scheme = app.add_subcommand("scheme", "Rotation schemes: list, show, dump, analyse");
  scheme->require_subcommand(1);

  CLI::App* list = scheme->add_subcommand("list", "List the built-in schemes");
  on_run(list, [] {
    for (const auto& n : io::builtin_scheme_names()) {
      const auto s = io::load_scheme(n);
      fmt::print("{:<10} {:>3} sequences  {}\n", n, s.steps.size(), s.description);
    }
  });

  static std::string show_name;
  CLI::App* sh = scheme->add_subcommand("show", "Print a scheme's step table and positions");
  sh->add_option("scheme", show_name, "built-in name or scheme file")->required();
  on_run(sh, [] { show(show_name); });

  static std::string dump_name;
  CLI::App* dump = scheme->add_subcommand("dump", "Print a scheme as a file you can edit and load back");
  dump->add_option("scheme", dump_name, "built-in name or scheme file")->required();
  on_run(dump, [] { fmt::print("{}", io::scheme_text(dump_name)); });
}

}  // namespace rinskit::cli
