// rinskit align IMU / rinskit navigate IMU: initial alignment and strapdown navigation of an IMU
// log (PSINS .imu, rinskit .csv or .bin).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flags.hpp"
#include "pipeline_flags.hpp"
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/psins_imu.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/pipeline/log_navigation.hpp"
#include "rinskit/pipeline/record_request.hpp"

namespace rinskit::cli {
namespace {


struct AlignFlags {
  std::string start = "0 s";
  std::string length;  // empty: the default, 5 min, shortened to the rest's end if the IMU turns
  std::string coarse = "60 s";
  int samples_per_update = 2;
};

// The alignment window's flags, the same in align, navigate, run and calibrate (docs/cli.md).
void add_align_flags(CLI::App* c, AlignFlags& f) {
  c->add_option("--align-start", f.start, "alignment window start, with unit (default '0 s')");
  c->add_option("--align-length", f.length, "alignment window length, with unit (default '5 min', ended early where the IMU starts to turn if the log has no encoder angles; a given length that holds a turn is an error)");
  c->add_option("--coarse-length", f.coarse, "coarse (static) part at the window start (default '60 s')");
  c->add_option("--samples-per-update", f.samples_per_update,
                "IMU samples per strapdown update, 1-4 (default 2)")
      ->check(CLI::Range(1, 4));
}

// The window's flags as the request's keys (pipeline/record_request.hpp), each value in SI.
void window_request(const AlignFlags& f, pipeline::Json* j) {
  (*j)["align_start_s"] = flag_quantity("--align-start", f.start, io::Dimension::kTime);
  if (!f.length.empty()) (*j)["align_length_s"] = flag_quantity("--align-length", f.length, io::Dimension::kTime);
  (*j)["coarse_length_s"] = flag_quantity("--coarse-length", f.coarse, io::Dimension::kTime);
  (*j)["samples_per_update"] = f.samples_per_update;
}

// The log's flags (site, scheme, calibration, truth, gravity) as the request's keys.
void log_request(const std::string& imu, const SiteFlags& site, const std::string& scheme,
                 const std::string& calibration, const std::string& truth, const std::string& gravity,
                 pipeline::Json* j) {
  (*j)["record"] = imu;
  if (!site.latitude.empty() || !site.longitude.empty() || !site.height.empty()) {
    pipeline::Json s = pipeline::Json::object();
    if (!site.latitude.empty()) s["latitude_deg"] = flag_degrees("--latitude", site.latitude) / units::deg;
    if (!site.longitude.empty()) s["longitude_deg"] = flag_degrees("--longitude", site.longitude) / units::deg;
    if (!site.height.empty()) s["height_m"] = flag_quantity("--height", site.height, io::Dimension::kLength);
    (*j)["site"] = s;
  }
  if (!scheme.empty()) (*j)["scheme"] = scheme;
  if (!calibration.empty()) (*j)["calibration"] = calibration;
  if (!truth.empty()) (*j)["truth"] = truth;
  if (!gravity.empty()) (*j)["gravity_m_s2"] = flag_quantity("--gravity", gravity, io::Dimension::kAcceleration);
}

// The request's keys as the flags that set them, for messages.
FlagNames window_flags() {
  return {{"record", "IMU"},
          {"site", "--latitude"},
          {"latitude_deg", "--latitude"},
          {"longitude_deg", "--longitude"},
          {"height_m", "--height"},
          {"scheme", "--scheme"},
          {"calibration", "--calibration"},
          {"truth", "--truth"},
          {"gravity_m_s2", "--gravity"},
          {"align_start_s", "--align-start"},
          {"align_length_s", "--align-length"},
          {"coarse_length_s", "--coarse-length"},
          {"samples_per_update", "--samples-per-update"},
          {"init", "--init"},
          {"output_interval_s", "--output-rate"},
          {"vertical", "--vertical"}};
}
pipeline::FieldName field_names(FlagNames names) {
  return [names = std::move(names)](const std::string& key) {
    const auto it = names.find(key);
    return it == names.end() ? key : it->second;
  };
}

double deg(double rad) { return rad / units::deg; }

struct AlignArgs {
  std::string imu, scheme, truth, calibration, gravity;
  SiteFlags site;
  AlignFlags align;
  bool json = false;
};

void run_align(const AlignArgs& a) {
  pipeline::Json j = pipeline::Json::object();
  log_request(a.imu, a.site, a.scheme, a.calibration, a.truth, a.gravity, &j);
  window_request(a.align, &j);
  const pipeline::FieldName names = field_names(window_flags());
  const pipeline::AlignmentRequest q = pipeline::alignment_request(j, "command line", names);
  const pipeline::AlignmentRun run = pipeline::run_alignment(q);
  // After the run: an error stays the one line it is.
  for (const std::string& n : q.notes) fmt::print(stderr, "note: {}\n", n);
  const pipeline::WindowAlignment& o = run.alignment;
  const nav::AlignmentResult& r = o.result;
  const double heading = yaw_to_heading(r.att.z());
  const earth::Geodetic& site = q.site;
  const std::optional<Vec3>& err = run.error;
  const pipeline::AlignWindowOptions& wo = q.window;
  if (!o.note.empty()) fmt::print(stderr, "{}\n", o.note);
  if (a.json) {
    fmt::print("{}\n", pipeline::alignment_document(q, run).dump(2));
    return;
  }
  const std::string length =
      o.shortened_at ? fmt::format("{:.2f} s (shortened)", *o.shortened_at - wo.start)
                     : (a.align.length.empty() ? std::string("5 min") : a.align.length);
  fmt::print("alignment of {} over {} from {} (coarse {}), ending at t = {:.2f} s\n", a.imu, length, a.align.start,
             a.align.coarse, o.t_end);
  fmt::print("site: {:.6f} deg N, {:.6f} deg E, {:.1f} m\n", deg(site.lat), deg(site.lon), site.h);
  fmt::print("pitch   {:+11.5f} deg  1σ {:.5f} deg\n", deg(r.att.x()), deg(r.sigma_att.x()));
  fmt::print("roll    {:+11.5f} deg  1σ {:.5f} deg\n", deg(r.att.y()), deg(r.sigma_att.y()));
  fmt::print("heading {:11.5f} deg  1σ {:.5f} deg  (yaw {:+.5f} deg, counter-clockwise from North)\n",
             deg(heading), deg(r.sigma_att.z()), deg(r.att.z()));
  if (err)
    fmt::print("error against the truth: pitch {:+.6f} roll {:+.6f} heading {:+.6f} deg\n", deg(err->x()),
               deg(err->y()), deg(err->z()));
  fmt::print("gyro bias   [deg/h]: {:+.5f} {:+.5f} {:+.5f}  (1σ {:.5f} {:.5f} {:.5f})\n",
             r.gyro_bias_p.x() / units::deg_per_h, r.gyro_bias_p.y() / units::deg_per_h,
             r.gyro_bias_p.z() / units::deg_per_h, r.sigma_gyro_bias.x() / units::deg_per_h,
             r.sigma_gyro_bias.y() / units::deg_per_h, r.sigma_gyro_bias.z() / units::deg_per_h);
  fmt::print("accel bias  [ug]:    {:+.1f} {:+.1f} {:+.1f}  (1σ {:.1f} {:.1f} {:.1f})\n",
             r.accel_bias_p.x() / units::ug, r.accel_bias_p.y() / units::ug, r.accel_bias_p.z() / units::ug,
             r.sigma_accel_bias.x() / units::ug, r.sigma_accel_bias.y() / units::ug,
             r.sigma_accel_bias.z() / units::ug);
}

// ----------------------------------------------------------------------------------------------
struct NavigateArgs {
  std::string imu, out, summary, truth, init = "align", frame = "enu", vertical, scheme, calibration;
  std::string output_rate = "1 Hz";
  SiteFlags site;
  AlignFlags align;
  // Aiding (docs/aiding.md).
  std::string gnss, gnss_position_noise = "1 m", gnss_velocity_noise = "0.05 m/s";
  std::string velocity_log, velocity_log_noise = "0.05 m/s", noise_model, gravity, filter_interval = "1 s";
  double damping_ratio = 0.5;
  bool velocity_log_states = false, sensor_matrices = false, damping = false, smooth = false;
  std::string zupt, velocity_noise;
};

// The aiding flags as the library's request (pipeline::apply_aiding_request), each value in SI.
// Flag errors name the flag.
pipeline::Json aiding_request(const NavigateArgs& a) {
  pipeline::Json j = pipeline::Json::object();
  if (!a.gnss.empty()) j["gnss"] = a.gnss;
  j["gnss_position_noise_m"] = flag_quantity("--gnss-position-noise", a.gnss_position_noise, io::Dimension::kLength);
  j["gnss_velocity_noise_mps"] =
      flag_quantity("--gnss-velocity-noise", a.gnss_velocity_noise, io::Dimension::kVelocity);
  if (!a.velocity_log.empty()) j["velocity_log"] = a.velocity_log;
  j["velocity_log_noise_mps"] = flag_quantity("--velocity-log-noise", a.velocity_log_noise, io::Dimension::kVelocity);
  j["velocity_log_states"] = a.velocity_log_states;
  j["sensor_matrices"] = a.sensor_matrices;
  j["damping"] = a.damping;
  j["damping_ratio"] = a.damping_ratio;
  j["smooth"] = a.smooth;
  j["filter_interval_s"] = flag_quantity("--filter-interval", a.filter_interval, io::Dimension::kTime);
  if (!a.noise_model.empty()) j["noise_model"] = a.noise_model;
  if (!a.vertical.empty()) j["vertical"] = a.vertical;
  if (!a.gravity.empty()) j["gravity_m_s2"] = flag_quantity("--gravity", a.gravity, io::Dimension::kAcceleration);
  if (!a.zupt.empty()) {
    pipeline::Json z = pipeline::Json::array();
    for (const auto& [t0, t1] : flag_intervals("--zupt", a.zupt)) z.push_back({t0, t1});
    j["zero_velocity_s"] = z;
  }
  if (!a.velocity_noise.empty())
    j["zero_velocity_noise_mps"] = flag_quantity("--velocity-noise", a.velocity_noise, io::Dimension::kVelocity);
  return j;
}
FlagNames aiding_flags() {
  FlagNames f = window_flags();
  for (const auto& [k, v] : FlagNames{{"gnss", "--gnss"},
                                      {"gnss_position_noise_m", "--gnss-position-noise"},
                                      {"gnss_position_noise", "--gnss-position-noise"},
                                      {"gnss_velocity_noise_mps", "--gnss-velocity-noise"},
                                      {"gnss_velocity_noise", "--gnss-velocity-noise"},
                                      {"velocity_log_noise_mps", "--velocity-log-noise"},
                                      {"velocity_log_noise", "--velocity-log-noise"},
                                      {"filter_interval_s", "--filter-interval"},
                                      {"filter_interval", "--filter-interval"},
                                      {"damping", "--damping"},
                                      {"damping_ratio", "--damping-ratio"},
                                      {"smooth", "--smooth"},
                                      {"velocity_log_states", "--velocity-log-states"},
                                      {"noise_model", "--noise-model"},
                                      {"gravity_m_s2", "--gravity"},
                                      {"gravity", "--gravity"},
                                      {"zero_velocity_s", "--zupt"},
                                      {"zero_velocity", "--zupt"},
                                      {"zero_velocity_noise_mps", "--velocity-noise"},
                                      {"zero_velocity_noise", "--velocity-noise"}})
    f.emplace(k, v);
  return f;
}

void run_navigate(const NavigateArgs& a) {
  const double out_rate = flag_quantity("--output-rate", a.output_rate, io::Dimension::kFrequency);
  if (!(out_rate > 0.0)) throw io::InputError("command line", 0, "--output-rate", "must be > 0 Hz");
  const io::NavFrame frame = nav_frame("--frame", a.frame);
  pipeline::Json j = aiding_request(a);
  log_request(a.imu, a.site, a.scheme, a.calibration, a.truth, a.gravity, &j);
  window_request(a.align, &j);
  j["init"] = a.init;
  j["output_interval_s"] = 1.0 / out_rate;
  const pipeline::NavigationRequest q = pipeline::navigation_request(j, "command line", field_names(aiding_flags()));
  const pipeline::LogNavigationOptions& o = q.options;
  const io::ImuHeader hd = q.open_record()->header();

  std::unique_ptr<io::NavCsvWriter> csv;
  if (!a.out.empty())
    csv = std::make_unique<io::NavCsvWriter>(a.out, frame,
                                             /*with_errors=*/true, /*with_sigma=*/o.aiding.active() && !o.aiding.damping);
  pipeline::EpochSink sink;
  if (csv) sink = [&](const pipeline::NavEpoch& e) { csv->write(nav_record(e)); };
  const bool progress = isatty(fileno(stderr));
  long last_min = -1;
  pipeline::ProgressFn show;
  if (progress)
    show = [&](std::int64_t k, std::int64_t) {
      const double t = hd.t0 + static_cast<double>(k) * hd.dt;
      const long m = static_cast<long>(t / 60.0);
      if (m != last_min) {
        std::fprintf(stderr, "\rnavigating: t = %.0f s", t);
        last_min = m;
      }
      return true;
    };
  const pipeline::LogNavigationResult res = pipeline::run_navigation(q, sink, show);
  if (progress) std::fprintf(stderr, "\r%40s\r", "");
  for (const std::string& n : q.notes) fmt::print(stderr, "note: {}\n", n);  // after the run: an error is one line
  if (res.alignment && !res.alignment->note.empty()) fmt::print(stderr, "{}\n", res.alignment->note);
  if (res.motion_alignment)
    fmt::print("aligned on the move from {:.0f} s to {:.0f} s by {} fixes: heading {:.4f} deg, pitch {:+.4f}, roll "
               "{:+.4f} deg (velocity misfit {:.3f} m/s)\n",
               res.motion_alignment->t_start, res.motion_alignment->t_end, res.motion_alignment->pairs,
               deg(yaw_to_heading(res.motion_alignment->att.z())), deg(res.motion_alignment->att.x()),
               deg(res.motion_alignment->att.y()), res.motion_alignment->residual);
  if (csv) csv->commit();
  if (!a.summary.empty())
    io::write_file_atomically(a.summary, pipeline::navigation_document(q, res).dump(2) + "\n");
  const pipeline::ErrorStatistics& st = res.stats;
  fmt::print(
      "navigated {:.1f} s: max horizontal position error {:.3f} m ({:.4f} nmi), final {:.3f} m, "
      "max |dv| E {:.4f} N {:.4f} U {:.4f} m/s, max attitude error {:.3f} arcsec ({})\n",
      res.duration, st.max_horizontal, st.max_horizontal / units::nmi, st.final_horizontal, st.max_abs_dv.x(),
      st.max_abs_dv.y(), st.max_abs_dv.z(), st.max_att / units::arcsec,
      res.against_truth ? "against the truth" : "against the static start");
  if (res.aiding) {
    const pipeline::LogAidingSummary& x = *res.aiding;
    if (x.damping) {
      fmt::print("damped by the {} velocity ({} readings)\n", a.velocity_log.empty() ? "GNSS" : "velocity log's",
                 a.velocity_log.empty() ? x.gnss_fixes : x.velocity_log_samples);
    } else {
      fmt::print("aided: {} GNSS fixes, {} velocity-log readings, {} zero-velocity updates, {} measurement updates ({} "
                 "rejected){}\n",
                 x.gnss_fixes, x.velocity_log_samples, x.zero_velocity_updates, x.updates, x.rejected,
                 x.smoothed ? fmt::format("; smoothed over {} epochs ({} bytes each)", x.smoother_epochs,
                                          x.smoother_bytes_per_epoch)
                            : std::string());
      const aid::SensorEstimate& e = x.sensors;
      fmt::print("gyro bias  [deg/h]: {:+.5f} {:+.5f} {:+.5f}\n", e.gyro_bias.x() / units::deg_per_h,
                 e.gyro_bias.y() / units::deg_per_h, e.gyro_bias.z() / units::deg_per_h);
      fmt::print("accel bias [ug]:    {:+.1f} {:+.1f} {:+.1f}\n", e.accel_bias.x() / units::ug,
                 e.accel_bias.y() / units::ug, e.accel_bias.z() / units::ug);
      if (a.velocity_log_states)
        fmt::print("velocity log: scale {:+.1f} ppm, misalignment {:+.4f} {:+.4f} {:+.4f} deg\n",
                   e.velocity_log_scale / 1e-6, e.velocity_log_misalignment.x() / units::deg,
                   e.velocity_log_misalignment.y() / units::deg, e.velocity_log_misalignment.z() / units::deg);
      fmt::print("final 1σ: position E {:.3f} N {:.3f} U {:.3f} m, heading {:.2f} arcsec\n", x.sigma(6), x.sigma(7),
                 x.sigma(8), x.sigma(2) / units::arcsec);
      if (x.longest_gnss_gap > 10.0)
        fmt::print("longest GNSS gap: {:.0f} s from t = {:.0f} s (inertial there)\n", x.longest_gnss_gap,
                   x.longest_gnss_gap_start);
    }
  }
}

}  // namespace

void register_navigate(CLI::App& app) {
  static AlignArgs aa;
  CLI::App* al =
      app.add_subcommand("align", "Initial alignment of an IMU log (coarse, then Kalman fine alignment)");
  al->add_option("imu", aa.imu, "IMU log (PSINS .imu, rinskit .csv or .bin)")->required();
  add_site_flags(al, aa.site);
  add_align_flags(al, aa.align);
  al->add_flag("--json", aa.json, "print the result as JSON");
  al->add_option("--truth", aa.truth, "truth CSV (simulation): report the error at the window end");
  al->add_option("--scheme", aa.scheme,
                 "scheme whose turntable maps encoder angles to C_b_p (if the log has them)");
  al->add_option("--calibration", aa.calibration, "remove a calibration's errors first (rinskit calibrate --out)");
  al->add_option("--gravity", aa.gravity, "surveyed gravity at the site, with unit (default: WGS-84 normal gravity)");
  on_run(al, [] { run_align(aa); });

  static NavigateArgs na;
  CLI::App* nv =
      app.add_subcommand("navigate", "Strapdown navigation of an IMU log (→ navigation CSV and summary)");
  nv->add_option("imu", na.imu, "IMU log (PSINS .imu, rinskit .csv or .bin)")->required();
  nv->add_option("--out", na.out, "navigation CSV to write (decimated at --output-rate)");
  nv->add_option("--output-rate", na.output_rate, "rate of the CSV rows, with unit (default '1 Hz')");
  nv->add_option("--summary", na.summary, "summary JSON to write");
  nv->add_option("--truth", na.truth,
                 "truth CSV to compare with (else: a static base at the start position)");
  nv->add_option("--init", na.init,
                 "initial state: 'align' (default, a static alignment over --align-start/--align-length), 'truth', or "
                 "'gnss' (an alignment on the move over the same window by the fixes' velocities)");
  nv->add_option("--frame", na.frame, "axes of the CSV velocity and errors: 'enu' (default) or 'ned'");
  nv->add_option("--vertical", na.vertical,
                 "vertical channel: 'hold', 'damped' or 'free' (default: free with --gnss, else hold)");
  nv->add_option("--scheme", na.scheme,
                 "scheme whose turntable maps encoder angles to C_b_p (if the log has them)");
  nv->add_option("--calibration", na.calibration, "remove a calibration's errors first (rinskit calibrate --out)");
  nv->add_option("--gnss", na.gnss, "GNSS fix file (# rinskit gnss 1): navigate aided by it (docs/aiding.md)");
  nv->add_option("--gnss-position-noise", na.gnss_position_noise, "each fix's position 1σ per ENU axis (default '1 m')");
  nv->add_option("--gnss-velocity-noise", na.gnss_velocity_noise, "each fix's velocity 1σ per axis (default '0.05 m/s')");
  nv->add_option("--velocity-log", na.velocity_log, "body-frame velocity log (# rinskit velocity 1), e.g. a DVL");
  nv->add_option("--velocity-log-noise", na.velocity_log_noise, "the velocity log's 1σ per axis (default '0.05 m/s')");
  nv->add_flag("--velocity-log-states", na.velocity_log_states, "estimate the velocity log's scale factor and misalignment");
  nv->add_flag("--sensor-matrices", na.sensor_matrices,
               "estimate the gyro and accelerometer scale factors and misalignments besides the biases");
  nv->add_flag("--damping", na.damping,
               "classical horizontal damping by the velocity log (or GNSS velocity) instead of the filter");
  nv->add_option("--damping-ratio", na.damping_ratio, "the damped Schuler loop's damping ratio (default 0.5)")
      ->check(CLI::Range(0.01, 2.0));
  nv->add_flag("--smooth", na.smooth, "RTS smoother: the CSV and summary give the smoothed solution");
  nv->add_option("--filter-interval", na.filter_interval, "time between the filter's time updates (default '1 s')");
  nv->add_option("--noise-model", na.noise_model,
                 "error model (name or file) whose random walks drive the filter (default 0.002 deg/sqrt(h), 5 ug/sqrt(Hz))");
  nv->add_option("--gravity", na.gravity, "surveyed gravity at the start, with unit (default: WGS-84 normal gravity)");
  nv->add_option("--zupt", na.zupt,
                 "intervals in which the vehicle is known to rest, START-END[,START-END...] (log time, e.g. 0s-120s): "
                 "zero-velocity updates there");
  nv->add_option("--velocity-noise", na.velocity_noise, "the zero-velocity updates' 1σ (default '0.01 m/s')");
  add_site_flags(nv, na.site);
  add_align_flags(nv, na.align);
  on_run(nv, [] { run_navigate(na); });
}

}  // namespace rinskit::cli
