// rinskit observability NAME|FILE...: SOM ranks and spectrum (Fan 2021 Tables 4-5) and a
// covariance-based degree of observability, for one scheme or several side by side.
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rinskit/analysis/observability.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/observability_request.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/voyage_observability.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::cli {
namespace {

using filter::kNumStates;
using filter::kStateNames;

const char* const kWhere = "command line";

struct Args {
  std::vector<std::string> schemes;
  std::string measure = "both";
  std::string latitude = "28.2";
  std::string height = "0 m";
  std::string gravity;
  std::string start;
  std::string sequences;
  std::string rank_tol = "1e-12";
  std::string rotations;  // SOM rotation sampling step, empty = dwells only
  bool no_covariance = false;
  std::string update_interval = "1 s";
  std::string sigma_velocity = "0.01 m/s";
  std::string sigma_position = "0.1 m";
  std::string arw = "0.002 deg/sqrt(h)";
  std::string vrw = "5 ug/sqrt(Hz)";  // imu::kDefaultVelocityRandomWalk
  std::string cov_rotation_step = "0.2 s";
  std::string settle_band = "0.1";
  std::vector<std::string> sigma0;
  bool json = false;
  std::string output;
  // On a moving base (pipeline/voyage_observability.hpp).
  std::string trajectory, duration = "8 h", rate = "20 Hz", gnss_rate = "1 Hz", gnss_position_noise = "1 m",
                          gnss_velocity_noise = "0.05 m/s";
  bool heading_isolation = false;
  CLI::App* sub = nullptr;
};

double quantity(const std::string& text, io::Dimension dim, const std::string& option) {
  try {
    return io::parse_quantity(text, dim);
  } catch (const io::QuantityError& e) {
    throw io::InputError(kWhere, 0, option, e.what());
  }
}

using StateUnit = pipeline::ObservabilityStateUnit;
StateUnit state_unit(int i, double lat) { return pipeline::observability_state_unit(i, lat); }

// A plain number (the whole text), or an InputError naming the option.
double number(const std::string& text, const std::string& option, const char* expected) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw io::InputError(kWhere, 0, option, fmt::format("expected {}, got '{}'", expected, text));
  return v;
}

// The latitude in degrees: a bare number is degrees (kept as typed), a unit may be given.
double latitude_deg(const std::string& s) {
  size_t used = 0;
  try {
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  return quantity(s, io::Dimension::kAngle, "--latitude") / units::deg;
}

using Config = pipeline::ObservabilitySettings;
using Report = pipeline::ObservabilityReport;

// The command line's spelling of each key of the request, for its messages.
std::string flag_of(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"site.latitude_deg", "--latitude"}, {"site.height_m", "--height"}, {"site.gravity_m_s2", "--gravity"},
      {"site.start", "--start"}, {"sequences", "--sequences"}, {"measure", "--measure"},
      {"rank_tolerance", "--rank-tol"}, {"som_rotation_step_s", "--rotations"}, {"covariance", "--no-covariance"},
      {"update_interval_s", "--update-interval"}, {"velocity_noise_mps", "--velocity-noise"},
      {"position_noise_m", "--position-noise"}, {"gyro_arw_rad_sqrt_s", "--arw"}, {"accel_vrw_m_s_sqrt_s", "--vrw"},
      {"cov_rotation_step_s", "--cov-rotation-step"}, {"settle_band", "--settle-band"}, {"sigma0_si", "--sigma0"},
      {"trajectory", "--trajectory"}, {"heading_isolation", "--heading-isolation"}, {"duration_s", "--duration"},
      {"rate_hz", "--rate"}, {"gnss_rate_hz", "--gnss-rate"}, {"gnss_position_noise_m", "--gnss-position-noise"},
      {"gnss_velocity_noise_mps", "--gnss-velocity-noise"}};
  if (key.rfind("sigma0_si.", 0) == 0) return "--sigma0 " + key.substr(10);
  const auto it = names.find(key);
  return it == names.end() ? key : it->second;
}

// The request's JSON form (pipeline/observability_request.hpp) from the flags that were given;
// what is not given takes the request's default.
pipeline::Json request_of(const Args& a, const std::string& scheme) {
  using io::Dimension;
  const auto given = [&a](const char* flag) { return a.sub->count(flag) > 0; };
  pipeline::Json j = {{"scheme", scheme}};
  pipeline::Json site = pipeline::Json::object();
  if (given("--latitude")) site["latitude_deg"] = latitude_deg(a.latitude);
  if (given("--height")) site["height_m"] = quantity(a.height, Dimension::kLength, "--height");
  if (!a.gravity.empty()) site["gravity_m_s2"] = quantity(a.gravity, Dimension::kAcceleration, "--gravity");
  if (!a.start.empty()) site["start"] = a.start;
  if (!site.empty()) j["site"] = site;
  if (!a.sequences.empty()) {
    const double n = number(a.sequences, "--sequences", "a positive whole number of sequences");
    if (!(n >= 1.0 && n == std::floor(n)))
      throw io::InputError(kWhere, 0, "--sequences",
                           fmt::format("expected a positive whole number of sequences, got '{}'", a.sequences));
    j["sequences"] = n;
  }
  if (given("--measure")) j["measure"] = a.measure;
  if (given("--rank-tol")) j["rank_tolerance"] = number(a.rank_tol, "--rank-tol", "a ratio in (0, 1)");
  if (!a.rotations.empty()) {
    const double step = quantity(a.rotations, Dimension::kTime, "--rotations");
    if (!(step > 0.0)) throw io::InputError(kWhere, 0, "--rotations", "expected a positive time step");
    j["som_rotation_step_s"] = step;
  }
  if (a.no_covariance) j["covariance"] = false;
  if (given("--update-interval"))
    j["update_interval_s"] = quantity(a.update_interval, Dimension::kTime, "--update-interval");
  if (given("--velocity-noise"))
    j["velocity_noise_mps"] = quantity(a.sigma_velocity, Dimension::kVelocity, "--velocity-noise");
  if (given("--position-noise"))
    j["position_noise_m"] = quantity(a.sigma_position, Dimension::kLength, "--position-noise");
  if (given("--arw")) j["gyro_arw_rad_sqrt_s"] = quantity(a.arw, Dimension::kAngleRandomWalk, "--arw");
  if (given("--vrw")) j["accel_vrw_m_s_sqrt_s"] = quantity(a.vrw, Dimension::kVelocityRandomWalk, "--vrw");
  if (given("--cov-rotation-step"))
    j["cov_rotation_step_s"] = quantity(a.cov_rotation_step, Dimension::kTime, "--cov-rotation-step");
  if (given("--settle-band")) j["settle_band"] = number(a.settle_band, "--settle-band", "a positive ratio");
  if (!a.sigma0.empty()) {
    pipeline::Json s0 = pipeline::Json::object();
    for (const std::string& item : a.sigma0) {
      const size_t eq = item.find('=');
      const int i = eq == std::string::npos ? -1 : filter::state_index(item.substr(0, eq));
      if (i < 0)
        throw io::InputError(kWhere, 0, "--sigma0",
                             fmt::format("expected STATE=VALUE with a state name such as eps_x or dSgx, got '{}'", item));
      // The value in SI of its dimension (position errors as lengths); the request converts them.
      s0[item.substr(0, eq)] = quantity(item.substr(eq + 1), state_unit(i, 0.0).dim, "--sigma0 " + item.substr(0, eq));
    }
    j["sigma0_si"] = s0;
  }
  // On a moving base.
  if (!a.trajectory.empty()) j["trajectory"] = a.trajectory;
  if (a.heading_isolation) j["heading_isolation"] = true;
  if (given("--duration")) j["duration_s"] = quantity(a.duration, Dimension::kTime, "--duration");
  if (given("--rate")) j["rate_hz"] = quantity(a.rate, Dimension::kFrequency, "--rate");
  if (given("--gnss-rate")) j["gnss_rate_hz"] = quantity(a.gnss_rate, Dimension::kFrequency, "--gnss-rate");
  if (given("--gnss-position-noise"))
    j["gnss_position_noise_m"] = quantity(a.gnss_position_noise, Dimension::kLength, "--gnss-position-noise");
  if (given("--gnss-velocity-noise"))
    j["gnss_velocity_noise_mps"] = quantity(a.gnss_velocity_noise, Dimension::kVelocity, "--gnss-velocity-noise");
  return j;
}

std::string start_text(const Config& c, const std::vector<Report>& reps) {
  if (c.site.C_n_p0) return rotation::describe_attitude(*c.site.C_n_p0);
  std::string out;
  for (const Report& r : reps) {
    if (!out.empty()) out += "; ";
    out += r.name + " " + rotation::describe_attitude(r.dwells.front().C_n_p);
  }
  return out + " (each scheme's own)";
}

using pipeline::measure_name;

std::string text_report(const Config& c, const std::vector<Report>& reps) {
  std::string o;
  auto out = [&o](const std::string& s) { o += s; };
  out(fmt::format("rinskit observability: 30-state error model of Fan 2021 eq. (12)-(13), static base with Earth rate\n"));
  out(fmt::format("site: latitude {:.4f} deg, height {:.1f} m, gravity {:.5f} m/s^2{}\n", c.site.latitude / units::deg,
                  c.site.height, analysis::site_gravity(c.site), c.site.gravity ? "" : " (normal gravity)"));
  out(fmt::format("start attitude: {}\n", start_text(c, reps)));
  out(fmt::format("measurements: {}\n", c.som.measure == filter::Measurement::kBoth ? "velocity and position errors"
                                                                                   : std::string(measure_name(c.som.measure)) + " errors"));
  for (const Report& r : reps)
    out(fmt::format("scheme {}: {} sequences, {} positions\n", r.name, r.sequences, r.dwells.size()));

  // Ranks.
  out(fmt::format("\nStripped observability matrix: one segment per dwell{}; [H; HA; ...; HA^29] per segment\n",
                  c.som.rotation_step > 0 ? fmt::format(", plus the rotations sampled every {:g} s", c.som.rotation_step)
                                          : ", rotations not included"));
  out(fmt::format("rank rule: sigma_k counts if sigma_k > {:.0e} * sigma_1\n", c.som.rank_rel_tol));
  for (const Report& r : reps)
    out(fmt::format("  {}: counted values >= {:.2e} sigma_1, uncounted <= {:.2e} sigma_1 over all positions\n", r.name,
                    r.som.window_low, r.som.window_high));
  size_t rows = 0;
  std::string head = fmt::format("{:>8}", "position");
  for (const Report& r : reps) {
    rows = std::max(rows, r.som.rank.size());
    head += fmt::format("  {:>8} {:>14} {:>4}", r.name + " seq", "attitude", "rank");
  }
  out(head + "\n");
  for (size_t k = 0; k < rows; ++k) {
    std::string line = fmt::format("{:>8}", k);
    for (const Report& r : reps) {
      if (k < r.som.rank.size())
        line += fmt::format("  {:>8} {:>14} {:>4}{}", r.som.sequence[k], rotation::describe_attitude(r.dwells[k].C_n_p),
                            r.som.rank[k], r.som.new_attitude[k] ? " " : "*");
      else
        line += fmt::format("  {:>8} {:>14} {:>4} ", "", "", "");
    }
    out(line + "\n");
  }
  out("  * = an attitude visited before\n");
  for (const Report& r : reps) {
    std::string l;
    for (int x : r.som.rank_new_attitudes) l += fmt::format(" {}", x);
    out(fmt::format("  {} ranks at new attitudes only:{}\n", r.name, l));
  }

  // Spectrum.
  out("\nSingular values of the SOM after the last position, largest first. This is a sorted\n"
      "spectrum: the k-th value belongs to no particular state (Fan 2021 Table 5 prints k = 10..30).\n");
  head = fmt::format("{:>4}", "k");
  for (const Report& r : reps) head += fmt::format("  {:>12}", r.name);
  out(head + "\n");
  for (int k = 0; k < kNumStates; ++k) {
    std::string line = fmt::format("{:>4}", k + 1);
    for (const Report& r : reps) line += fmt::format("  {:>12.5g}", r.som.singular_values(k));
    out(line + "\n");
  }
  for (const Report& r : reps) {
    if (r.som.unobservable.empty()) {
      out(fmt::format("{}: no unobservable direction after the last position\n", r.name));
      continue;
    }
    out(fmt::format("{}: {} unobservable directions after the last position (unit vectors in SI, components >= 0.1 of the largest):\n",
                    r.name, r.som.unobservable.size()));
    for (const auto& d : r.som.unobservable) {
      std::string l;
      for (const auto& [i, v] : d.dominant) l += fmt::format(" {:+.3f} {}", v, kStateNames[static_cast<size_t>(i)]);
      out(fmt::format("  {}\n", l));
    }
  }

  // Covariance.
  if (c.covariance) {
    out(fmt::format("\nDegree of observability from a covariance analysis (Kalman filter covariance along the scheme):\n"
                    "updates every {:g} s with sigma_v {:g} m/s, sigma_p {:g} m; ARW {:g} deg/sqrt(h), VRW {:g} ug/sqrt(Hz);\n"
                    "rotations {}. ratio = final sigma / initial sigma; settle = time from which sigma stays\n"
                    "within {:g}% of its final value ('-' when sigma fell by less than {:g}%).\n",
                    c.cov.update_interval, c.cov.sigma_velocity, c.cov.sigma_position,
                    c.cov.noise.gyro_arw / units::deg_per_sqrt_h, c.cov.noise.accel_vrw / units::ug_per_sqrt_hz,
                    c.cov.rotation_step > 0 ? fmt::format("sampled every {:g} s", c.cov.rotation_step) : "skipped (dwells only)",
                    100 * c.cov.settle_band, 100 * c.cov.settle_band));
    head = fmt::format("{:<8} {:>7} {:>10}", "state", "unit", "sigma0");
    std::string dur = fmt::format("{:<8} {:>7} {:>10}", "", "", "");
    for (const Report& r : reps) {
      head += fmt::format("  {:>10} {:>9} {:>9}", r.name + " sigma", "ratio", "settle/s");
      dur += fmt::format("  {:>30}", fmt::format("over {:.0f} s", r.cov->duration));
    }
    out(head + "\n" + dur + "\n");
    for (int i = 0; i < kNumStates; ++i) {
      const StateUnit u = state_unit(i, c.site.latitude);
      std::string line = fmt::format("{:<8} {:>7} {:>10.4g}", kStateNames[static_cast<size_t>(i)], u.unit,
                                     reps.front().cov->sigma0(i) / u.factor);
      for (const Report& r : reps) {
        const double ratio = r.cov->sigma_ratio(i);
        line += fmt::format("  {:>10.4g} {:>9.4f} {:>9}", r.cov->sigma_final(i) / u.factor, ratio,
                            ratio > 1.0 - c.cov.settle_band ? std::string("-") : fmt::format("{:.0f}", r.cov->settle_time(i)));
      }
      out(line + "\n");
    }
  }
  return o;
}

void write_output(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw io::InputError(path, 0, "", "cannot open the output file for writing");
    f << text;
    f.close();
    if (!f) {
      std::filesystem::remove(tmp);
      throw io::InputError(path, 0, "", "write error");
    }
  }
  std::filesystem::rename(tmp, path);
}

// The voyage's analysis: which of the 30 states a scheme on a trajectory with GNSS fixes sees.
void run_voyage(const Args& a) {
  if (a.schemes.size() != 1) throw io::InputError(kWhere, 0, "scheme", "--trajectory analyses one scheme at a time");
  const pipeline::ObservabilityRequest q =
      pipeline::observability_request(request_of(a, a.schemes.front()), kWhere, flag_of);
  const pipeline::VoyageObservabilityOptions& o = *q.voyage;
  const pipeline::VoyageObservabilityResult r = pipeline::observe_voyage(o);
  const pipeline::Json j = pipeline::voyage_observability_json(o, r);
  std::string text;
  if (a.json) {
    text = j.dump(2) + "\n";
  } else {
    text += fmt::format("rinskit observability on a moving base: {} on {} for {:.3g} h, GNSS fixes at {:g} Hz "
                        "({:g} m, {:g} m/s; {} fixes){}\n",
                        o.scheme.name, r.trajectory, r.duration / 3600.0, o.gnss_rate, o.gnss_position_noise,
                        o.gnss_velocity_noise, r.fixes, o.heading_isolation ? ", heading isolated" : "");
    text += fmt::format("prior: the calibration's (attitude {:.3g}', {:.3g}', {:.3g}'; 0.05 deg/h, 200 ug, 100 ppm); "
                        "ARW {:g} deg/sqrt(h), VRW {:g} ug/sqrt(Hz)\n\n",
                        o.attitude_sigma / units::arcmin, o.attitude_sigma / units::arcmin,
                        10.0 * o.attitude_sigma / units::arcmin, o.noise.gyro_arw / units::deg_per_sqrt_h,
                        o.noise.accel_vrw / units::ug_per_sqrt_hz);
    text += fmt::format("Total observability matrix (every fix's H·Phi(t, 0), states scaled by their prior 1 sigma):\n"
                        "  numerical rank {} of 30 (sigma_k > {:.0e} sigma_1); {} directions seen better than the prior "
                        "(singular value >= 1)\n  singular values {:.3g} (largest) to {:.3g} (smallest)\n",
                        r.rank, o.rank_rel_tol, r.seen, r.singular_values.front(), r.singular_values.back());
    for (const pipeline::WeakDirection& w : r.weak) {
      std::string l;
      for (const auto& [name, c] : w.dominant) l += fmt::format(" {:+.2f} {}", c, name);
      text += fmt::format("  weak (s = {:.3g}):{}\n", w.singular_value, l);
    }
    text += "\nCovariance analysis (with the prior and the process noise): final 1 sigma and ratio to the prior\n";
    text += fmt::format("  {:<8} {:>7} {:>11} {:>11} {:>8}\n", "state", "unit", "sigma0", "sigma", "ratio");
    for (const std::string& name : r.states) {
      const pipeline::Json& st = j["states"][name];
      text += fmt::format("  {:<8} {:>7} {:>11.4g} {:>11.4g} {:>8.4f}\n", name, st["unit"].get<std::string>(),
                          st["sigma0"].get<double>(), st["sigma_final"].get<double>(), st["sigma_ratio"].get<double>());
    }
    if (r.correlated.empty()) {
      text += fmt::format("every pair of sensor states separated (|rho| < {:g})\n", o.correlation_limit);
    } else {
      text += fmt::format("sensor states not separated (|rho| >= {:g}):\n", o.correlation_limit);
      for (const auto& p : r.correlated) text += fmt::format("  {} ~ {}: rho {:+.3f}\n", p.a, p.b, p.rho);
    }
  }
  if (a.output.empty())
    fmt::print("{}", text);
  else
    write_output(a.output, text);
}

void run_command(const Args& a) {
  if (!a.trajectory.empty()) return run_voyage(a);
  std::vector<pipeline::ObservabilityRequest> reqs;
  for (const std::string& s : a.schemes) reqs.push_back(pipeline::observability_request(request_of(a, s), kWhere, flag_of));
  const Config& c = reqs.front().settings;
  std::vector<Report> reps;
  for (const pipeline::ObservabilityRequest& q : reqs) reps.push_back(pipeline::run_observability(q));
  std::string text;
  if (a.json) {
    pipeline::Json j;
    if (reps.size() == 1) {
      j = pipeline::observability_json(c, reps.front());
    } else {
      j = pipeline::document(io::documents::kObservabilityList);
      j["schemes"] = pipeline::Json::array();
      for (const Report& r : reps) j["schemes"].push_back(pipeline::embedded(pipeline::observability_json(c, r)));
    }
    text = j.dump(2) + "\n";
  } else {
    text = text_report(c, reps);
  }
  if (a.output.empty())
    fmt::print("{}", text);
  else
    write_output(a.output, text);
}

}  // namespace

void register_observability(CLI::App& app) {
  static Args a;
  CLI::App* sub = app.add_subcommand(
      "observability", "SOM ranks and singular values (Fan 2021 Tables 4-5) and a covariance-based degree of observability");
  sub->add_option("scheme", a.schemes, "built-in scheme names or scheme files (several: side by side)")->required();
  sub->add_option("--measure", a.measure, "measured errors: velocity, position or both")->capture_default_str();
  sub->add_option("--latitude", a.latitude, "site latitude in degrees (or with a unit)")->capture_default_str();
  sub->add_option("--height", a.height, "site height, with a unit")->capture_default_str();
  sub->add_option("--gravity", a.gravity, "gravity with a unit, e.g. '9.79 m/s^2' (default: normal gravity at the site)");
  sub->add_option("--start", a.start, "IMU start attitude: nav directions of IMU x,y,z, e.g. N,E,D (default: the scheme's)");
  sub->add_option("--sequences", a.sequences, "run the scheme on (repeating it) to N sequences (default: one period)");
  sub->add_option("--rank-tol", a.rank_tol, "relative rank tolerance: sigma_k counts if > tol * sigma_1")->capture_default_str();
  sub->add_option("--rotations", a.rotations, "add the rotations to the SOM, sampled every STEP (e.g. '0.5 s')");
  sub->add_flag("--no-covariance", a.no_covariance, "skip the covariance analysis");
  sub->add_option("--update-interval", a.update_interval, "covariance: time between measurement updates")->capture_default_str();
  sub->add_option("--velocity-noise", a.sigma_velocity, "covariance: zero-velocity measurement 1 sigma")->capture_default_str();
  sub->add_option("--position-noise", a.sigma_position, "covariance: position measurement 1 sigma")->capture_default_str();
  sub->add_option("--arw", a.arw, "covariance: gyro angle random walk")->capture_default_str();
  sub->add_option("--vrw", a.vrw, "covariance: accelerometer velocity random walk")->capture_default_str();
  sub->add_option("--cov-rotation-step", a.cov_rotation_step, "covariance: rotation sampling step ('0 s' = dwells only)")
      ->capture_default_str();
  sub->add_option("--settle-band", a.settle_band, "covariance: settled when within this fraction of the final sigma")
      ->capture_default_str();
  sub->add_option("--sigma0", a.sigma0, "covariance: initial sigma of a state, STATE=VALUE with a unit, e.g. 'eps_x=0.1 deg/h'");
  sub->add_flag("--json", a.json, "print JSON instead of the report");
  sub->add_option("--out", a.output, "write to FILE (atomically) instead of stdout");
  sub->add_option("--trajectory", a.trajectory,
                  "on a moving base: the trajectory NAME|FILE the scheme runs on, aided by GNSS fixes "
                  "(the 30 calibration states' observability over the voyage; docs/observability.md)");
  sub->add_flag("--heading-isolation", a.heading_isolation, "with --trajectory: the outer gimbal turns against the yaw");
  sub->add_option("--duration", a.duration, "with --trajectory: how much of the voyage")->capture_default_str();
  sub->add_option("--rate", a.rate, "with --trajectory: the IMU rate of the truth run")->capture_default_str();
  sub->add_option("--gnss-rate", a.gnss_rate, "with --trajectory: fixes per second")->capture_default_str();
  sub->add_option("--gnss-position-noise", a.gnss_position_noise, "with --trajectory: each fix's position 1 sigma")
      ->capture_default_str();
  sub->add_option("--gnss-velocity-noise", a.gnss_velocity_noise, "with --trajectory: each fix's velocity 1 sigma")
      ->capture_default_str();
  a.sub = sub;
  on_run(sub, [] { run_command(a); });
}

}  // namespace rinskit::cli
