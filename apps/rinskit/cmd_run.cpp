// rinskit run: simulate, align and navigate in one streaming pipeline with no intermediate
// files, for long studies. Memory does not grow with the duration.
#include <sys/resource.h>

#include <chrono>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <utility>

#include "commands.hpp"
#include "flags.hpp"
#include "pipeline_flags.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/run_request.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct RunCmdFlags {
  RunFlags run;
  std::string out;                   // folder for series
  std::string summary;               // summary JSON (default OUT/summary.json)
  bool json = false;                 // the summary on standard output instead of the line
  std::string output_rate = "0.1 Hz";  // navigation CSV rate
  std::string check_rate = "1 Hz";   // rate at which errors are compared with the truth
  std::string align_length = "5 min";
  std::string coarse_length = "60 s";
  std::string frame = "enu";
  int samples_per_update = 2;
  std::string calibration;           // compensate the simulated record with it
  int monte_carlo = 0;               // seeds --seed … --seed + N − 1 side by side (0: one run)
};


double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kB
}

// 1 / a rate given with its unit; the library checks that it is a whole number of samples.
double interval_of(const std::string& flag, const std::string& rate_text) {
  const double r = flag_quantity(flag, rate_text, io::Dimension::kFrequency);
  if (!(r > 0)) throw io::InputError("command line", 0, flag, "must be > 0 Hz");
  return 1.0 / r;
}

// The pipeline under the progress line and Ctrl-C; then the request's notes, once the run is known
// to be sound.
template <class Run>
auto with_progress(Progress& progress, const pipeline::RunRequest& q, Run&& run) {
  const pipeline::ProgressFn keep_going = [&](std::int64_t done, std::int64_t) {
    progress.update(done);
    return !interrupted();
  };
  try {
    auto result = run(keep_going);
    progress.finish();
    for (const std::string& n : q.notes) fmt::print(stderr, "rinskit run: {}\n", n);
    return result;
  } catch (const pipeline::Cancelled&) {
    progress.finish();
    fmt::print(stderr, "rinskit: run: interrupted; no output written\n");
    throw ExitCode{130};
  }
}

// The summary document to --summary (or OUT/summary.json) and, with --json, to standard output;
// true if it was printed (instead of the line).
bool emit_summary(const RunCmdFlags& f, const std::filesystem::path& dir, const pipeline::Json& j) {
  const std::string text = j.dump(2) + "\n";
  std::string summary = f.summary;
  if (summary.empty() && !f.out.empty()) summary = (dir / "summary.json").string();
  if (!summary.empty()) io::write_file_atomically(summary, text);
  if (f.json) fmt::print("{}", text);
  return f.json;
}

void run_pipeline(const RunCmdFlags& f) {
  const io::RunConfig config = f.run.resolve();
  if (f.summary == "-")
    throw io::InputError("command line", 0, "--summary", "'-' is not standard output: --json prints the summary");
  // The flags as the run request (pipeline/run_request.hpp): its defaults and checks are the
  // library's, as for Python and the study.
  pipeline::Json opts = {{"output_interval_s", interval_of("--output-rate", f.output_rate)},
                         {"check_interval_s", interval_of("--check-rate", f.check_rate)},
                         {"align_length_s", flag_quantity("--align-length", f.align_length, io::Dimension::kTime)},
                         {"coarse_length_s", flag_quantity("--coarse-length", f.coarse_length, io::Dimension::kTime)},
                         {"samples_per_update", f.samples_per_update}};
  if (!f.calibration.empty()) opts["calibration"] = f.calibration;
  const pipeline::FieldName names = [](const std::string& key) -> std::string {
    static const FlagNames flags = {{"output_interval_s", "--output-rate"},   {"check_interval_s", "--check-rate"},
                                    {"align_length_s", "--align-length"},     {"coarse_length_s", "--coarse-length"},
                                    {"samples_per_update", "--samples-per-update"}, {"calibration", "--calibration"},
                                    {"start_after_s", "--start-after"}};
    const auto it = flags.find(key);
    return it == flags.end() ? key : it->second;
  };
  const pipeline::RunRequest q = pipeline::run_request(
      pipeline::Json{{"run", pipeline::run_config_json(config)}, {"options", opts}}, "command line", names);
  const io::ResolvedRun& run = q.run;
  const io::RunConfig& cfg = run.config;
  const io::NavFrame frame = nav_frame("--frame", f.frame);
  const std::filesystem::path dir = f.out.empty() ? std::filesystem::path() : std::filesystem::path(f.out);
  if (!f.out.empty()) std::filesystem::create_directories(dir);
  if (f.monte_carlo != 0 && (f.monte_carlo < 2 || f.monte_carlo > 100000))
    throw io::InputError("command line", 0, "--monte-carlo", fmt::format("expected 2 to 100000 seeds, got {}", f.monte_carlo));
  if (f.monte_carlo != 0 && cfg.seed > std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(f.monte_carlo))
    throw io::InputError("command line", 0, "--seed", "with --monte-carlo N, the seeds --seed … --seed + N − 1 must fit 64 bits");
  std::unique_ptr<io::NavCsvWriter> csv;
  if (!f.out.empty() && f.monte_carlo == 0)
    csv = std::make_unique<io::NavCsvWriter>((dir / "nav.csv").string(),
                                             frame, true);
  pipeline::EpochSink sink;
  if (csv) sink = [&](const pipeline::NavEpoch& e) { csv->write(nav_record(e)); };

  install_interrupt_handler();
  Progress progress("run", run.samples);
  const auto t_start = std::chrono::steady_clock::now();
  if (f.monte_carlo != 0) {
    // The seeds side by side on one truth (pipeline::run_simulation_seeds); summary.json only.
    std::vector<std::uint64_t> seeds;
    for (int k = 0; k < f.monte_carlo; ++k) seeds.push_back(cfg.seed + static_cast<std::uint64_t>(k));
    const std::vector<pipeline::SimulatedRunResult> all = with_progress(progress, q, [&](const pipeline::ProgressFn& p) {
      return pipeline::run_request_simulation_seeds(q, seeds, {}, p);
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    pipeline::Json j = pipeline::run_monte_carlo_json(run, seeds, all);
    j["wall_time_s"] = wall;
    j["ns_per_seed_sample"] = 1e9 * wall / (static_cast<double>(run.samples) * static_cast<double>(seeds.size()));
    j["peak_memory_mb"] = peak_rss_mb();
    if (!emit_summary(f, dir, j)) {
      const pipeline::Json& st = j["statistics"];
      auto mean_sd = [](const pipeline::Json& m) {
        return fmt::format("{:.3f} ± {:.3f}", m["mean"].get<double>(), m["sd"].get<double>());
      };
      fmt::print("{} | {} | {:.3g} d, {} seeds from {}: max position error {} nmi (min {:.3f}, max {:.3f}), "
                 "max |dv| E {} N {} m/s, max attitude error {} arcsec  [{:.2f} s]\n",
                 run.scheme.name, cfg.errors, all.front().duration / units::day, seeds.size(), seeds.front(),
                 mean_sd(st["max_horizontal_position_error_nmi"]),
                 st["max_horizontal_position_error_nmi"]["min"].get<double>(),
                 st["max_horizontal_position_error_nmi"]["max"].get<double>(),
                 mean_sd(st["max_abs_velocity_error_mps"]["E"]), mean_sd(st["max_abs_velocity_error_mps"]["N"]),
                 mean_sd(st["max_attitude_error_arcsec"]), wall);
    }
    return;
  }
  const pipeline::SimulatedRunResult res = with_progress(progress, q, [&](const pipeline::ProgressFn& p) {
    return pipeline::run_request_simulation(q, sink, p);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (csv) csv->commit();

  pipeline::Json j = pipeline::simulated_run_json(run, res);
  j["wall_time_s"] = wall;
  j["ns_per_sample"] = 1e9 * wall / static_cast<double>(run.samples);
  j["peak_memory_mb"] = peak_rss_mb();
  if (!emit_summary(f, dir, j)) {
    const pipeline::ErrorStatistics& st = res.stats;
    fmt::print("{} | {} | {:.3g} d: max |dv| E {:.3f} N {:.3f} m/s, max position error {:.3f} nmi ({:.1f} m), "
               "final {:.1f} m, max attitude error {:.2f} arcsec  [{:.2f} s]\n",
               run.scheme.name, cfg.errors, res.duration / units::day, st.max_abs_dv.x(), st.max_abs_dv.y(),
               st.max_horizontal / units::nmi, st.max_horizontal, st.final_horizontal, st.max_att / units::arcsec,
               wall);
  }
}

}  // namespace

void register_run(CLI::App& app) {
  static RunCmdFlags f;
  CLI::App* sub = app.add_subcommand(
      "run", "Simulate, align and navigate in one streaming pipeline (no intermediate files)");
  add_run_flags(sub, &f.run, /*with_init=*/true);
  sub->add_option("--out", f.out, "output folder for the navigation series (nav.csv) and summary.json");
  sub->add_option("--summary", f.summary, "summary JSON file to write (default OUT/summary.json with --out)");
  sub->add_flag("--json", f.json, "print the summary JSON (rinskit.run, docs/results.md) instead of the line");
  sub->add_option("--output-rate", f.output_rate, "rate of the navigation CSV, with unit (default '0.1 Hz')");
  sub->add_option("--check-rate", f.check_rate,
                  "rate at which the navigation is compared with the truth for the maxima (default '1 Hz')");
  sub->add_option("--align-length", f.align_length,
                  "alignment length with --init align (default '5 min'; the turntable rests for it unless "
                  "--start-after says otherwise)");
  sub->add_option("--coarse-length", f.coarse_length, "coarse part of the alignment (default '60 s')");
  sub->add_option("--frame", f.frame, "axes of the CSV: enu (default) or ned");
  sub->add_option("--samples-per-update", f.samples_per_update, "IMU samples per strapdown update, 1-4 (default 2)");
  sub->add_option("--calibration", f.calibration,
                  "compensate the simulated IMU with this calibration (rinskit calibrate --out) before navigating");
  sub->add_option("--monte-carlo", f.monte_carlo,
                  "N seeds from --seed on, run side by side on one truth (the strapdown in SIMD lanes): each "
                  "seed's maxima and their mean, spread, min and max (rinskit.run-monte-carlo); --out writes "
                  "summary.json only");
  on_run(sub, [] { run_pipeline(f); });
}

}  // namespace rinskit::cli
