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
#include "rinskit/io/atomic_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/io/psins_imu.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/alignment.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

namespace rinskit::cli {
namespace {

using nlohmann::json;

// Options shared by align and navigate.
struct SiteFlags {
  std::string latitude, longitude, height;
};

struct AlignFlags {
  std::string start = "0 s";
  std::string length = "5 min";
  std::string coarse = "60 s";
  int samples_per_update = 2;
};

earth::Geodetic site_of(const io::ImuHeader& h, const SiteFlags& f, const std::string& path) {
  if (h.site) return *h.site;
  if (f.latitude.empty() || f.longitude.empty())
    throw io::InputError(path, 0, "site",
                         "the file states no position: give --latitude and --longitude (and --height)");
  earth::Geodetic g;
  g.lat = flag_degrees("--latitude", f.latitude);
  g.lon = flag_degrees("--longitude", f.longitude);
  g.h = f.height.empty() ? 0.0 : flag_quantity("--height", f.height, io::Dimension::kLength);
  if (std::abs(g.lat) > 90.0 * units::deg)
    throw io::InputError("command line", 0, "--latitude", "must be within ±90 deg");
  return g;
}

void add_site_flags(CLI::App* c, SiteFlags& f) {
  c->add_option("--latitude", f.latitude, "site latitude: degrees, or with a unit (if the file has none)");
  c->add_option("--longitude", f.longitude, "site longitude: degrees, or with a unit (if the file has none)");
  c->add_option("--height", f.height, "site height with unit, e.g. '380 m' (if the file has none)");
}

void add_align_flags(CLI::App* c, AlignFlags& f, bool prefix) {
  const std::string p = prefix ? "--align-" : "--";
  c->add_option(p + "start", f.start, "alignment window start, with unit (default '0 s')");
  c->add_option(p + "length", f.length, "alignment window length, with unit (default '5 min')");
  c->add_option(p + "coarse", f.coarse, "coarse (static) part at the window start (default '60 s')");
  c->add_option("--samples-per-update", f.samples_per_update,
                "IMU samples per strapdown update, 1-4 (default 2)")
      ->check(CLI::Range(1, 4));
}

// The gimbal attitude of a log whose records carry encoder angles: the scheme's turntable maps
// them to C_b_p. Null when the log has no angles or names no scheme (the IMU is then fixed, C_b_p = I).
std::unique_ptr<rotation::TurntableMotion> turntable_of(const io::ImuHeader& hd,
                                                        const std::string& scheme_flag) {
  const std::string scheme = !scheme_flag.empty() ? scheme_flag : hd.scheme;
  if (!hd.has_gimbal || scheme.empty()) return nullptr;
  return std::make_unique<rotation::TurntableMotion>(io::load_scheme(scheme));
}
Mat3 C_b_p_of(const rotation::TurntableMotion* tt, const imu::ImuSample& s) {
  if (tt && s.has_gimbal()) return tt->C_b_p(s.inner, s.outer);
  return Mat3::Identity();
}

struct AlignOutcome {
  nav::AlignmentResult result;
  nav::NavState state;       // navigator state at the window end (index counts from file start)
  std::int64_t samples = 0;  // samples consumed from the file
  double t_end = 0.0;
};

// Skip to the window start, coarse-align on its first part, then fine-align over the whole
// window (the coarse samples, at most a minute or so, are replayed from memory).
// On a turning IMU (encoder angles and a scheme), the coarse part works in the body frame.
AlignOutcome align_window(io::ImuReader& rd, const earth::Geodetic& site, const AlignFlags& f,
                          const std::string& path, const rotation::TurntableMotion* tt) {
  const double dt = rd.header().dt;
  const double start = flag_quantity("--start", f.start, io::Dimension::kTime);
  const double length = flag_quantity("--length", f.length, io::Dimension::kTime);
  const double coarse = flag_quantity("--coarse", f.coarse, io::Dimension::kTime);
  if (start < 0.0) throw io::InputError("command line", 0, "--start", "must be >= 0 s");
  if (!(length > 0.0) || !(coarse > 0.0) || coarse > length)
    throw io::InputError("command line", 0, "--length",
                         "the window must be > 0 and at least as long as --coarse");
  const std::int64_t skip = std::llround(start / dt);
  const std::int64_t n_coarse = std::max<std::int64_t>(1, std::llround(coarse / dt));
  const std::int64_t n_total = std::llround(length / dt);
  imu::ImuSample s;
  AlignOutcome out;
  // Gimbal attitude at the start of the current sample: the previous record's, or zero angles.
  Mat3 C_b_p_prev = tt ? tt->C_b_p(0.0, 0.0) : Mat3::Identity();
  for (std::int64_t k = 0; k < skip; ++k) {
    if (!rd.next(s))
      throw io::InputError(path, 0, "", fmt::format("the log ends before the window start ({} s)", start));
    C_b_p_prev = C_b_p_of(tt, s);
    ++out.samples;
  }
  const Mat3 C_b_p_window_start = C_b_p_prev;
  nav::CoarseAligner ca;
  std::vector<imu::ImuSample> first;
  first.reserve(static_cast<size_t>(n_coarse));
  while (ca.count() < n_coarse && rd.next(s)) {
    const Mat3 C_b_p = C_b_p_of(tt, s);
    if (tt)
      ca.push_turning(s.dtheta, s.dv, C_b_p_prev, C_b_p);
    else
      ca.push(s.dtheta, s.dv);
    C_b_p_prev = C_b_p;
    first.push_back(s);
    ++out.samples;
  }
  if (ca.count() < n_coarse)
    throw io::InputError(path, 0, "", "the log ends inside the coarse-alignment window");
  nav::FineAlignmentOptions fo;
  fo.samples_per_update = f.samples_per_update;
  // The fine filter replays the window from its start, so it starts from C_n_b·C_b_p(start).
  nav::FineAligner fa(ca.C_n_p(site.lat, dt, C_b_p_window_start), site, dt, fo);
  for (const auto& x : first) fa.push(x.dtheta, x.dv);
  for (std::int64_t k = n_coarse; k < n_total; ++k) {
    if (!rd.next(s)) throw io::InputError(path, 0, "", "the log ends inside the alignment window");
    fa.push(s.dtheta, s.dv);
    C_b_p_prev = C_b_p_of(tt, s);
    ++out.samples;
  }
  out.result = fa.result(C_b_p_prev);
  out.state = fa.state();
  out.state.index = out.samples;
  out.t_end = rd.header().t0 + static_cast<double>(out.samples) * dt;
  return out;
}

double deg(double rad) { return rad / units::deg; }

// ----------------------------------------------------------------------------------------------
struct AlignArgs {
  std::string imu, scheme, truth;
  SiteFlags site;
  AlignFlags align;
  bool json = false;
};

void run_align(const AlignArgs& a) {
  auto rd = io::open_imu_log(a.imu);
  const earth::Geodetic site = site_of(rd->header(), a.site, a.imu);
  const auto tt = turntable_of(rd->header(), a.scheme);
  const AlignOutcome o = align_window(*rd, site, a.align, a.imu, tt.get());
  const nav::AlignmentResult& r = o.result;
  const double heading = yaw_to_heading(r.att.z());
  // In simulation: the error against the truth's body attitude at the window end.
  std::optional<Vec3> err;  // pitch, roll, heading errors [rad]
  if (!a.truth.empty()) {
    io::TruthCsvReader tr(a.truth);
    io::TruthRecord row;
    bool found = false;
    while (tr.next(row))
      if (std::abs(row.t - o.t_end) <= 0.5 * rd->header().dt) {
        found = true;
        break;
      }
    if (!found || !row.C_n_b)
      throw io::InputError(a.truth, 0, "",
                           fmt::format("no body attitude at the window end, t = {} s", o.t_end));
    const Vec3 at = m2a(*row.C_n_b);
    err = Vec3(wrap_pi(r.att.x() - at.x()), wrap_pi(r.att.y() - at.y()),
               wrap_pi(at.z() - r.att.z()));  // heading = −yaw
  }
  if (a.json) {
    json j;
    j["pitch_deg"] = deg(r.att.x());
    j["roll_deg"] = deg(r.att.y());
    j["heading_deg"] = deg(heading);
    j["yaw_deg"] = deg(r.att.z());
    j["sigma_pitch_deg"] = deg(r.sigma_att.x());
    j["sigma_roll_deg"] = deg(r.sigma_att.y());
    j["sigma_heading_deg"] = deg(r.sigma_att.z());
    j["gyro_bias_deg_per_h"] = {r.gyro_bias_p.x() / units::deg_per_h, r.gyro_bias_p.y() / units::deg_per_h,
                                r.gyro_bias_p.z() / units::deg_per_h};
    j["accel_bias_ug"] = {r.accel_bias_p.x() / units::ug, r.accel_bias_p.y() / units::ug,
                          r.accel_bias_p.z() / units::ug};
    j["window_end_s"] = o.t_end;
    if (err) {
      j["error_pitch_deg"] = deg(err->x());
      j["error_roll_deg"] = deg(err->y());
      j["error_heading_deg"] = deg(err->z());
    }
    j["fine_duration_s"] = r.duration;
    fmt::print("{}\n", j.dump(2));
    return;
  }
  fmt::print("alignment of {} over {} from {} (coarse {}), ending at t = {:.2f} s\n", a.imu, a.align.length,
             a.align.start, a.align.coarse, o.t_end);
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
  std::string imu, out, summary, truth, init = "align", frame = "enu", vertical = "hold", scheme;
  std::string output_rate = "1 Hz";
  SiteFlags site;
  AlignFlags align;
};

struct Stats {
  Vec3 max_abs_dv = Vec3::Zero();
  double max_horizontal = 0.0, final_horizontal = 0.0, max_att = 0.0;
  long compared = 0;
  void add(const Vec3& dpos, const Vec3& dv, double att) {
    max_abs_dv = max_abs_dv.cwiseMax(dv.cwiseAbs());
    final_horizontal = dpos.head<2>().norm();
    max_horizontal = std::max(max_horizontal, final_horizontal);
    max_att = std::max(max_att, att);
    ++compared;
  }
};

void run_navigate(const NavigateArgs& a) {
  auto rd = io::open_imu_log(a.imu);
  const io::ImuHeader& hd = rd->header();
  const double dt = hd.dt;
  const earth::Geodetic site = site_of(hd, a.site, a.imu);
  const double out_rate = flag_quantity("--output-rate", a.output_rate, io::Dimension::kFrequency);
  if (!(out_rate > 0.0)) throw io::InputError("command line", 0, "--output-rate", "must be > 0 Hz");
  if (a.init != "align" && a.init != "truth")
    throw io::InputError("command line", 0, "--init", "expected 'align' or 'truth'");
  if (a.frame != "enu" && a.frame != "ned")
    throw io::InputError("command line", 0, "--frame", "expected 'enu' or 'ned'");
  nav::StrapdownOptions so;
  so.samples_per_update = a.align.samples_per_update;
  if (a.vertical == "hold")
    so.vertical = nav::VerticalChannel::kHold;
  else if (a.vertical == "damped")
    so.vertical = nav::VerticalChannel::kDamped;
  else if (a.vertical == "free")
    so.vertical = nav::VerticalChannel::kFree;
  else
    throw io::InputError("command line", 0, "--vertical", "expected 'hold', 'damped' or 'free'");
  so.reference_height = site.h;

  // The gimbal attitude: from the encoder angles and the scheme's turntable, else fixed.
  const auto turntable = turntable_of(hd, a.scheme);

  std::unique_ptr<io::TruthCsvReader> truth;
  if (!a.truth.empty()) truth = std::make_unique<io::TruthCsvReader>(a.truth);
  io::TruthRecord tr;
  bool have_tr = truth && truth->next(tr);

  nav::NavState s0;
  s0.pos = site;
  std::int64_t consumed = 0;
  if (a.init == "align") {
    const AlignOutcome o = align_window(*rd, site, a.align, a.imu, turntable.get());
    s0 = o.state;
    s0.v_n.setZero();
    s0.pos = site;
    consumed = o.samples;
  } else {
    if (have_tr && (tr.C_n_p || tr.C_n_b)) {
      s0.q_n_p = m2q(tr.C_n_p ? *tr.C_n_p : *tr.C_n_b);  // C_b_p = I at t0 when only the body is given
      if (tr.v_n) s0.v_n = *tr.v_n;
      if (tr.pos) s0.pos = *tr.pos;
    } else if (hd.att0) {
      s0.q_n_p = m2q(a2m(*hd.att0));
      if (hd.vel0_n) s0.v_n = *hd.vel0_n;
    } else {
      throw io::InputError(a.imu, 0, "",
                           "--init truth needs a truth file (--truth) or an initial attitude in the header");
    }
    s0.index = 0;
  }
  const Mat3 C_n_b0 = s0.q_n_p.toRotationMatrix();  // reference attitude of a static base without truth
  nav::Strapdown sd(s0, dt, so);

  const bool with_errors = true;
  std::unique_ptr<io::NavCsvWriter> csv;
  if (!a.out.empty())
    csv = std::make_unique<io::NavCsvWriter>(
        a.out, a.frame == "ned" ? io::NavFrame::kNed : io::NavFrame::kEnu, with_errors);
  const std::int64_t decim = std::max<std::int64_t>(1, std::llround(1.0 / (out_rate * dt)));
  const std::int64_t check_every = std::max<std::int64_t>(1, std::llround(1.0 / dt));  // 1 Hz statistics
  const bool progress = isatty(fileno(stderr));
  Stats st;
  imu::ImuSample s;
  std::int64_t next_out = consumed, next_check = consumed;
  Mat3 C_b_p = Mat3::Identity();
  long last_pct = -1;
  auto compare = [&](double t, const nav::NavState& ns, const Mat3& C_b_p_now, io::NavRecord& rec) {
    rec.has_error = false;
    if (truth) {
      // Truth rows are compared at the first update within dt/2 of their time.
      while (have_tr && tr.t < t - 0.5 * dt) have_tr = truth->next(tr);
      if (!have_tr || std::abs(tr.t - t) > 0.5 * dt) return false;
    }
    const Mat3 C_n_b = nav::body_attitude(ns.q_n_p, C_b_p_now);
    if (truth) {
      if (tr.pos) rec.dpos_enu = nav::position_error_enu(ns.pos, *tr.pos);
      if (tr.v_n) rec.dv_n = ns.v_n - *tr.v_n;
      if (tr.C_n_p)
        rec.att_error = nav::misalignment(ns.q_n_p.toRotationMatrix(), *tr.C_n_p).norm();
      else if (tr.C_n_b)
        rec.att_error = nav::misalignment(C_n_b, *tr.C_n_b).norm();
    } else {
      rec.dpos_enu = nav::position_error_enu(ns.pos, site);
      rec.dv_n = ns.v_n;
      rec.att_error = nav::misalignment(C_n_b, C_n_b0).norm();
    }
    rec.has_error = true;
    return true;
  };
  // The first row is the initial state.
  if (csv) {
    io::NavRecord rec;
    compare(hd.t0 + static_cast<double>(consumed) * dt, sd.state(), C_b_p, rec);
    rec.t = hd.t0 + static_cast<double>(consumed) * dt;
    rec.pos = sd.state().pos;
    rec.v_n = sd.state().v_n;
    rec.att_b = m2a(nav::body_attitude(sd.state().q_n_p, C_b_p));
    csv->write(rec);
    next_out += decim;
  }
  while (rd->next(s)) {
    ++consumed;
    C_b_p = C_b_p_of(turntable.get(), s);
    if (!sd.push(s.dtheta, s.dv)) continue;
    const nav::NavState& ns = sd.state();
    const std::int64_t k = consumed;
    const bool out_now = csv && k >= next_out;
    const bool check_now = k >= next_check || truth;
    if (!out_now && !check_now) continue;
    const double t = hd.t0 + static_cast<double>(k) * dt;
    io::NavRecord rec;
    const bool compared = compare(t, ns, C_b_p, rec);
    if (compared && (k >= next_check || truth)) st.add(rec.dpos_enu, rec.dv_n, rec.att_error);
    if (k >= next_check) next_check += check_every;
    if (out_now) {
      rec.t = t;
      rec.pos = ns.pos;
      rec.v_n = ns.v_n;
      rec.att_b = m2a(nav::body_attitude(ns.q_n_p, C_b_p));
      csv->write(rec);
      next_out += decim;
    }
    if (progress && (k & 0xFFFF) == 0) {
      const long pct = static_cast<long>(t / 60.0);
      if (pct != last_pct) {
        std::fprintf(stderr, "\rnavigating: t = %.0f s", t);
        last_pct = pct;
      }
    }
  }
  if (progress) std::fprintf(stderr, "\r%40s\r", "");
  if (csv) csv->commit();
  const double duration = static_cast<double>(sd.state().index - s0.index) * dt;
  json j;
  j["max_abs_velocity_error_mps"] = {
      {"E", st.max_abs_dv.x()}, {"N", st.max_abs_dv.y()}, {"U", st.max_abs_dv.z()}};
  j["max_horizontal_position_error_m"] = st.max_horizontal;
  j["max_horizontal_position_error_nmi"] = st.max_horizontal / units::nmi;
  j["final_horizontal_position_error_m"] = st.final_horizontal;
  j["max_attitude_error_arcsec"] = st.max_att / units::arcsec;
  j["duration_s"] = duration;
  j["reference"] = truth ? "truth file" : "static start (position, zero velocity, initial attitude)";
  j["init"] = a.init;
  j["samples_per_update"] = so.samples_per_update;
  j["vertical_channel"] = a.vertical;
  j["comparisons"] = st.compared;
  const nav::NavState& fs = sd.state();
  j["final"] = {{"lat_deg", deg(fs.pos.lat)}, {"lon_deg", deg(fs.pos.lon)}, {"h_m", fs.pos.h},
                {"vE_mps", fs.v_n.x()},       {"vN_mps", fs.v_n.y()},       {"vU_mps", fs.v_n.z()}};
  if (!a.summary.empty()) io::write_file_atomically(a.summary, j.dump(2) + "\n");
  fmt::print(
      "navigated {:.1f} s: max horizontal position error {:.3f} m ({:.4f} nmi), final {:.3f} m, "
      "max |dv| E {:.4f} N {:.4f} U {:.4f} m/s, max attitude error {:.3f} arcsec ({})\n",
      duration, st.max_horizontal, st.max_horizontal / units::nmi, st.final_horizontal, st.max_abs_dv.x(),
      st.max_abs_dv.y(), st.max_abs_dv.z(), st.max_att / units::arcsec,
      truth ? "against the truth" : "against the static start");
}

}  // namespace

void register_navigate(CLI::App& app) {
  static AlignArgs aa;
  CLI::App* al =
      app.add_subcommand("align", "Initial alignment of an IMU log (coarse, then Kalman fine alignment)");
  al->add_option("imu", aa.imu, "IMU log (PSINS .imu, rinskit .csv or .bin)")->required();
  add_site_flags(al, aa.site);
  add_align_flags(al, aa.align, false);
  al->add_flag("--json", aa.json, "print the result as JSON");
  al->add_option("--truth", aa.truth, "truth CSV (simulation): report the error at the window end");
  al->add_option("--scheme", aa.scheme,
                 "scheme whose turntable maps encoder angles to C_b_p (if the log has them)");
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
                 "initial attitude: 'align' (default, from the first --align-length) or 'truth'");
  nv->add_option("--frame", na.frame, "axes of the CSV velocity and errors: 'enu' (default) or 'ned'");
  nv->add_option("--vertical", na.vertical, "vertical channel: 'hold' (default), 'damped' or 'free'");
  nv->add_option("--scheme", na.scheme,
                 "scheme whose turntable maps encoder angles to C_b_p (if the log has them)");
  add_site_flags(nv, na.site);
  add_align_flags(nv, na.align, true);
  on_run(nv, [] { run_navigate(na); });
}

}  // namespace rinskit::cli
