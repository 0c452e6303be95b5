// rinskit scheme list|show|dump|analyze|misalignment
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "rinskit/analysis/modulation.hpp"
#include "rinskit/analysis/modulation_symbolic.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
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


// ---- shared by analyze and misalignment -------------------------------------------------

/// A quantity given on the command line; errors name the option.
double cli_quantity(const std::string& option, const std::string& text, io::Dimension dim) {
  try {
    return io::parse_quantity(text, dim);
  } catch (const io::QuantityError& e) {
    throw io::InputError("command line", 0, option, e.what());
  }
}

/// Timing overrides from --dwell, --turn-rate, --turn-acceleration (empty = keep the file's).
struct TimingArgs {
  std::string dwell, rate, acceleration;
  void add(CLI::App* sub) {
    sub->add_option("--dwell", dwell, "override every step's dwell, e.g. \"10 s\"");
    sub->add_option("--turn-rate", rate, "override every step's rotation rate, e.g. \"10 deg/s\"");
    sub->add_option("--turn-acceleration", acceleration, "override every step's angular acceleration, e.g. \"10 deg/s^2\"");
  }
  rotation::Scheme apply(rotation::Scheme s) const {
    rotation::TimingOverride t;
    if (!dwell.empty()) t.dwell = cli_quantity("--dwell", dwell, io::Dimension::kTime);
    if (!rate.empty()) t.rate = cli_quantity("--turn-rate", rate, io::Dimension::kAngularRate);
    if (!acceleration.empty())
      t.acceleration = cli_quantity("--turn-acceleration", acceleration, io::Dimension::kAngularAcceleration);
    if (!t.dwell && !t.rate && !t.acceleration) return s;
    s = rotation::with_timing(std::move(s), t);
    try {
      rotation::validate(s);
    } catch (const rotation::SchemeError& e) {
      const std::string opt = e.field() == "dwell" ? "--dwell" : e.field() == "rate" ? "--turn-rate" : "--turn-acceleration";
      throw io::InputError("command line", 0, opt, e.what());
    }
    return s;
  }
};

/// Write text to path through a temporary file in the same directory, then rename.
void write_atomically(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  const std::filesystem::path tmp = p.parent_path() / fmt::format(".{}.tmp{}", p.filename().string(), ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw io::InputError(path, 0, "", "cannot open a temporary file beside it for writing");
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw io::InputError(path, 0, "", "write error");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, p, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw io::InputError(path, 0, "", "cannot rename the temporary file into place");
  }
}

std::string axis_name(const Vec3& v, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(v(j)) - 1.0) < 1e-9) return fmt::format("{}{}", v(j) > 0 ? '+' : '-', names[j]);
  return fmt::format("({:.4f},{:.4f},{:.4f})", v(0), v(1), v(2));
}

std::string symbolic3(const Mat3x9& M) {
  return fmt::format("[{}; {}; {}]", analysis::symbolic_combination(M.row(0).transpose()),
                     analysis::symbolic_combination(M.row(1).transpose()),
                     analysis::symbolic_combination(M.row(2).transpose()));
}

// ---- analyze ------------------------------------------------------------------------------

struct AnalyzeArgs {
  std::string scheme;
  bool json = false;
  std::string ts;
  bool finite_rate = false;
  TimingArgs timing;
};

void print_report(const analysis::ModulationReport& r, const rotation::Scheme& s, bool ts_given) {
  fmt::print("scheme {}: {}\nsource: {}\n", s.name, s.description, s.source);
  fmt::print("period T = {:.6g} s, {} sequences{}\n", r.period, r.sequences.size(),
             r.closes ? "" : " (the IMU does not return to its start: the analysis covers the first period)");
  fmt::print("Earth rate ignored, n = b (level, heading North). Δφ = ∫ C_n_p·E·ω_np^p dt with the paper's sign\n"
             "(eq. 5; rinskit's φ is its negative). E = ΔS_g + ΔM_g, elements E11..E33.\n\n");
  fmt::print("Δφ of each rotation (closed form, exact for any rate profile)\n");
  fmt::print("{:>4}  {:>5} {:>5} {:>7}  {:<26} {:<26} {:<26}\n", "seq", "IMU", "nav", "deg", "Δφ_E", "Δφ_N", "Δφ_U");
  for (const auto& q : r.sequences) {
    fmt::print("{:>4}  {:>5} {:>5} {:>+7.1f}  {:<26} {:<26} {:<26}\n", q.index, axis_name(q.axis_p, "xyz"),
               axis_name(q.axis_n, "ENU"), q.angle / units::deg,
               analysis::symbolic_combination(q.delta_phi.row(0).transpose()),
               analysis::symbolic_combination(q.delta_phi.row(1).transpose()),
               analysis::symbolic_combination(q.delta_phi.row(2).transpose()));
  }
  fmt::print("\nΔφ over [0, T/2]: {}\nΔφ over [T/2, T]: {}\nΔφ over T (eq. 9): {}\n\n", symbolic3(r.delta_phi_half_period),
             symbolic3(r.delta_phi_second_half_period), symbolic3(r.delta_phi_period));
  // Rounding residue (below 1e-12·T) is shown as 0; the JSON keeps the raw values.
  auto mat = [&](const Mat3& M) {
    auto c = [&](double x) { return std::abs(x) < 1e-12 * r.period ? 0.0 : x; };
    std::string o;
    for (int i = 0; i < 3; ++i) o += fmt::format("    [{:>12.6g} {:>12.6g} {:>12.6g}]\n", c(M(i, 0)), c(M(i, 1)), c(M(i, 2)));
    return o;
  };
  fmt::print("drift integral ∫_0^T C_n_p dt [s] (principle 2.2.1)\n{}  of which dwells:\n{}  of which rotations:\n{}\n",
             mat(r.drift_integral), mat(r.drift_integral_dwell), mat(r.drift_integral_rotation));
  fmt::print("sawtooth velocity errors after each dwell [g·T_S], T_S = {:.6g} s ({}), {}\n", r.ts,
             ts_given ? "given" : "the shortest dwell",
             r.finite_rate ? "including what accumulates during the rotations"
                           : "rotations instantaneous (as Table 3)");
  fmt::print("{:>4}  {:>6}  {:<44} {:<44}\n", "seq", "dwell", "δv_E", "δv_N");
  for (size_t k = 0; k < r.sawtooth_east.size(); ++k) {
    const auto& q = r.sequences[k];
    fmt::print("{:>4}  {:>6.3g}  {:<44} {:<44}\n", q.index, (q.t_end - q.t_dwell) / r.ts,
               analysis::symbolic_combination(r.sawtooth_east[k]), analysis::symbolic_combination(r.sawtooth_north[k]));
  }
  fmt::print("mean over {:.6g} sequences: δv_E {}, δv_N {}\n\n", r.sawtooth_sequences,
             analysis::symbolic_combination(r.sawtooth_east_mean), analysis::symbolic_combination(r.sawtooth_north_mean));
  fmt::print("design principles (section 2.2)\n");
  for (const auto& p : r.principles)
    fmt::print("  {} {:<52} {}\n        {}\n", p.id, p.title, p.holds ? "holds" : "FAILS", p.evidence);
}

void analyze(const AnalyzeArgs& a) {
  const rotation::Scheme s = a.timing.apply(io::load_scheme(a.scheme));
  analysis::ModulationOptions o;
  if (!a.ts.empty()) {
    o.ts = cli_quantity("--ts", a.ts, io::Dimension::kTime);
    if (!(*o.ts > 0.0)) throw io::InputError("command line", 0, "--ts", "expected a positive time such as \"10 s\"");
  }
  o.finite_rate = a.finite_rate;
  const analysis::ModulationReport r = analysis::analyze_modulation(s, o);
  if (a.json) {
    fmt::print("{}\n", pipeline::modulation_json(r, s).dump(2));
  } else {
    print_report(r, s, o.ts.has_value());
  }
}

// ---- misalignment -------------------------------------------------------------------------

struct MisalignmentArgs {
  std::string scheme;
  std::string duration = "1 h";
  std::string rate = "10 Hz";
  std::string misalignment, scale_factor, bias;
  std::vector<std::string> elements;
  bool physical_sign = false;
  bool no_plot = false;
  std::string out;
  TimingArgs timing;
};

/// An element of E from "5 arcsec" (a small angle) or "10 ppm" (a ratio).
double e_value(const std::string& option, const std::string& text) {
  try {
    return io::parse_quantity(text, io::Dimension::kAngle);
  } catch (const io::QuantityError&) {
  }
  try {
    return io::parse_quantity(text, io::Dimension::kRatio);
  } catch (const io::QuantityError& e) {
    throw io::InputError("command line", 0, option,
                         fmt::format("expected a small angle (arcsec, ...) or a ratio (ppm, ...): {}", e.what()));
  }
}

void try_plot(const std::string& csv, const std::string& scheme) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return;
  const std::filesystem::path p(csv);
  std::filesystem::path png = p;
  png.replace_extension(".png");
  const std::filesystem::path tmp_png = p.parent_path() / fmt::format(".{}.tmp{}", png.filename().string(), ::getpid());
  const std::filesystem::path script = p.parent_path() / fmt::format(".{}.gp{}", p.filename().string(), ::getpid());
  auto quote = [](const std::string& x) {
    std::string o = "'";
    for (char c : x) o += c == '\'' ? std::string("''") : std::string(1, c);
    return o + "'";
  };
  {
    std::ofstream g(script);
    g << "set terminal pngcairo size 1000,600 noenhanced\n"
      << "set output " << quote(tmp_png.string()) << "\n"
      << "set datafile separator ','\nset key autotitle columnhead\n"
      << "set title " << quote("platform misalignment, scheme " + scheme) << "\n"
      << "set xlabel 'time [s]'\nset ylabel 'phi [arcsec]'\nset grid\n"
      << "set offsets 0, 0, graph 0.05, graph 0.05\n"
      << "plot " << quote(csv) << " using 1:2 with lines, '' using 1:3 with lines, '' using 1:4 with lines\n";
  }
  const int rc = std::system(fmt::format("gnuplot {} >/dev/null 2>&1", quote(script.string())).c_str());
  std::error_code ec;
  std::filesystem::remove(script, ec);
  if (rc == 0 && std::filesystem::exists(tmp_png)) {
    std::filesystem::rename(tmp_png, png, ec);
    if (!ec) fmt::print(stderr, "wrote {}\n", png.string());
  }
  std::filesystem::remove(tmp_png, ec);
}

void misalignment(const MisalignmentArgs& a) {
  const rotation::Scheme s = a.timing.apply(io::load_scheme(a.scheme));
  analysis::MisalignmentOptions o;
  o.duration = cli_quantity("--duration", a.duration, io::Dimension::kTime);
  if (!(o.duration >= 0.0)) throw io::InputError("command line", 0, "--duration", "expected a non-negative time");
  const double hz = cli_quantity("--rate", a.rate, io::Dimension::kFrequency);
  if (!(hz > 0.0)) throw io::InputError("command line", 0, "--rate", "expected a positive output rate such as \"10 Hz\"");
  o.interval = 1.0 / hz;
  if (o.duration / o.interval > 5e7)
    throw io::InputError("command line", 0, "--rate", "more than 50 million rows: lower --rate or --duration");
  if (!a.misalignment.empty()) {
    const double m = e_value("--gyro-misalignment", a.misalignment);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (i != j) o.E(i, j) = m;
  }
  if (!a.scale_factor.empty()) {
    const double k = e_value("--gyro-scale-factor", a.scale_factor);
    for (int i = 0; i < 3; ++i) o.E(i, i) = k;
  }
  if (!a.bias.empty()) o.bias_p.setConstant(cli_quantity("--gyro-bias", a.bias, io::Dimension::kAngularRate));
  for (const std::string& item : a.elements) {
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    if (eq == std::string::npos || name.size() != 3 || (name[0] != 'E' && name[0] != 'e') || name[1] < '1' ||
        name[1] > '3' || name[2] < '1' || name[2] > '3')
      throw io::InputError("command line", 0, "--E",
                           fmt::format("expected Eij=VALUE with i, j in 1..3, e.g. \"E12=5 arcsec\"; got '{}'", item));
    o.E(name[1] - '1', name[2] - '1') = e_value("--E", item.substr(eq + 1));
  }
  const rotation::TurntableMotion motion(s);
  const auto series = analysis::misalignment_series(motion, o);
  const double sign = a.physical_sign ? -1.0 : 1.0;
  std::string text;
  text.reserve(series.size() * 48);
  text += "t_s,phi_E_arcsec,phi_N_arcsec,phi_U_arcsec\n";
  for (const auto& x : series) {
    const Vec3 v = sign * x.phi_n / units::arcsec;
    text += fmt::format("{:.6f},{:.9g},{:.9g},{:.9g}\n", x.t, v(0), v(1), v(2));
  }
  write_atomically(a.out, text);
  double max_n = 0.0, mean_n = 0.0;
  for (const auto& x : series) {
    max_n = std::max(max_n, std::abs(x.phi_n(1)));
    mean_n += x.phi_n(1);
  }
  if (!series.empty()) mean_n /= static_cast<double>(series.size());
  fmt::print(stderr, "wrote {} ({} rows); phi_N: max |.| {:.4g} arcsec, mean {:+.4g} arcsec\n", a.out, series.size(),
             max_n / units::arcsec, sign * mean_n / units::arcsec);
  if (!a.no_plot) try_plot(a.out, s.name);
}

}  // namespace

void register_scheme(CLI::App& app) {
  CLI::App* scheme = app.add_subcommand("scheme", "Rotation schemes: list, show, dump, analyze, misalignment, search");
  scheme->require_subcommand(1);
  register_scheme_search(scheme);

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

  static AnalyzeArgs an;
  CLI::App* az = scheme->add_subcommand(
      "analyze", "Modulation analysis (paper sections 2-3.1): per-rotation Δφ, half-period and period sums, "
                 "drift integral, sawtooth velocity errors, design-principle checks");
  az->alias("analyse");
  az->add_option("scheme", an.scheme, "built-in name or scheme file")->required();
  az->add_flag("--json", an.json, "print the report as JSON (keys in docs/modulation.md)");
  az->add_option("--ts", an.ts, "T_S, the unit dwell of the sawtooth table, e.g. \"10 s\" (default: the shortest dwell)");
  az->add_flag("--finite-rate", an.finite_rate,
               "sawtooth: add what accumulates while the IMU rotates (default: rotations instantaneous, as Table 3)");
  an.timing.add(az);
  on_run(az, [] { analyze(an); });

  static MisalignmentArgs mi;
  CLI::App* mis = scheme->add_subcommand(
      "misalignment", "Platform misalignment φ(t) caused by gyro errors over a run (Fig. 3), as CSV");
  mis->add_option("scheme", mi.scheme, "built-in name or scheme file")->required();
  mis->add_option("--duration", mi.duration, "length of the run, e.g. \"1 h\"")->capture_default_str();
  mis->add_option("--rate", mi.rate, "output rate, e.g. \"10 Hz\"")->capture_default_str();
  mis->add_option("--gyro-misalignment", mi.misalignment,
                  "set all six off-diagonal elements of E, e.g. \"5 arcsec\"");
  mis->add_option("--gyro-scale-factor", mi.scale_factor, "set the three diagonal elements of E, e.g. \"1 ppm\"");
  mis->add_option("--gyro-bias", mi.bias, "gyro bias ε on each IMU axis, e.g. \"0.01 deg/h\"");
  mis->add_option("--E", mi.elements, "set single elements, e.g. --E \"E12=5 arcsec\" --E \"E33=2 ppm\" (applied last)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  mis->add_flag("--physical-sign", mi.physical_sign,
                "write rinskit's φ (φ̇ = −C_n_p·δω) instead of the paper's sign (eq. 5)");
  mis->add_flag("--no-plot", mi.no_plot, "do not draw FILE.png with gnuplot (drawn only if gnuplot is installed)");
  mis->add_option("--out", mi.out, "CSV file to write (t_s, phi_E_arcsec, phi_N_arcsec, phi_U_arcsec)")->required();
  mi.timing.add(mis);
  on_run(mis, [] { misalignment(mi); });
}

}  // namespace rinskit::cli
