// rinskit scheme search [SEARCH] [--out DIR]: search for rotation schemes (docs/synthesis.md).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "commands.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/scheme_writer.hpp"
#include "rinskit/io/search_file.hpp"
#include <nlohmann/json.hpp>
#include "rinskit/io/search_report.hpp"
#include "rinskit/math/units.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {

struct SearchArgs {
  std::string search = "paper";
  std::string out;
  std::string seed, threads, generations, method;
  bool dump = false;
  bool json = false;
  bool list = false;
  bool confirm = false;
};

// The front as a picture: 3-day position error against the calibration's σ ratio, with the
// comparison schemes marked. Only if gnuplot is installed; the CSV is the result.
void plot_front(const std::filesystem::path& dir) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return;
  const std::filesystem::path csv = dir / "front.csv", png = dir / "front.png";
  const std::filesystem::path tmp = dir / fmt::format(".front.png.tmp{}", ::getpid());
  const std::filesystem::path script = dir / fmt::format(".front.gp{}", ::getpid());
  {
    std::ofstream g(script);
    auto q = [](const std::string& s) {
      std::string o = "'";
      for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
      return o + "'";
    };
    g << "set terminal pngcairo size 900,650 noenhanced\nset output " << q(tmp.string()) << "\n"
      << "set datafile separator ','\nset grid\nset key top right\n"
      << "set title 'Pareto front: navigation against calibration'\n"
      << "set xlabel 'max position error over the run [nmi]'\nset ylabel 'calibration: geometric mean of sigma/sigma0'\n"
      << "plot " << q(csv.string()) << " using ($1 ne '-' ? column('nav_position_nmi') : 1/0):"
      << "(column('calibration_mean_ratio')) with points pt 7 ps 1 title 'front', "
      << "'' using (strcol(1) eq '-' ? column('nav_position_nmi') : 1/0):(column('calibration_mean_ratio')):(strcol(2)) "
         "with labels point pt 5 ps 1.5 offset 1,1 title 'comparison'\n";
  }
  const int rc = std::system(fmt::format("gnuplot {} >/dev/null 2>&1", shell_quote(script.string())).c_str());
  std::error_code ec;
  std::filesystem::remove(script, ec);
  if (rc == 0 && std::filesystem::exists(tmp)) std::filesystem::rename(tmp, png, ec);
  std::filesystem::remove(tmp, ec);
}

int int_flag(const std::string& flag, const std::string& text, int min) {
  try {
    size_t pos = 0;
    const long v = std::stol(text, &pos);
    if (pos != text.size() || v < min) throw std::invalid_argument("");
    return static_cast<int>(v);
  } catch (const std::exception&) {
    throw io::InputError("command line", 0, flag, fmt::format("expected a whole number >= {}, got '{}'", min, text));
  }
}

void run_search_command(const SearchArgs& a) {
  if (a.list) {
    for (const auto& n : io::builtin_search_names()) {
      const synthesis::SearchSpec s = io::load_search(n);
      fmt::print("{:<10} {}\n", n, s.description);
    }
    return;
  }
  if (a.dump) {
    if (a.json) {  // the search request's JSON form
      const std::string text = io::search_text(a.search);
      if (std::filesystem::path(a.search).extension() == ".json") {
        io::load_search(a.search);  // checked as a search
        fmt::print("{}\n", nlohmann::ordered_json::parse(text).dump(2));
      } else {
        fmt::print("{}\n", io::search_json(text, a.search).dump(2));
      }
      return;
    }
    fmt::print("{}", io::search_text(a.search));
    return;
  }
  if (a.json) throw io::InputError("command line", 0, "--json", "goes with --dump (the search's JSON form); the report is --out's report.json");
  synthesis::SearchSpec spec = io::load_search(a.search);
  if (!a.seed.empty()) {
    try {
      size_t pos = 0;
      spec.options.seed = std::stoull(a.seed, &pos);
      if (pos != a.seed.size() || a.seed[0] == '-') throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw io::InputError("command line", 0, "--seed", fmt::format("expected a whole number >= 0, got '{}'", a.seed));
    }
  }
  if (!a.threads.empty()) spec.options.threads = int_flag("--threads", a.threads, 0);
  if (!a.generations.empty()) spec.options.generations = int_flag("--generations", a.generations, 0);
  if (!a.method.empty()) {
    if (a.method == "auto") spec.options.method = synthesis::SearchMethod::kAuto;
    else if (a.method == "exhaustive") spec.options.method = synthesis::SearchMethod::kExhaustive;
    else if (a.method == "genetic") spec.options.method = synthesis::SearchMethod::kGenetic;
    else throw io::InputError("command line", 0, "--method", fmt::format("expected auto, exhaustive or genetic, got '{}'", a.method));
  }

  install_interrupt_handler();
  const bool tty = ::isatty(2) == 1;
  auto last = std::chrono::steady_clock::now();
  const auto start = last;
  synthesis::SearchReport rep;
  try {
    rep = synthesis::run_search(spec, [&](long n, const std::string& family) {
      const auto now = std::chrono::steady_clock::now();
      if (tty && now - last > std::chrono::milliseconds(500)) {
        last = now;
        const double el = std::chrono::duration<double>(now - start).count();
        std::fprintf(stderr, "\rsearch: %s: %ld candidates, %.0f/s      ", family.c_str(), n, el > 0 ? n / el : 0.0);
        std::fflush(stderr);
      }
      return !interrupted();
    });
  } catch (const std::invalid_argument& e) {
    throw io::InputError(a.search, 0, "", e.what());
  }
  if (tty) std::fprintf(stderr, "\r%*s\r", 79, "");
  if (rep.result.stopped) fmt::print(stderr, "rinskit: scheme search: interrupted; reporting what was found so far\n");

  std::vector<std::string> files;
  if (!a.out.empty()) {
    const std::filesystem::path dir(a.out);
    std::filesystem::create_directories(dir);
    const synthesis::SchemeEvaluator ev(spec.design);
    for (size_t k = 0; k < rep.result.best.size(); ++k) {
      const synthesis::Candidate& c = rep.result.best[k];
      const std::string name = fmt::format("{}-best-{}", spec.name, k + 1);
      rotation::Scheme s = ev.scheme(c.moves, name);
      s.description = fmt::format("found by rinskit scheme search {}: {}", spec.name, synthesis::to_string(c.structure));
      s.source = fmt::format("rinskit scheme search {}, seed {}, fitness {:+.4f}{}", spec.name, spec.options.seed,
                             c.fitness, c.fitness <= 0 ? " (no worse than the target on every objective used)" : "");
      std::vector<std::string> comments = {
          fmt::format("Scheme {} of the search '{}' (docs/synthesis.md). Moves: ", k + 1, spec.name)};
      for (const auto& m : c.moves) comments.back() += synthesis::to_string(m) + " ";
      const std::string file = name + ".toml";
      io::write_file_atomically((dir / file).string(), io::format_scheme(s, comments));
      files.push_back(file);
    }
    io::write_file_atomically((dir / "front.csv").string(), io::search_front_csv(rep, spec));
    io::write_file_atomically((dir / "report.json").string(), io::search_report_json(rep, spec));
    io::write_file_atomically((dir / "report.md").string(), io::search_report_markdown(rep, spec, files));
    plot_front(dir);
  }
  fmt::print("{}", io::search_report_markdown(rep, spec, files));
  if (!a.out.empty()) fmt::print("\nwrote {}: report.md, report.json, front.csv, {} scheme files\n", a.out, files.size());
  if (a.confirm) {
    // The library's covariance analysis and SOM on the best schemes (the fast objectives' check).
    fmt::print("\nconfirmation by analysis::analyze_covariance and analyze_som:\n");
    const synthesis::SchemeEvaluator ev(spec.design);
    for (size_t k = 0; k < rep.result.best.size() && k < 3; ++k) {
      const synthesis::CalibrationCheck cc = synthesis::check_calibration(ev.scheme(rep.result.best[k].moves, "x"), spec.design);
      const synthesis::Objectives& o = rep.result.best[k].eval.objectives;
      fmt::print("  best-{}: calibration mean {:.5f} (fast {:.5f}), worst {:.5f} (fast {:.5f}), full rank at {} "
                 "(fast {:.0f}), sigma_min {:.4g} (fast {:.4g})\n",
                 k + 1, cc.ratio_mean, o[synthesis::Objective::kCalibrationMean], cc.ratio_worst,
                 o[synthesis::Objective::kCalibrationWorst], cc.full_rank_position,
                 o[synthesis::Objective::kFullRankPosition], cc.sigma_min, o[synthesis::Objective::kSomSigmaMin]);
    }
  }
}

}  // namespace

void register_scheme_search(CLI::App* scheme) {
  static SearchArgs a;
  CLI::App* sub = scheme->add_subcommand(
      "search", "Search for rotation schemes for a turntable and timing: the Pareto front of the modulation, "
                "observability, calibration and navigation objectives, and the best schemes as files");
  sub->add_option("search", a.search, "built-in search name or search file (default: paper)");
  sub->add_option("--out", a.out, "folder for report.md, report.json, front.csv (and front.png) and the best schemes");
  sub->add_option("--seed", a.seed, "seed of the genetic search (overrides the file's)");
  sub->add_option("--threads", a.threads, "threads, 0 = all (overrides the file's); the result does not depend on it");
  sub->add_option("--generations", a.generations, "generations per family of the genetic search (overrides the file's)");
  sub->add_option("--method", a.method, "auto|exhaustive|genetic (overrides the file's)");
  sub->add_flag("--dump", a.dump, "print the search file (the built-in default: rinskit scheme search --dump > my.toml)");
  sub->add_flag("--json", a.json, "with --dump: print the search's JSON form (a .json search file is read as one)");
  sub->add_flag("--list", a.list, "list the built-in searches");
  sub->add_flag("--confirm", a.confirm,
                "check the best schemes' calibration objectives with the library's covariance analysis and SOM");
  on_run(sub, [] { run_search_command(a); });
}

}  // namespace rinskit::cli
