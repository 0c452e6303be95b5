// rinskit allan IMU: the Allan deviation of a log's six channels and the noise terms fitted to it
// (docs/noise.md). The library computes; this file parses flags, prints and writes files.
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <unistd.h>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "flags.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/noise/allan.hpp"
#include "rinskit/pipeline/allan_run.hpp"
#include "run_options.hpp"


namespace rinskit::cli {
namespace {
namespace fs = std::filesystem;

struct AllanArgs {
  std::string imu, out, start = "0 s", length, kind = "overlapping", rest_threshold = "1 deg/s";
  int points_per_decade = 10;
  double confidence = 0.683;
  bool json = false, no_plot = false, rest_only = false;
};

pipeline::AllanRequest request_of(const AllanArgs& a) {
  pipeline::AllanRequest r;
  if (!noise::parse_kind(a.kind, &r.allan.kind))
    throw io::InputError("command line", 0, "--kind", fmt::format("expected overlapping, modified or hadamard, got '{}'", a.kind));
  r.allan.points_per_decade = a.points_per_decade;
  r.allan.confidence = a.confidence;
  r.start = flag_quantity("--start", a.start, io::Dimension::kTime);
  if (!a.length.empty()) r.length = flag_quantity("--length", a.length, io::Dimension::kTime);
  r.rest_threshold = flag_quantity("--rest-threshold", a.rest_threshold, io::Dimension::kAngularRate);
  r.rest_only = a.rest_only;
  std::string why;
  if (!r.is_valid(&why)) throw io::InputError("command line", 0, "", why);
  return r;
}


void print_text(const pipeline::AllanAnalysis& a, const pipeline::Json& j) {
  const noise::AllanResult& r = a.deviation;
  fmt::print("{} deviation of {}: {} samples at {:g} s ({:.1f} s from t = {:.3f} s), {} cluster times {:.4g} to {:.4g} s\n",
             noise::kind_name(r.kind), a.source, r.samples, r.dt, a.duration, a.t_start, r.tau.size(), r.tau.front(),
             r.tau.back());
  if (!a.intervals.empty() && (a.intervals.size() > 1 || a.skipped_intervals > 0)) {
    fmt::print("{} rest intervals pooled ({} left out as too short):", a.intervals.size(), a.skipped_intervals);
    for (std::size_t i = 0; i < a.intervals.size() && i < 4; ++i)
      fmt::print(" {:.1f} s for {:.1f} s;", a.intervals[i].first, a.intervals[i].second);
    fmt::print("{}\n", a.intervals.size() > 4 ? " ... (all in the JSON's rest_intervals)" : "");
  }
  fmt::print("{:>10}", "tau [s]");
  for (int ch = 0; ch < noise::kChannels; ++ch)
    fmt::print(" {:>12}", fmt::format("{} [{}]", noise::channel_name(ch), ch < 3 ? "deg/h" : "ug"));
  fmt::print("\n");
  for (std::size_t i = 0; i < r.tau.size(); ++i) {
    fmt::print("{:>10.4g}", r.tau[i]);
    for (int ch = 0; ch < noise::kChannels; ++ch)
      fmt::print(" {:>12.5g}", r.dev[ch][i] / (ch < 3 ? units::deg_per_h : units::ug));
    fmt::print("\n");
  }
  fmt::print("\nfitted noise (1 sigma; tau range it was read from):\n");
  for (int ch = 0; ch < noise::kChannels; ++ch) {
    const pipeline::Json& c = j[noise::channel_name(ch)];
    if (c.contains("fit_status")) {
      fmt::print("  {}: {}\n", noise::channel_name(ch), c["fit_status"].get<std::string>());
      continue;
    }
    if (c["fit_rms_residual"].get<double>() > noise::kPoorFitResidual)
      fmt::print("  {}: warning: the five terms do not explain this deviation (RMS weighted residual {:.3g}); "
                 "something else shapes it (vibration, motion, a periodic error), so read the terms as upper bounds\n",
                 noise::channel_name(ch), c["fit_rms_residual"].get<double>());
    for (const auto& [key, t] : c["fit"].items()) {
      if (t.is_null())
        fmt::print("  {} {:<16} -  ({})\n", noise::channel_name(ch), key, c["fit_notes"][key].get<std::string>());
      else
        fmt::print("  {} {:<16} {:.4g} {} ± {:.2g}  (tau {:.4g} to {:.4g} s)\n", noise::channel_name(ch), key,
                   t["value"].get<double>(), t["unit"].get<std::string>(), t["sigma"].get<double>(),
                   t["tau_range_s"][0].get<double>(), t["tau_range_s"][1].get<double>());
    }
  }
  for (int ch = 0; ch < noise::kChannels; ++ch)
    if (r.constant[ch])
      fmt::print("note: {} is constant over the record: its deviation is zero and nothing is fitted\n",
                 noise::channel_name(ch));
}

void run_allan(const AllanArgs& a) {
  const pipeline::AllanRequest req = request_of(a);
  // Progress on a terminal only (long records: 86 million samples take about half a minute).
  const bool tty = isatty(fileno(stderr));
  std::function<void(std::int64_t)> show;
  if (tty) show = [](std::int64_t n) { std::fprintf(stderr, "\rallan: %.1f million samples", 1e-6 * static_cast<double>(n)); };
  const pipeline::AllanAnalysis an = pipeline::analyse_allan_log(a.imu, req, show);
  if (tty) std::fprintf(stderr, "\r%40s\r", "");
  bool all_constant = true;
  for (bool c : an.deviation.constant) all_constant = all_constant && c;
  if (all_constant)
    throw io::InputError(a.imu, 0, "",
                         "the record is constant on every channel: every deviation is zero and there is no noise to fit");
  const pipeline::Json j = pipeline::allan_json(an);
  if (!a.out.empty()) {
    fs::create_directories(a.out);
    const std::string dir = a.out;
    io::write_file_atomically((fs::path(dir) / "allan.csv").string(), pipeline::allan_csv(an));
    io::write_file_atomically((fs::path(dir) / "allan.json").string(), j.dump(2) + "\n");
    io::write_file_atomically((fs::path(dir) / "noise.toml").string(), pipeline::allan_error_model_text(an));
    if (!a.no_plot) {
      const std::string png = (fs::path(dir) / "allan.png").string();
      const std::string cmd = python_command(fmt::format("-m rinskit.plots allan {} {}",
                                                         shell_quote((fs::path(dir) / "allan.json").string()),
                                                         shell_quote(png)));
      if (std::system(cmd.c_str()) != 0) {
        fmt::print(stderr,
                   "rinskit: allan: the plot could not be drawn (it needs {} with matplotlib and the rinskit Python "
                   "package); allan.csv, allan.json and noise.toml are written\n",
                   RINSKIT_PYTHON);
        throw ExitCode{1};
      }
    }
  }
  if (a.json) {
    fmt::print("{}\n", j.dump(2));
    return;
  }
  print_text(an, j);
  if (!a.out.empty())
    fmt::print("\nwritten: {0}/allan.csv, {0}/allan.json, {0}/noise.toml{1}\n", a.out,
               a.no_plot ? "" : fmt::format(", {}/allan.png", a.out));
}

}  // namespace

void register_allan(CLI::App& app) {
  static AllanArgs a;
  CLI::App* c = app.add_subcommand(
      "allan", "Allan deviation of an IMU log's gyros and accelerometers, and the noise terms fitted to it");
  c->add_option("imu", a.imu, "IMU log (PSINS .imu, rinskit .csv or .bin), recorded at rest")->required();
  c->add_flag("--json", a.json, "print the result as JSON (schema rinskit.allan/1)");
  c->add_option("--out", a.out, "folder to write allan.csv, allan.json, noise.toml (error model) and allan.png");
  c->add_option("--start", a.start, "analyse from this time after the record's start, with unit (default '0 s')");
  c->add_option("--length", a.length, "analyse this long, with unit (default: to the end)");
  c->add_option("--points-per-decade", a.points_per_decade, "cluster times per decade (default 10)")
      ->check(CLI::Range(1, 100));
  c->add_option("--kind", a.kind, "overlapping (default; the noise fit needs it), modified or hadamard");
  c->add_option("--confidence", a.confidence, "two-sided probability of the intervals (default 0.683)")
      ->check(CLI::Range(0.01, 0.999));
  c->add_option("--rest-threshold", a.rest_threshold,
                "a 1 s mean rate above this is a turn, which is refused (default '1 deg/s')");
  c->add_flag("--rest-only", a.rest_only,
              "on a turning record, pool the deviations of its rest intervals instead of refusing it");
  c->add_flag("--no-plot", a.no_plot, "with --out: do not draw allan.png");
  on_run(c, [] { run_allan(a); });
}

}  // namespace rinskit::cli
