// rinskit paper: the main job. Reproduces Fan et al. 2021 on built-in defaults by running the
// same commands a user would (see job_runner.hpp), then writes report.md beside their outputs.
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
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
  std::string real_data = "data/recordings/lasergyro.imu";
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
    plan_navigation();
    // The default path is relative to the repository: try the working folder, then the
    // folder above the build folder this binary lives in.
    if (!fs::exists(a_.real_data) && fs::path(a_.real_data).is_relative()) {
      std::error_code ec;
      const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
      const fs::path alt = exe.parent_path().parent_path() / a_.real_data;
      if (!ec && fs::exists(alt)) a_.real_data = alt.lexically_normal().string();
    }
    if (fs::exists(a_.real_data)) {
      add("align-real", {"align", a_.real_data, "--json"}, "align-real.json");
      add("align-real-later", {"align", a_.real_data, "--start", "1 min", "--json"}, "align-real-later.json");
    }
  }

  // The navigation studies of section 4.1.1 (Fig. 4) and what the issue asks beyond it.
  std::string nav_duration() const { return a_.quick ? "6h" : "3d"; }
  std::vector<std::string> nav_args(const std::string& scheme, const std::string& summary) const {
    return {"run", "--scheme", scheme, "--errors", "fan2021-table6", "--duration", nav_duration(), "--latitude", "34",
            "--init", "truth", "--summary", (dir_ / summary).string()};
  }
  void plan_navigation() {
    for (const char* s : kFig4Schemes) {
      auto args = nav_args(s, fmt::format("fig4-{}.json", s));
      args.insert(args.end(), {"--noise", "off", "--out", (dir_ / fmt::format("fig4-{}", s)).string(), "--output-rate", "0.01 Hz"});
      add(fmt::format("fig4-{}", s), args, fmt::format("fig4-{}.txt", s));
    }
    for (const char* s : {"yuan16", "fan48"})
      for (int d : kDwells) {
        auto args = nav_args(s, fmt::format("dwell-{}-{}.json", s, d));
        args.insert(args.end(), {"--noise", "off", "--dwell", fmt::format("{} s", d)});
        add(fmt::format("dwell-{}-{}", s, d), args, fmt::format("dwell-{}-{}.txt", s, d));
      }
    for (const char* s : kFig4Schemes)
      for (const char* term : kTerms) {
        auto args = nav_args(s, fmt::format("term-{}-{}.json", s, term));
        args.insert(args.end(), {"--noise", "off", "--error-terms", term});
        add(fmt::format("term-{}-{}", s, term), args, fmt::format("term-{}-{}.txt", s, term));
      }
    for (const char* s : {"yuan16", "fan48"})
      for (int seed = 1; seed <= seeds(); ++seed) {
        auto args = nav_args(s, fmt::format("mc-{}-{}.json", s, seed));
        args.insert(args.end(), {"--noise", "on", "--seed", std::to_string(seed)});
        add(fmt::format("mc-{}-{}", s, seed), args, fmt::format("mc-{}-{}.txt", s, seed));
      }
  }
  int seeds() const { return a_.quick ? 4 : 20; }
  static constexpr const char* kFig4Schemes[] = {"none", "yuan16", "fan48"};
  static constexpr int kDwells[] = {10, 30, 60, 90, 300};
  static constexpr const char* kTerms[] = {"gyro.bias", "gyro.scale_factor", "gyro.misalignment", "accel.bias"};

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

  json summary(const std::string& name) const {
    return ok(name) ? load_json(job(name).stdout_path.substr(0, job(name).stdout_path.size() - 4) + ".json") : json();
  }
  static std::string cell(const json& j, double (*f)(const json&), const char* fmtspec = "{:.3f}") {
    return j.is_null() ? "failed" : fmt::format(fmt::runtime(fmtspec), f(j));
  }
  static double vE(const json& j) { return j["max_abs_velocity_error_mps"]["E"].get<double>(); }
  static double vN(const json& j) { return j["max_abs_velocity_error_mps"]["N"].get<double>(); }
  static double pos(const json& j) { return j["max_horizontal_position_error_nmi"].get<double>(); }

  void section_navigation(std::string& r) {
    const std::string dur = a_.quick ? "6 hours (--quick)" : "3 days";
    r += fmt::format("## Fig. 4: navigation over {} with Table 6's errors, no noise, from the true attitude\n\n", dur);
    r += "Latitude 34° N, 100 Hz, 10°/s and 10°/s² with 10 s dwells, error model `fan2021-table6` (5″ on all six "
         "off-diagonal terms of both matrices). Maxima over the run, compared with the truth every second.\n\n";
    r += "| scheme | max abs δv_E [m/s] | max abs δv_N [m/s] | max position error [nmi] | paper δv_E | paper δv_N | paper position |\n|---|---|---|---|---|---|---|\n";
    const std::map<std::string, std::array<std::string, 3>> paper = {
        {"none", {"-", "-", "-"}}, {"yuan16", {"0.82", "0.81", "0.69"}}, {"fan48", {"0.53", "0.76", "0.36"}}};
    for (const char* s : kFig4Schemes) {
      const json j = summary(fmt::format("fig4-{}", s));
      const auto& p = paper.at(s);
      r += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", s, cell(j, vE), cell(j, vN), cell(j, pos), p[0], p[1], p[2]);
    }
    r += fmt::format("\nCommand (one per scheme): `{}`. Series: `fig4-NAME/nav.csv`; plot: `fig4.png`.\n\n",
                     command_line(job("fig4-fan48")));
    plot_fig4();
    r += "## The paper's claim depends on the timing: dwell sweep\n\n";
    r += "The same runs with every dwell set to 10, 30, 60, 90 and 300 s (`--dwell`). Longer dwells stretch the "
         "48-sequence period towards the Schuler period (84.4 min), where the modulated errors excite Schuler "
         "oscillations. See docs/modulation-study.md.\n\n";
    r += "| dwell [s] | yuan16 period [min] | fan48 period [min] | yuan16 max position [nmi] | fan48 max position [nmi] | better |\n|---|---|---|---|---|---|\n";
    for (int d : kDwells) {
      const json y = summary(fmt::format("dwell-yuan16-{}", d));
      const json f = summary(fmt::format("dwell-fan48-{}", d));
      const double py = 16 * (19.0 + d) / 60.0, pf = 48 * (10.0 + d) / 60.0;
      std::string better = "?";
      if (!y.is_null() && !f.is_null()) better = pos(f) < pos(y) ? "fan48" : "yuan16";
      r += fmt::format("| {} | {:.1f} | {:.1f} | {} | {} | {} |\n", d, py, pf, cell(y, pos), cell(f, pos), better);
    }
    r += "\n## One error source at a time\n\nMax position error [nmi] with only one term of `fan2021-table6` "
         "acting (`--error-terms`):\n\n| error | none | yuan16 | fan48 |\n|---|---|---|---|\n";
    for (const char* t : kTerms) {
      r += fmt::format("| {} |", t);
      for (const char* s : kFig4Schemes) r += " " + cell(summary(fmt::format("term-{}-{}", s, t)), pos, "{:.4f}") + " |";
      r += "\n";
    }
    r += fmt::format("\n## With Table 6's noise: {} seeds per scheme\n\n", seeds());
    r += "Angle random walk 0.002°/√h makes random errors as large as the differences between schemes, so one "
         "noisy run proves nothing. Mean ± standard deviation (min … max) over the seeds:\n\n"
         "| scheme | max abs δv_E [m/s] | max abs δv_N [m/s] | max position error [nmi] |\n|---|---|---|---|\n";
    for (const char* s : {"yuan16", "fan48"}) {
      std::vector<json> runs;
      for (int seed = 1; seed <= seeds(); ++seed) {
        json j = summary(fmt::format("mc-{}-{}", s, seed));
        if (!j.is_null()) runs.push_back(j);
      }
      auto stat = [&](double (*f)(const json&)) {
        if (runs.empty()) return std::string("failed");
        double m = 0, m2 = 0, lo = 1e300, hi = -1e300;
        for (const auto& j : runs) {
          const double v = f(j);
          m += v;
          m2 += v * v;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        const double n = static_cast<double>(runs.size());
        m /= n;
        const double sd = n > 1 ? std::sqrt(std::max(0.0, (m2 - n * m * m) / (n - 1))) : 0.0;
        return fmt::format("{:.3f} ± {:.3f} ({:.3f} … {:.3f})", m, sd, lo, hi);
      };
      r += fmt::format("| {} ({} runs) | {} | {} | {} |\n", s, runs.size(), stat(vE), stat(vN), stat(pos));
    }
    r += fmt::format("\nCommand: `{}` for seeds 1…{}.\n\n", command_line(job("mc-fan48-1")), seeds());
  }

  void section_real_data(std::string& r) const {
    r += "## Real data: alignment of a ring-laser-gyro recording\n\n";
    bool have = false;
    for (const auto& j : jobs_) have = have || j.name == "align-real";
    if (!have) {
      r += fmt::format("`{}` was not found, so this section was skipped (`--real-data FILE`).\n\n", a_.real_data);
      return;
    }
    r += "A 31-minute, 100 Hz recording of a standing vehicle (PSINS `.imu` format), aligned over 5 minutes: "
         "coarse double-vector alignment, then a zero-velocity Kalman filter. The second row starts the window one "
         "minute later. The heading agrees within its 1σ; pitch and roll need not: in the first ten minutes "
         "the vehicle's tilt really moves by 0.1-0.2° (people, engine, wind), and windows from 10 minutes on agree "
         "within 1σ (docs/alignment.md).\n\n| window | pitch [deg] | roll [deg] | heading [deg] | command |\n|---|---|---|---|---|\n";
    for (const char* name : {"align-real", "align-real-later"}) {
      if (!ok(name)) {
        r += fmt::format("| {} | failed | | | `{}` |\n", name, command_line(job(name)));
        continue;
      }
      const json j = load_json(job(name).stdout_path);
      r += fmt::format("| {} s to {} s | {:.4f} ± {:.4f} | {:.4f} ± {:.4f} | {:.3f} ± {:.3f} | `{}` |\n",
                       j["window_end_s"].get<double>() - j["fine_duration_s"].get<double>(), j["window_end_s"].get<double>(),
                       j["pitch_deg"].get<double>(), j["sigma_pitch_deg"].get<double>(), j["roll_deg"].get<double>(),
                       j["sigma_roll_deg"].get<double>(), j["heading_deg"].get<double>(), j["sigma_heading_deg"].get<double>(),
                       command_line(job(name)));
    }
    r += "\n";
  }

  // Fig. 4 as a picture, if gnuplot is installed (it is optional).
  void plot_fig4() const {
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return;
    const std::string script = (dir_ / "fig4.gp").string();
    std::string gp = fmt::format(
        "set terminal pngcairo size 1100,800 noenhanced\nset output '{}'\nset datafile separator ','\n"
        "set multiplot layout 3,1 title 'Fig. 4: Table 6 errors, no noise, 34 N'\nset grid\nset xlabel 't [h]'\n",
        (dir_ / "fig4.png").string());
    auto series = [&](int col, const char* what) {
      std::string cmd = fmt::format("set ylabel '{}'\nplot ", what);
      bool first = true;
      for (const char* s : {"yuan16", "fan48"}) {
        cmd += fmt::format("{}'{}' every ::1 using ($1/3600):{} with lines title '{}'", first ? "" : ", ",
                           (dir_ / fmt::format("fig4-{}", s) / "nav.csv").string(), col, s);
        first = false;
      }
      return cmd + "\n";
    };
    gp += series(14, "dv_E [m/s]") + series(15, "dv_N [m/s]");
    gp += "set ylabel 'position error [nmi]'\nplot ";
    bool first = true;
    for (const char* s : {"yuan16", "fan48"}) {
      gp += fmt::format("{}'{}' every ::1 using ($1/3600):(sqrt($11**2+$12**2)/1852) with lines title '{}'",
                        first ? "" : ", ", (dir_ / fmt::format("fig4-{}", s) / "nav.csv").string(), s);
      first = false;
    }
    gp += "\nunset multiplot\n";
    io::write_file_atomically(script, gp);
    if (std::system(fmt::format("gnuplot '{}' 2>/dev/null", script).c_str()) != 0)
      fmt::print(stderr, "rinskit paper: gnuplot could not draw fig4.png\n");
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
    section_navigation(r);
    section_real_data(r);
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
  sub->add_option("--real-data", args.real_data, "a real IMU recording to align (skipped if absent)")
      ->capture_default_str();
  sub->add_flag("--quick", args.quick, "shorten the navigation runs (6 h instead of 3 d) for a fast check");
  on_run(sub, [] { Paper(args).run(); });
}

}  // namespace rinskit::cli
