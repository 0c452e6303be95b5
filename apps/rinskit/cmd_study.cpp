// rinskit study [FILE]: run a study (the built-in one is the paper's evaluation) and write its
// report; rinskit paper: the built-in study; rinskit job SPEC: run one job spec (a child's work).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <optional>

#include "commands.hpp"
#include "rinskit/version.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/builtin_data.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/study/job.hpp"
#include "rinskit/study/results.hpp"
#include "rinskit/study/runner.hpp"
#include "rinskit/study/study.hpp"
#include "run_options.hpp"


namespace rinskit::cli {
namespace {
namespace fs = std::filesystem;
using study::Json;

struct StudyArgs {
  std::string file = "paper";
  std::string out;
  int jobs = 0;
  std::string dask;
  bool quick = false;
  bool no_report = false;
  bool dump = false;
  bool list = false;
};

std::string fmt_cell(const Json& v, int digits = 3) {
  if (v.is_null()) return "-";
  if (v.is_number_integer() || v.is_number_unsigned()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{:.{}g}", v.get<double>(), digits);
  return v.dump();
}

void print_summary(const Json& results) {
  const Json& s = results["summary"];
  fmt::print("\n{}\n", results["study"]["title"].get<std::string>());
  std::string head = fmt::format("{:<40}", "metric");
  for (const auto& r : s["rows"]) head += fmt::format(" {:>10}", r["scheme"].get<std::string>());
  fmt::print("{}\n", head);
  for (const auto& c : s["columns"]) {
    std::string line = fmt::format("{:<40}", fmt::format("{} [{}]", c["label"].get<std::string>(), c["unit"].get<std::string>()));
    bool any = false;
    for (const auto& r : s["rows"]) {
      const Json& v = r.contains(c["key"].get<std::string>()) ? r[c["key"].get<std::string>()] : Json(nullptr);
      any = any || !v.is_null();
      line += fmt::format(" {:>10}", fmt_cell(v));
    }
    if (any) fmt::print("{}\n", line);
  }
}

void run_study(const StudyArgs& a) {
  if (a.list) {
    for (const auto& n : study::StudyConfig::builtin_names()) fmt::print("{}\n", n);
    return;
  }
  if (a.dump) {
    fmt::print("{}", io::builtin_or_file("studies", a.file, "study").text);
    return;
  }
  // Everything is checked before any job runs: the file, the schemes, the error model, the
  // recordings, the output folder.
  const study::StudyConfig cfg = study::load_study(a.file);
  if (a.jobs < 0) throw io::InputError("command line", 0, "--jobs", "expected a number of jobs >= 0");
  const std::vector<Json> specs = study::plan_study(cfg, a.quick);
  const std::string out = !a.out.empty() ? a.out : (fs::path("out") / cfg.name).string();
  const study::JobStore store(out);
  io::write_file_atomically((fs::path(out) / "study.json").string(), study::study_document(cfg, a.quick).dump(1) + "\n");
  const std::size_t pending = study::pending_jobs(specs, store).size();
  {
    std::size_t stale = 0;
    std::string from;
    for (const Json& s : specs)
      if (std::optional<std::string> f = store.stale(s)) {
        ++stale;
        from = *f;
      }
    if (stale > 0)
      fmt::print(stderr, "rinskit study: {} saved job(s) were made by {}, not rinskit {}: computing them again\n",
                 stale, from, kVersion);
  }
  fmt::print(stderr, "rinskit study {}: {} jobs ({} saved from an earlier run), outputs in {}\n", cfg.name,
             specs.size(), specs.size() - pending, out);

  if (!a.dask.empty()) {
    // The pending jobs run on a Dask cluster through the Python module; each is saved as it
    // completes, exactly as here.
    const std::string cmd = python_command(fmt::format("-m rinskit.dask_study --address {} --out {} --study {}{}",
                                                       shell_quote(a.dask), shell_quote(out), shell_quote(a.file),
                                                       a.quick ? " --quick" : ""));
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      fmt::print(stderr, "rinskit: study: the Dask run failed (exit {}); saved jobs are kept, run again to resume\n", rc);
      throw ExitCode{1};
    }
  } else {
    install_interrupt_handler();
    const bool tty = ::isatty(2) == 1;
    study::RunOptions ro;
    ro.jobs = a.jobs;
    ro.keep_going = [] { return !interrupted(); };
    ro.progress = [&](const study::StudyProgress& p) {
      if (p.last_id.empty()) return;
      const std::string left = p.done < p.total ? fmt::format(", about {:.0f} s left", p.remaining) : "";
      const std::string what = p.last_failed ? "FAILED" : p.last_status;
      if (tty)
        std::fprintf(stderr, "\r[%zu/%zu] %s %s%s%s", p.done, p.total, p.last_id.c_str(), what.c_str(), left.c_str(),
                     "          ");
      else
        std::fprintf(stderr, "[%zu/%zu] %s %s%s\n", p.done, p.total, p.last_id.c_str(), what.c_str(), left.c_str());
      std::fflush(stderr);
    };
    try {
      study::run_jobs(specs, store, ro);
    } catch (const pipeline::Cancelled&) {
      fmt::print(stderr, "\nrinskit: study: interrupted; finished jobs are saved in {}, run again to resume\n", out);
      throw ExitCode{130};
    }
    if (tty) std::fprintf(stderr, "\n");
  }
  const std::vector<study::JobRecord> records = study::load_records(specs, store);
  const Json results = study::write_results(cfg, a.quick, records, store);
  std::size_t failed = 0;
  for (const auto& j : results["jobs"])
    if (j["status"] == "failed") {
      ++failed;
      fmt::print(stderr, "  {}: {}\n", j["id"].get<std::string>(), j.value("error", std::string()));
    }
  print_summary(results);
  fmt::print("\nresults: {}\n", (fs::path(out) / "results.json").string());
  if (!a.no_report) {
    const std::string cmd = python_command(fmt::format("-m rinskit.report {}", shell_quote(out)));
    if (std::system(cmd.c_str()) != 0) {
      fmt::print(stderr,
                 "rinskit: study: the report could not be drawn (it needs {} with matplotlib and the rinskit "
                 "Python package; see scripts/install-deps.sh); results.json and the CSVs are written\n",
                 RINSKIT_PYTHON);
      throw ExitCode{1};
    }
    fmt::print("report: {}\n", (fs::path(out) / "report.html").string());
  }
  if (failed > 0) {
    fmt::print(stderr, "rinskit: study: {} of {} jobs failed (see above)\n", failed, specs.size());
    throw ExitCode{1};
  }
}

void add_study_flags(CLI::App* sub, StudyArgs& a, bool with_file) {
  if (with_file)
    sub->add_option("study", a.file, "study file (TOML, docs/study.md) or built-in name (default: paper)");
  sub->add_flag("--quick", a.quick,
                "shorten the navigation runs, the calibrations and the Monte Carlo counts (the study's [quick] and quick_* fields)");
  sub->add_option("--out", a.out, "output folder (default out/NAME)");
  sub->add_option("--jobs", a.jobs, "jobs run at once (default: the number of cores)");
  sub->add_option("--dask", a.dask, "run the jobs on the Dask scheduler at ADDRESS (e.g. tcp://host:8786)");
  sub->add_flag("--no-report", a.no_report, "write results.json and the CSVs only, not report.html");
}

void run_one_job(const std::string& path) {
  std::string text;
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
  } else {
    text = io::read_text_file(path);
  }
  fmt::print("{}\n", study::run_job_text(text));
}

}  // namespace

void register_study(CLI::App& app) {
  static StudyArgs sa;
  CLI::App* st = app.add_subcommand(
      "study", "Run a study (candidate schemes through every analysis) and write OUT/report.html, results.json, CSVs");
  add_study_flags(st, sa, true);
  st->add_flag("--dump", sa.dump, "print the study file (e.g. the built-in 'paper') to start your own");
  st->add_flag("--list", sa.list, "list the built-in studies");
  on_run(st, [] { run_study(sa); });

  static StudyArgs pa;
  CLI::App* pp = app.add_subcommand(
      "paper", "The main job: the built-in study 'paper' (reproduce Fan et al. 2021), report in out/paper");
  add_study_flags(pp, pa, false);
  on_run(pp, [] { run_study(pa); });

  static std::string spec;
  CLI::App* jb = app.add_subcommand("job", "Run one study job from its JSON spec (FILE or - for stdin); print its result");
  jb->add_option("spec", spec, "job spec, JSON")->required();
  on_run(jb, [] { run_one_job(spec); });
}

}  // namespace rinskit::cli
