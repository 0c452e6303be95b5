// rinskit run: simulate, align and navigate in one streaming pipeline with no intermediate
// files, for long studies. Memory does not grow with the duration.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flags.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/alignment.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "run_options.hpp"

namespace rinskit::cli {
namespace {
using nlohmann::json;

struct RunCmdFlags {
  RunFlags run;
  std::string out;                   // folder for series
  std::string summary;               // summary JSON (default OUT/summary.json)
  std::string output_rate = "0.1 Hz";  // navigation CSV rate
  std::string check_rate = "1 Hz";   // rate at which errors are compared with the truth
  std::string align_time = "5 min";
  std::string coarse_time = "60 s";
  std::string frame = "ENU";
  int samples_per_update = 2;
};


// Samples between two events at `rate_text` for a sampling rate `rate`; must divide it.
std::int64_t every(const std::string& flag, const std::string& rate_text, double rate) {
  const double r = flag_quantity(flag, rate_text, io::Dimension::kFrequency);
  const double ratio = rate / r;
  if (!(r > 0) || std::round(ratio) < 1 || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    throw io::InputError("command line", 0, flag,
                         fmt::format("must divide the sampling rate {} Hz, got {} Hz", rate, r));
  return static_cast<std::int64_t>(std::round(ratio));
}

// Running maxima of the navigation errors against the truth.
struct ErrorStats {
  Vec3 max_abs_dv = Vec3::Zero();
  double max_horizontal = 0.0;
  double final_horizontal = 0.0;
  double max_att = 0.0;
  Vec3 max_abs_phi = Vec3::Zero();
  void add(const Vec3& dv, const Vec3& dpos, const Vec3& phi) {
    max_abs_dv = max_abs_dv.cwiseMax(dv.cwiseAbs());
    final_horizontal = std::hypot(dpos.x(), dpos.y());
    max_horizontal = std::max(max_horizontal, final_horizontal);
    max_att = std::max(max_att, phi.norm());
    max_abs_phi = max_abs_phi.cwiseMax(phi.cwiseAbs());
  }
};

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kB
}

void run_pipeline(const RunCmdFlags& f) {
  const io::ResolvedRun run = io::resolve_run(f.run.resolve());
  const io::RunConfig& cfg = run.config;
  const double dt = run.simulator.dt;
  const std::int64_t out_every = every("--output-rate", f.output_rate, cfg.rate);
  const std::int64_t check_every = every("--check-rate", f.check_rate, cfg.rate);
  if (f.frame != "ENU" && f.frame != "NED")
    throw io::InputError("command line", 0, "--frame", fmt::format("expected ENU or NED, got '{}'", f.frame));
  if (f.samples_per_update < 1 || f.samples_per_update > 4)
    throw io::InputError("command line", 0, "--samples-per-update", "expected 1 to 4");
  const bool align = cfg.init == "align";
  const std::int64_t n_align = align ? std::llround(flag_quantity("--align-time", f.align_time, io::Dimension::kTime) / dt) : 0;
  const std::int64_t n_coarse = align ? std::llround(flag_quantity("--coarse-time", f.coarse_time, io::Dimension::kTime) / dt) : 0;
  if (align && (n_coarse < 1 || n_coarse > n_align))
    throw io::InputError("command line", 0, "--coarse-time", "must be > 0 and no longer than --align-time");
  if (n_align >= run.samples)
    throw io::InputError("command line", 0, "--align-time", "the alignment takes the whole run: lengthen --duration");

  const imu::RinsScenario scenario(cfg.base, run.scheme);
  imu::ImuSimulator sim(scenario, run.errors, run.simulator);
  const std::filesystem::path dir = f.out.empty() ? std::filesystem::path() : std::filesystem::path(f.out);
  if (!f.out.empty()) std::filesystem::create_directories(dir);
  std::unique_ptr<io::NavCsvWriter> csv;
  if (!f.out.empty())
    csv = std::make_unique<io::NavCsvWriter>((dir / "nav.csv").string(),
                                             f.frame == "NED" ? io::NavFrame::kNed : io::NavFrame::kEnu, true);

  install_interrupt_handler();
  Progress progress("run", run.samples);
  const auto t_start = std::chrono::steady_clock::now();
  imu::ImuSample s;
  json jalign = nullptr;

  // 1. Initial state: the truth, or alignment over the first n_align samples (the turntable
  //    keeps turning; the coarse part works in the body frame from the encoder angles).
  nav::NavState init;
  const earth::Geodetic site = cfg.base.position;
  if (!align) {
    const imu::TruthState t0 = scenario.at(run.simulator.t0);
    init.q_n_p = m2q(t0.C_n_p);
    init.v_n = t0.v_n;
    init.pos = site;
  } else {
    const rotation::TurntableMotion& tt = scenario.turntable();
    nav::CoarseAligner ca;
    std::vector<imu::ImuSample> first;
    first.reserve(static_cast<size_t>(n_coarse));
    Mat3 C_b_p_prev = tt.at(run.simulator.t0).C_b_p;
    const Mat3 C_b_p_start = C_b_p_prev;
    while (ca.count() < n_coarse) {
      sim.next(&s);
      const Mat3 C_b_p = tt.C_b_p(s.inner, s.outer);
      ca.push_turning(s.dtheta, s.dv, C_b_p_prev, C_b_p);
      C_b_p_prev = C_b_p;
      first.push_back(s);
    }
    // Coarse C_n_b, then the fine filter replays the window from its start.
    const Mat3 C_n_b = ca.C_n_p(site.lat, dt, Mat3::Identity());
    nav::FineAlignmentOptions fo;
    fo.samples_per_update = f.samples_per_update;
    nav::FineAligner fa(C_n_b * C_b_p_start, site, dt, fo);
    for (const auto& x : first) fa.push(x.dtheta, x.dv);
    while (sim.count() < n_align) {
      sim.next(&s);
      fa.push(s.dtheta, s.dv);
      progress.update(sim.count());
    }
    const Mat3 C_b_p_now = tt.C_b_p(s.inner, s.outer);
    const nav::AlignmentResult ar = fa.result(C_b_p_now);
    const imu::TruthState tr = sim.truth();
    init.q_n_p = ar.q_n_p;
    init.v_n = Vec3::Zero();
    init.pos = site;
    init.index = 0;
    const Vec3 phi = nav::misalignment(q2m(ar.q_n_p), tr.C_n_p);
    const Vec3 att_true = m2a(tr.C_n_b);
    jalign = {{"duration_s", static_cast<double>(n_align) * dt},
              {"pitch_deg", ar.att.x() / units::deg},
              {"roll_deg", ar.att.y() / units::deg},
              {"heading_deg", yaw_to_heading(ar.att.z()) / units::deg},
              {"sigma_pitch_deg", ar.sigma_att.x() / units::deg},
              {"sigma_roll_deg", ar.sigma_att.y() / units::deg},
              {"sigma_heading_deg", ar.sigma_att.z() / units::deg},
              {"error_pitch_arcsec", wrap_pi(ar.att.x() - att_true.x()) / units::arcsec},
              {"error_roll_arcsec", wrap_pi(ar.att.y() - att_true.y()) / units::arcsec},
              {"error_heading_arcsec", -wrap_pi(ar.att.z() - att_true.z()) / units::arcsec},
              {"misalignment_arcsec", {{"E", phi.x() / units::arcsec}, {"N", phi.y() / units::arcsec}, {"U", phi.z() / units::arcsec}}}};
  }

  // 2. Navigation from the end of the alignment to the end of the run.
  nav::StrapdownOptions so;
  so.samples_per_update = f.samples_per_update;
  nav::Strapdown sd(init, dt, so);
  const std::int64_t k0 = sim.count();
  ErrorStats stats;
  auto record = [&](bool to_csv) {
    const imu::TruthState tr = sim.truth();
    const nav::NavState& ns = sd.state();
    const Mat3 C_n_p = q2m(ns.q_n_p);
    const Vec3 dpos = nav::position_error_enu(ns.pos, tr.position);
    const Vec3 dv = ns.v_n - tr.v_n;
    const Vec3 phi = nav::misalignment(C_n_p, tr.C_n_p);
    stats.add(dv, dpos, phi);
    if (to_csv && csv) {
      io::NavRecord r;
      r.t = sim.time();
      r.pos = ns.pos;
      r.v_n = ns.v_n;
      r.att_b = m2a(nav::body_attitude(ns.q_n_p, tr.C_b_p));
      r.has_error = true;
      r.dpos_enu = dpos;
      r.dv_n = dv;
      r.att_error = phi.norm();
      csv->write(r);
    }
  };
  record(true);
  for (std::int64_t k = k0 + 1; k <= run.samples; ++k) {
    sim.next(&s);
    const bool updated = sd.push(s);
    const std::int64_t j = k - k0;
    if (updated && (j % check_every == 0 || k == run.samples)) record(j % out_every == 0);
    if ((k & 0xFFFF) == 0) {
      progress.update(k);
      if (interrupted()) {
        progress.finish();
        fmt::print(stderr, "rinskit: run: interrupted; no output written\n");
        throw ExitCode{130};
      }
    }
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (csv) csv->commit();

  const double nav_duration = static_cast<double>(run.samples - k0) * dt;
  json j = {
      {"command", "run"},
      {"scheme", run.scheme.name},
      {"errors", cfg.errors},
      {"error_terms", cfg.error_terms},
      {"seed", cfg.seed},
      {"noise", cfg.noise},
      {"init", cfg.init},
      {"rate_hz", cfg.rate},
      {"samples", run.samples},
      {"latitude_deg", site.lat / units::deg},
      {"duration_s", nav_duration},
      {"check_rate_hz", cfg.rate / static_cast<double>(check_every)},
      {"max_abs_velocity_error_mps", {{"E", stats.max_abs_dv.x()}, {"N", stats.max_abs_dv.y()}, {"U", stats.max_abs_dv.z()}}},
      {"max_horizontal_position_error_m", stats.max_horizontal},
      {"max_horizontal_position_error_nmi", stats.max_horizontal / units::nmi},
      {"final_horizontal_position_error_m", stats.final_horizontal},
      {"max_attitude_error_arcsec", stats.max_att / units::arcsec},
      {"max_abs_misalignment_arcsec",
       {{"E", stats.max_abs_phi.x() / units::arcsec}, {"N", stats.max_abs_phi.y() / units::arcsec}, {"U", stats.max_abs_phi.z() / units::arcsec}}},
      {"alignment", jalign},
      {"wall_time_s", wall},
      {"ns_per_sample", 1e9 * wall / static_cast<double>(run.samples)},
      {"peak_memory_mb", peak_rss_mb()},
  };
  const std::string text = j.dump(2) + "\n";
  std::string summary = f.summary;
  if (summary.empty() && !f.out.empty()) summary = (dir / "summary.json").string();
  if (!summary.empty()) io::write_file_atomically(summary, text);
  if (summary != "-") {
    fmt::print("{} | {} | {:.3g} d: max |dv| E {:.3f} N {:.3f} m/s, max position error {:.3f} nmi ({:.1f} m), "
               "final {:.1f} m, max attitude error {:.2f} arcsec  [{:.2f} s]\n",
               run.scheme.name, cfg.errors, nav_duration / units::day, stats.max_abs_dv.x(), stats.max_abs_dv.y(),
               stats.max_horizontal / units::nmi, stats.max_horizontal, stats.final_horizontal,
               stats.max_att / units::arcsec, wall);
  }
}

}  // namespace

void register_run(CLI::App& app) {
  static RunCmdFlags f;
  CLI::App* sub = app.add_subcommand(
      "run", "Simulate, align and navigate in one streaming pipeline (no intermediate files)");
  add_run_flags(sub, &f.run, /*with_init=*/true);
  sub->add_option("--out", f.out, "output folder for the navigation series (nav.csv) and summary.json");
  sub->add_option("--summary", f.summary, "summary JSON file (default OUT/summary.json)");
  sub->add_option("--output-rate", f.output_rate, "rate of the navigation CSV, with unit (default '0.1 Hz')");
  sub->add_option("--check-rate", f.check_rate,
                  "rate at which the navigation is compared with the truth for the maxima (default '1 Hz')");
  sub->add_option("--align-time", f.align_time, "alignment length with --init align (default '5 min')");
  sub->add_option("--coarse-time", f.coarse_time, "coarse part of the alignment (default '60 s')");
  sub->add_option("--frame", f.frame, "axes of the CSV: ENU (default) or NED");
  sub->add_option("--samples-per-update", f.samples_per_update, "IMU samples per strapdown update, 1-4 (default 2)");
  on_run(sub, [] { run_pipeline(f); });
}

}  // namespace rinskit::cli
