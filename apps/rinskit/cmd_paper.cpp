// rinskit paper: the main job. Reproduces Fan et al. 2021 on built-in defaults by running the
// same commands a user would (see job_runner.hpp), then writes report.md beside their outputs.
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "job_runner.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"

namespace rinskit::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct PaperArgs {
  std::string out = "out/paper";
  int jobs = 0;
  bool quick = false;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json load_json(const fs::path& p) {
  try {
    return json::parse(slurp(p));
  } catch (const std::exception& e) {
    throw io::InputError(p.string(), 0, "", fmt::format("the main job could not read its own output: {}", e.what()));
  }
}

// A scheme's object in observability JSON, whether it was run alone or side by side.
const json& scheme_obj(const json& j, size_t i) {
  if (j.contains("schemes")) return j.at("schemes").at(i);
  return j;
}

class Paper {
 public:
  explicit Paper(PaperArgs a) : a_(std::move(a)), dir_(a_.out) {}

  void run() {
    fs::create_directories(dir_);
    plan();
    const int parallel = a_.jobs > 0 ? a_.jobs : std::max(1u, std::thread::hardware_concurrency());
    fmt::print(stderr, "rinskit paper: {} jobs, {} at a time, outputs in {}\n", jobs_.size(), parallel, dir_.string());
    const int failed = run_jobs(jobs_, parallel);
    write_report();
    fmt::print("report: {}\n", (dir_ / "report.md").string());
    if (failed > 0) {
      fmt::print(stderr, "rinskit paper: {} of {} jobs failed (see above)\n", failed, jobs_.size());
      throw ExitCode{1};
    }
  }

 private:
  Job& add(const std::string& name, std::vector<std::string> args, const std::string& out) {
    jobs_.push_back(Job{name, std::move(args), (dir_ / out).string()});
    return jobs_.back();
  }
  const Job& job(const std::string& name) const {
    for (const auto& j : jobs_)
      if (j.name == name) return j;
    throw std::logic_error("no job " + name);
  }
  bool ok(const std::string& name) const { return job(name).exit_code == 0; }
  std::string out_of(const std::string& name) const { return slurp(job(name).stdout_path); }

  void plan() {
    add("table2", {"scheme", "show", "fan48"}, "table2-fan48.txt");
    for (const char* s : {"fan48", "yuan16", "fan48-table3", "cal18"}) {
      add(fmt::format("analyze-{}", s), {"scheme", "analyze", s, "--json"}, fmt::format("analyze-{}.json", s));
      add(fmt::format("analyze-{}-text", s), {"scheme", "analyze", s}, fmt::format("analyze-{}.txt", s));
    }
    for (const char* s : {"yuan16", "fan48"}) {
      add(fmt::format("fig3-{}", s),
          {"scheme", "misalignment", s, "--duration", "1h", "--rate", "10Hz", "--gyro-misalignment", "5 arcsec",
           "--out", (dir_ / fmt::format("fig3-{}.csv", s)).string()},
          fmt::format("fig3-{}.log", s));
    }
    add("table4", {"observability", "fan48", "cal18", "--no-covariance", "--json"}, "table4.json");
    add("table4-text", {"observability", "fan48", "cal18", "--no-covariance"}, "table4.txt");
    add("table5-fan48",
        {"observability", "fan48", "--latitude", "28.2", "--gravity", "9.79 m/s^2", "--start", "N,E,D", "--no-covariance", "--json"},
        "table5-fan48.json");
    add("table5-cal18",
        {"observability", "cal18", "--latitude", "28.2", "--gravity", "9.79 m/s^2", "--sequences", "48", "--no-covariance", "--json"},
        "table5-cal18.json");
    add("degree", {"observability", "cal18", "fan48", "--sequences", "48"}, "observability-cal18-fan48.txt");
  }

  void section_tables_2_3(std::string& r) {
    r += "## Table 2: the 48-sequence scheme\n\n";
    r += fmt::format("`{}`\n\n```\n{}```\n\n", command_line(job("table2")), out_of("table2"));
    if (ok("analyze-fan48")) {
      const json j = load_json(job("analyze-fan48").stdout_path);
      r += "## Eq. (9): each half period of fan48 sums to zero\n\n";
      r += fmt::format("`{}`\n\n", command_line(job("analyze-fan48")));
      r += fmt::format("| integral | rinskit (symbolic) |\n|---|---|\n| ∫₀^(T/2) | {} |\n| ∫_(T/2)^T | {} |\n| ∫₀^T | {} |\n\n",
                       j["delta_phi_half_period_symbolic"].dump(), j["delta_phi_second_half_period_symbolic"].dump(),
                       j["delta_phi_period_symbolic"].dump());
    }
    r += "## Table 3: eastward sawtooth velocity errors [g·T_S]\n\n";
    r += "Computed as the paper does: velocity error grows only while the IMU dwells. The 48-sequence column uses "
         "`fan48-table3`, fan48 written with each 180° row as one step and a 2·T_S dwell, as Table 3's arithmetic "
         "assumes (with the erratum of row 5,6: +2πE22). The physical `fan48` (a stop after every 90°) reaches the "
         "same final value and mean.\n\n";
    if (ok("analyze-yuan16") && ok("analyze-fan48-table3") && ok("analyze-fan48")) {
      const json y = load_json(job("analyze-yuan16").stdout_path);
      const json f = load_json(job("analyze-fan48-table3").stdout_path);
      const json p = load_json(job("analyze-fan48").stdout_path);
      r += "| row | yuan16 (16-sequence) | fan48-table3 (48-sequence, Table 3 counting) |\n|---|---|---|\n";
      const size_t n = std::max(y["sawtooth_east_symbolic"].size(), f["sawtooth_east_symbolic"].size());
      for (size_t i = 0; i < n; ++i) {
        auto cell = [&](const json& a) {
          return i < a["sawtooth_east_symbolic"].size() ? a["sawtooth_east_symbolic"][i].get<std::string>() : std::string();
        };
        r += fmt::format("| {} | {} | {} |\n", i + 1, cell(y), cell(f));
      }
      r += fmt::format("| mean | {} | {} |\n\n", y["sawtooth_east_mean_symbolic"].get<std::string>(),
                       f["sawtooth_east_mean_symbolic"].get<std::string>());
      r += fmt::format("Paper: mean (5/2 E13 + 3/2 E31)·g·T_S for 16 sequences, −E31·g·T_S for 48. "
                       "The physical fan48 (stop after every 90°): mean {}.\n\n",
                       p["sawtooth_east_mean_symbolic"].get<std::string>());
    }
    r += "## Section 2.2: the six design principles\n\n| principle | fan48 | yuan16 | cal18 |\n|---|---|---|---|\n";
    std::vector<json> an;
    for (const char* s : {"fan48", "yuan16", "cal18"})
      an.push_back(ok(fmt::format("analyze-{}", s)) ? load_json(job(fmt::format("analyze-{}", s)).stdout_path) : json());
    for (size_t k = 0; k < 6; ++k) {
      std::string row;
      std::string title;
      for (const auto& a : an) {
        if (a.is_null()) { row += " | ?"; continue; }
        const json& pr = a["principles"][k];
        title = fmt::format("{} {}", pr["id"].get<std::string>(), pr["title"].get<std::string>());
        row += pr["holds"].get<bool>() ? " | holds" : " | **fails**";
      }
      r += fmt::format("| {}{} |\n", title, row);
    }
    r += "\nThe evidence for each verdict is in `analyze-NAME.txt`. The paper: fan48 satisfies all six; the 16-sequence "
         "scheme does not rotate about all three axes (2.2.5) nor flip every axis (2.2.6); the 18-sequence path is not "
         "centrosymmetric (2.2.1) and does not reverse within half periods (2.2.3).\n\n";
  }

  void section_fig3(std::string& r) {
    r += "## Fig. 3: northward platform misalignment from 5″ gyro misalignments, one hour\n\n";
    r += "| scheme | max abs φ_N [arcsec] | mean φ_N [arcsec] | command |\n|---|---|---|---|\n";
    for (const char* s : {"yuan16", "fan48"}) {
      const fs::path csv = dir_ / fmt::format("fig3-{}.csv", s);
      double mx = 0, sum = 0;
      long n = 0;
      std::ifstream in(csv);
      std::string line;
      int col = -1;
      while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) f.push_back(c);
        if (col < 0) {
          for (size_t i = 0; i < f.size(); ++i)
            if (f[i].rfind("phi_N", 0) == 0) col = static_cast<int>(i);
          continue;
        }
        if (col < static_cast<int>(f.size())) {
          const double v = std::stod(f[col]);
          mx = std::max(mx, std::abs(v));
          sum += v;
          ++n;
        }
      }
      r += fmt::format("| {} | {:.2f} | {:+.2f} | `{}` |\n", s, mx, n ? sum / n : 0.0,
                       command_line(job(fmt::format("fig3-{}", s))));
    }
    r += "\nThe paper: both the mean and the maximum are smaller for the 48-sequence scheme. Plots: `fig3-*.png` "
         "(when gnuplot is installed).\n\n";
  }

  void section_tables_4_5(std::string& r) {
    r += "## Table 4: ranks of the stripped observability matrix\n\n";
    r += fmt::format("`{}`\n\n", command_line(job("table4")));
    if (ok("table4")) {
      const json j = load_json(job("table4").stdout_path);
      const json& f = scheme_obj(j, 0);
      const json& c = scheme_obj(j, 1);
      const std::vector<int> paper48 = {12, 17, 23, 29, 30, 30, 30};
      const std::vector<int> paper18 = {12, 18, 23, 23, 29, 30, 30};
      r += "| position | paper 18-seq | cal18 (new attitudes) | cal18 (every sequence) | paper 48-seq | fan48 |\n|---|---|---|---|---|---|\n";
      for (size_t k = 0; k < paper48.size(); ++k) {
        auto at = [&](const json& a, const char* key) {
          return k < a[key].size() ? std::to_string(a[key][k].get<int>()) : std::string("-");
        };
        r += fmt::format("| {} | {} | {} | {} | {} | {} |\n", k, paper18[k], at(c, "rank_new_attitudes"),
                         at(c, "rank_by_position"), paper48[k], at(f, "rank_by_position"));
      }
      r += "\nThe 18-sequence column counts positions at new attitudes only (cal18 returns to attitudes already "
           "visited at sequences 4-6); see docs/observability.md.\n\n";
    }
    r += "## Table 5: the singular values (the sorted spectrum, not per-parameter values)\n\n";
    const std::vector<double> p48 = {40.33, 39.16, 39.16, 39.16, 39.16, 9.89, 8.11, 7.00, 7.00, 7.00, 0.0029,
                                     0.0018, 8.05, 8.05, 7.00, 0.0036, 0.0022, 0.0018, 7.00, 0.0044, 0.0029};
    const std::vector<double> p18 = {40.37, 38.94, 38.56, 34.60, 27.60, 9.89, 8.06, 7.00, 7.00, 7.00, 0.0022,
                                     0.0009, 7.58, 7.05, 7.00, 0.0032, 0.0014, 0.0014, 7.00, 0.0035, 0.0019};
    if (ok("table5-fan48") && ok("table5-cal18")) {
      const json f = scheme_obj(load_json(job("table5-fan48").stdout_path), 0);
      const json c = scheme_obj(load_json(job("table5-cal18").stdout_path), 0);
      auto sorted = [](std::vector<double> v) { std::sort(v.rbegin(), v.rend()); return v; };
      const auto s48 = sorted(p48), s18 = sorted(p18);
      r += fmt::format("`{}`\n\n`{}`\n\n", command_line(job("table5-fan48")), command_line(job("table5-cal18")));
      r += "| k | paper 48-seq | fan48 | diff | paper 18-seq | cal18 | diff |\n|---|---|---|---|---|---|---|\n";
      double worst = 0;
      for (size_t k = 0; k < s48.size(); ++k) {
        const double a = f["singular_values"][k + 9].get<double>();
        const double b = c["singular_values"][k + 9].get<double>();
        worst = std::max(worst, std::abs(a / s48[k] - 1));
        r += fmt::format("| {} | {:.4g} | {:.4g} | {:+.1f}% | {:.4g} | {:.4g} | {:+.1f}% |\n", k + 10, s48[k], a,
                         100 * (a / s48[k] - 1), s18[k], b, 100 * (b / s18[k] - 1));
      }
      r += fmt::format("\nfan48's largest difference: {:.1f}%. Conditions (NOTES.md): after all 49 dwells, latitude "
                       "28.2° N, g = 9.79 m/s², IMU starting with x North; cal18 run on to 48 sequences. Why cal18 "
                       "differs: docs/observability.md.\n\n", 100 * worst);
    }
    r += "## A real per-parameter degree of observability (covariance analysis)\n\n";
    // Only the covariance table: the SOM part of that report is shown above.
    std::string deg = out_of("degree");
    const size_t at = deg.find("Degree of observability");
    if (at != std::string::npos) deg = deg.substr(at);
    r += fmt::format("`{}`\n\n```\n{}```\n\n", command_line(job("degree")), deg);
  }

  void write_report() {
    std::string r = "# rinskit reproduction of Fan et al. 2021\n\n";
    r += "Made by `rinskit paper`. Every figure below comes from the command printed beside it; its full "
         "output is in this folder.\n\n";
    r += "| job | command | exit | time [s] |\n|---|---|---|---|\n";
    for (const auto& j : jobs_)
      r += fmt::format("| {} | `{}` | {} | {:.1f} |\n", j.name, command_line(j), j.exit_code, j.seconds);
    r += "\n";
    section_tables_2_3(r);
    section_fig3(r);
    section_tables_4_5(r);
    io::write_file_atomically((dir_ / "report.md").string(), r);
  }

  PaperArgs a_;
  fs::path dir_;
  std::vector<Job> jobs_;
};

}  // namespace

void register_paper(CLI::App& app) {
  static PaperArgs args;
  CLI::App* sub = app.add_subcommand(
      "paper", "The main job: reproduce Fan et al. 2021 on built-in defaults and write OUT/report.md");
  sub->add_option("--out", args.out, "output folder")->capture_default_str();
  sub->add_option("--jobs", args.jobs, "commands run at once (default: the number of cores)");
  sub->add_flag("--quick", args.quick, "shorten the navigation runs (6 h instead of 3 d) for a fast check");
  on_run(sub, [] { Paper(args).run(); });
}

}  // namespace rinskit::cli
