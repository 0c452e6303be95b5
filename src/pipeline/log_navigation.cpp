#include "rinskit/pipeline/log_navigation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/aid/motion_alignment.hpp"
#include "rinskit/io/gnss_file.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {

void LogNavigationOptions::validate() const {
  const char* where = "navigation options";
  if (init != "align" && init != "truth" && init != "gnss")
    throw io::InputError(where, 0, "init", fmt::format("expected 'align', 'truth' or 'gnss', got '{}'", init));
  if (init == "gnss" && !aiding.has_gnss())
    throw io::InputError(where, 0, "init", "an alignment on the move ('gnss') needs GNSS fixes (--gnss)");
  if (!(output_interval > 0.0) || !std::isfinite(output_interval))
    throw io::InputError(where, 0, "output_interval", "must be > 0 s");
  if (init == "gnss") {  // the window only (no coarse part)
    if (!(align.start >= 0.0) || !std::isfinite(align.start))
      throw io::InputError("alignment options", 0, "start", "must be >= 0 s");
    if (!(align.length > 0.0) || !std::isfinite(align.length))
      throw io::InputError("alignment options", 0, "length", "must be > 0 s");
  } else {
    align.validate();
  }
  if (gravity && (!std::isfinite(*gravity) || *gravity < 9.7 || *gravity > 9.9))
    throw io::InputError(where, 0, "gravity", fmt::format("expected 9.7 to 9.9 m/s^2, got {}", *gravity));
  const LogAidingOptions& a = aiding;
  auto positive = [&](double v, const char* field, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v)) throw io::InputError(where, 0, field, fmt::format("must be > 0 {}", unit));
  };
  positive(a.gnss_position_noise, "gnss_position_noise", "m");
  positive(a.gnss_velocity_noise, "gnss_velocity_noise", "m/s");
  positive(a.velocity_log_noise, "velocity_log_noise", "m/s");
  positive(a.filter_interval, "filter_interval", "s");
  positive(a.zero_velocity_noise, "zero_velocity_noise", "m/s");
  if (!a.zero_velocity.empty() && a.damping)
    throw io::InputError(where, 0, "zero_velocity", "zero-velocity updates need the filter, not the damping");
  if (a.damping && a.velocity_log.empty() && !a.has_gnss())
    throw io::InputError(where, 0, "damping", "the damping needs a reference velocity: a velocity log or GNSS fixes");
  if (a.damping && a.smooth) throw io::InputError(where, 0, "smooth", "the smoother needs the filter, not the damping");
  if (a.velocity_log_states && a.velocity_log.empty())
    throw io::InputError(where, 0, "velocity_log_states", "the velocity log's states need a velocity log");
  if (a.smooth && !a.active()) throw io::InputError(where, 0, "smooth", "the smoother needs GNSS fixes or a velocity log");
}

void apply_aiding_request(const nlohmann::ordered_json& j, const std::string& origin, LogNavigationOptions* o) {
  if (!j.is_object()) throw io::InputError(origin, 0, "", "the aiding request must be a JSON object");
  static const char* const kKeys[] = {"gnss",          "gnss_position_noise_m", "gnss_velocity_noise_mps",
                                      "velocity_log",  "velocity_log_noise_mps", "velocity_log_states",
                                      "sensor_matrices", "damping",            "damping_ratio",
                                      "smooth",        "filter_interval_s",     "noise_model",
                                      "vertical",      "gravity_m_s2",          "zero_velocity_s",
                                      "zero_velocity_noise_mps"};
  for (const auto& [k, v] : j.items()) {
    bool known = false;
    for (const char* key : kKeys) known = known || k == key;
    if (!known) throw io::InputError(origin, 0, k, "unknown key of an aided navigation");
  }
  auto text = [&](const char* k) -> std::string {
    if (!j.contains(k)) return {};
    if (!j[k].is_string()) throw io::InputError(origin, 0, k, "expected text");
    return j[k].get<std::string>();
  };
  auto number = [&](const char* k, double* out) {
    if (!j.contains(k)) return;
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
      throw io::InputError(origin, 0, k, "expected a finite number");
    *out = j[k].get<double>();
  };
  auto flag = [&](const char* k, bool* out) {
    if (!j.contains(k)) return;
    if (!j[k].is_boolean()) throw io::InputError(origin, 0, k, "expected true or false");
    *out = j[k].get<bool>();
  };
  LogAidingOptions& a = o->aiding;
  a.gnss = text("gnss");
  a.velocity_log = text("velocity_log");
  number("gnss_position_noise_m", &a.gnss_position_noise);
  number("gnss_velocity_noise_mps", &a.gnss_velocity_noise);
  number("velocity_log_noise_mps", &a.velocity_log_noise);
  flag("velocity_log_states", &a.velocity_log_states);
  flag("sensor_matrices", &a.sensor_matrices);
  flag("damping", &a.damping);
  number("damping_ratio", &a.damping_options.damping_ratio);
  if (!(a.damping_options.damping_ratio > 0.0) || a.damping_options.damping_ratio > 2.0)
    throw io::InputError(origin, 0, "damping_ratio", "expected a damping ratio in (0, 2]");
  flag("smooth", &a.smooth);
  number("filter_interval_s", &a.filter_interval);
  if (const std::string nm = text("noise_model"); !nm.empty()) a.noise = calib::filter_noise_of(io::load_error_model(nm));
  number("zero_velocity_noise_mps", &a.zero_velocity_noise);
  if (j.contains("zero_velocity_s")) {
    const auto& z = j["zero_velocity_s"];
    a.zero_velocity.clear();
    if (!z.is_array()) throw io::InputError(origin, 0, "zero_velocity_s", "expected [[start, end], ...] in s");
    for (const auto& iv : z) {
      if (!iv.is_array() || iv.size() != 2 || !iv[0].is_number() || !iv[1].is_number() ||
          !(iv[1].get<double>() > iv[0].get<double>()))
        throw io::InputError(origin, 0, "zero_velocity_s", "expected [[start, end], ...] in s, each ending after it starts");
      a.zero_velocity.emplace_back(iv[0].get<double>(), iv[1].get<double>());
    }
  }
  const std::string v = text("vertical");
  o->vertical = parse_vertical_channel(v.empty() ? (a.gnss.empty() ? "hold" : "free") : v);
  if (j.contains("gravity_m_s2")) {
    double g = 0.0;
    number("gravity_m_s2", &g);
    o->gravity = g;
  }
}

nav::VerticalChannel parse_vertical_channel(const std::string& name) {
  if (name == "hold") return nav::VerticalChannel::kHold;
  if (name == "damped") return nav::VerticalChannel::kDamped;
  if (name == "free") return nav::VerticalChannel::kFree;
  throw io::InputError("navigation options", 0, "vertical",
                       fmt::format("expected 'hold', 'damped' or 'free', got '{}'", name));
}

const char* vertical_channel_name(nav::VerticalChannel v) {
  switch (v) {
    case nav::VerticalChannel::kDamped: return "damped";
    case nav::VerticalChannel::kFree: return "free";
    case nav::VerticalChannel::kHold: break;
  }
  return "hold";
}

namespace {
// The errors of an epoch against a truth row (nullptr: none at this time) or, without a truth
// file, against the static start.
bool fill_errors(NavEpoch& e, bool against_truth, const io::TruthRecord* tr, const earth::Geodetic& site,
                 const Mat3& C_n_b0) {
  e.has_error = false;
  if (against_truth) {
    if (!tr) return false;
    e.dpos_enu = tr->pos ? nav::position_error_enu(e.state.pos, *tr->pos) : Vec3::Zero();
    e.dv_n = tr->v_n ? Vec3(e.state.v_n - *tr->v_n) : Vec3::Zero();
    if (tr->C_n_p)
      e.phi = nav::misalignment(e.state.q_n_p.toRotationMatrix(), *tr->C_n_p);
    else if (tr->C_n_b)
      e.phi = nav::misalignment(e.C_n_b(), *tr->C_n_b);
    else
      e.phi.setZero();
  } else {
    e.dpos_enu = nav::position_error_enu(e.state.pos, site);
    e.dv_n = e.state.v_n;
    e.phi = nav::misalignment(e.C_n_b(), C_n_b0);
  }
  e.has_error = true;
  return true;
}

// Every fix of a file, checked before any navigation (time order, values, the record's start).
std::vector<traj::GnssFix> read_fixes(const std::string& path, double t0, double t_end, Vec3* lever,
                                      bool* has_velocity) {
  io::GnssReader rd(path, t0, t_end);
  *lever = rd.lever_arm_b();
  *has_velocity = rd.has_velocity();
  std::vector<traj::GnssFix> v;
  traj::GnssFix f;
  while (rd.next(&f)) v.push_back(f);
  if (v.empty()) throw io::InputError(path, 0, "", "the GNSS file has no fix");
  return v;
}

struct LogVelocity {
  double t;
  Vec3 v_b;
};
std::vector<LogVelocity> read_velocity_log(const std::string& path, double t0, double t_end) {
  io::VelocityLogReader rd(path, t0, t_end);
  std::vector<LogVelocity> v;
  LogVelocity x;
  while (rd.next(&x.t, &x.v_b)) v.push_back(x);
  if (v.empty()) throw io::InputError(path, 0, "", "the velocity log has no sample");
  return v;
}
}  // namespace

LogNavigationResult navigate_log(io::ImuReader& rd, const std::string& origin, const earth::Geodetic& site,
                                 const GimbalAttitude& gimbal, io::TruthCsvReader* truth,
                                 const LogNavigationOptions& o, const EpochSink& sink, const ProgressFn& progress) {
  o.validate();
  const io::ImuHeader& hd = rd.header();
  const double dt = hd.dt;
  const LogAidingOptions& ao = o.aiding;
  // The aids are read whole and checked before any work.
  std::vector<traj::GnssFix> fixes;
  Vec3 lever = Vec3::Zero();
  bool fix_velocity = false;
  // The record's end, when its format says it (a binary log): an aid past it is an error now.
  const std::optional<std::int64_t> n_records = rd.records();
  const double t_last = n_records ? hd.t0 + static_cast<double>(*n_records) * dt + 0.5 * dt
                                  : std::numeric_limits<double>::infinity();
  const std::string gnss_name = ao.gnss.empty() ? std::string("the GNSS fixes in memory") : ao.gnss;
  if (!ao.gnss.empty()) {
    fixes = read_fixes(ao.gnss, hd.t0, t_last, &lever, &fix_velocity);
  } else if (!ao.gnss_fixes.empty()) {
    fixes = ao.gnss_fixes;
    lever = ao.gnss_lever_arm_b;
    fix_velocity = true;
  }
  // The antenna's lever arm is in the body frame: its position needs C_n_b = C_n_p·C_b_pᵀ, so
  // the gimbal angles when the IMU turns on a turntable.
  if (!lever.isZero(0.0) && !hd.scheme.empty() && !hd.has_gimbal)
    throw io::InputError(origin, 0, "",
                         fmt::format("the log names the scheme '{}' but carries no encoder angles, so the body "
                                     "attitude the GNSS lever arm ({}) needs is unknown: give a log with the "
                                     "inner and outer angles",
                                     hd.scheme, gnss_name));
  std::vector<LogVelocity> log_v;
  if (!ao.velocity_log.empty()) log_v = read_velocity_log(ao.velocity_log, hd.t0, t_last);

  nav::StrapdownOptions so;
  so.samples_per_update = o.align.samples_per_update;
  so.vertical = o.vertical;
  so.reference_height = site.h;
  if (o.gravity) so.gravity_offset = *o.gravity - earth::normal_gravity(site.lat, site.h);

  io::TruthRecord tr;
  bool have_tr = truth && truth->next(tr);

  LogNavigationResult res;
  res.init = o.init;
  res.against_truth = truth != nullptr;
  res.samples_per_update = so.samples_per_update;
  res.vertical = o.vertical;
  res.gravity = earth::normal_gravity(site.lat, site.h) + so.gravity_offset;
  nav::NavState s0;
  s0.pos = site;
  std::int64_t consumed = 0;
  // The gimbal attitude at the epoch of the initial state: at the end of the alignment window,
  // or before the first record.
  Mat3 C_b_p = gimbal.at_zero();
  // Samples a shortened alignment window read beyond its end: navigated first.
  std::vector<imu::ImuSample> replay;
  if (o.init == "align") {
    AlignWindowOptions aw = o.align;
    aw.gravity_offset = so.gravity_offset;
    WindowAlignment a = align_window(rd, site, aw, gimbal, origin, progress);
    replay = std::move(a.unread);
    a.unread.clear();
    s0 = a.state;
    s0.v_n.setZero();
    s0.pos = site;
    consumed = a.samples;
    C_b_p = a.C_b_p_end;
    res.alignment = std::move(a);
  } else if (o.init == "gnss") {
    // On the move: the fixes' velocities against the IMU over the window (docs/aiding.md).
    if (!fix_velocity)
      throw io::InputError(gnss_name, 0, "", "an alignment on the move needs the fixes' velocities (v_E, v_N, v_U)");
    aid::InMotionAligner al(dt);
    const double t_begin = hd.t0 + o.align.start, t_end = t_begin + o.align.length;
    std::size_t fi = 0;
    imu::ImuSample x;
    bool any = false;
    while (rd.next(x)) {
      ++consumed;
      any = true;
      const double t = hd.t0 + static_cast<double>(consumed) * dt;
      al.push(x.dtheta, x.dv);
      C_b_p = gimbal.at(x);
      while (fi < fixes.size() && fixes[fi].t <= t + 0.5 * dt) {
        if (fixes[fi].t >= t_begin - 0.5 * dt) {
          al.add_fix(fixes[fi].v_n, fixes[fi].position);
          s0.v_n = fixes[fi].v_n;
          s0.pos = fixes[fi].position;
        }
        ++fi;
      }
      if (progress && (consumed & 0xFFFF) == 0 && !progress(consumed, 0)) throw Cancelled();
      if (t >= t_end - 0.5 * dt) break;
    }
    if (!any || hd.t0 + static_cast<double>(consumed) * dt < t_end - 0.5 * dt)
      throw io::InputError(origin, 0, "", "the log ends inside the alignment window");
    if (al.pairs() < 11)
      throw io::InputError(gnss_name, 0, "", fmt::format("the alignment window {} s to {} s holds {} fixes: at least 11 "
                                                       "are needed for an alignment on the move", t_begin, t_end,
                                                       al.pairs()));
    const Vec3 sv = al.singular_values(), sg = al.sigma();
    if (!(sg.z() <= 1.0 * units::deg))
      throw io::InputError("alignment options", 0, "start",
                           fmt::format("the fixes' velocities between {} s and {} s give the heading to {:.2f} deg "
                                       "(1 sigma) only: the vehicle hardly accelerates or turns there; move the window "
                                       "to a manoeuvre or lengthen it",
                                       t_begin, t_end, sg.z() / units::deg));
    s0.q_n_p = m2q(al.C_n_p());
    s0.index = consumed;
    // The fix is the antenna's: the reference point is C_n_b·l below it.
    s0.pos = nav::offset_enu(s0.pos, -(nav::body_attitude(s0.q_n_p, C_b_p) * lever));
    MotionAlignmentSummary ma;
    ma.t_start = t_begin;
    ma.t_end = t_end;
    ma.pairs = al.pairs();
    ma.conditioning = sv(1) / sv(0);
    ma.sigma = sg;
    ma.residual = al.residual();
    ma.att = m2a(nav::body_attitude(s0.q_n_p, C_b_p));
    res.motion_alignment = ma;
  } else {
    if (have_tr && (tr.C_n_p || tr.C_n_b)) {
      // A truth that gives only the body attitude: the IMU's is C_n_b·C_b_p at the start.
      s0.q_n_p = m2q(tr.C_n_p ? *tr.C_n_p : Mat3(*tr.C_n_b * C_b_p));
      if (tr.v_n) s0.v_n = *tr.v_n;
      if (tr.pos) s0.pos = *tr.pos;
    } else if (hd.att0) {
      s0.q_n_p = m2q(Mat3(a2m(*hd.att0) * C_b_p));  // att0 is the body attitude
      if (hd.vel0_n) s0.v_n = *hd.vel0_n;
    } else {
      throw io::InputError(origin, 0, "",
                           "--init truth needs a truth file (--truth) or an initial attitude in the header");
    }
    s0.index = 0;
  }
  // Without a truth, the reference is a static base: the body attitude at the start (not the
  // IMU's, which turns with the gimbals).
  const Mat3 C_n_b0 = nav::body_attitude(s0.q_n_p, C_b_p);
  const double t_start = hd.t0 + static_cast<double>(consumed) * dt;

  // The navigator: the strapdown alone, or aided.
  std::optional<nav::Strapdown> sd;
  std::optional<aid::AidedNavigator> an;
  const bool aided = ao.active();
  if (aided) {
    aid::AidedOptions a;
    a.filter = !ao.damping;
    a.damping = ao.damping;
    a.damping_options = ao.damping_options;
    a.states.sensor_matrices = ao.sensor_matrices;
    a.states.velocity_log = ao.velocity_log_states;
    a.noise = ao.noise;
    a.initial = ao.initial;
    // The attitude's prior: the alignment's own covariance, or, from a truth (a reference
    // system), a few arcseconds: a prior much wider than the start's real error would let the
    // fixes' noise move the heading by that much while it is unobservable (at rest).
    if (res.alignment)
      for (int i = 0; i < 3; ++i)
        a.initial.attitude(i) = std::max(1e-7, std::sqrt(res.alignment->result.P_phi(i, i)));
    else if (res.motion_alignment)  // the fit's 1σ, widened for the pairs' correlation, floored
      a.initial.attitude = (3.0 * res.motion_alignment->sigma).cwiseMax(Vec3(20.0, 20.0, 180.0) * units::arcsec);
    else
      a.initial.attitude = Vec3(5.0, 5.0, 30.0) * (M_PI / 180.0 / 3600.0);
    a.interval = ao.filter_interval;
    a.record_for_smoother = ao.smooth;
    a.strapdown = so;
    an.emplace(s0, t_start, dt, C_b_p, a);
    res.aiding.emplace();
    res.aiding->damping = ao.damping;
    res.aiding->smoothed = ao.smooth;
    res.aiding->states = an->filter().layout().names();
  } else {
    sd.emplace(s0, dt, so);
  }
  auto state = [&]() -> const nav::NavState& { return aided ? an->state() : sd->state(); };
  const double T = dt * so.samples_per_update;

  const std::int64_t decim = std::max<std::int64_t>(1, std::llround(o.output_interval / dt));
  const std::int64_t check_every = std::max<std::int64_t>(1, std::llround(1.0 / dt));  // 1 Hz statistics
  std::int64_t next_out = consumed, next_check = consumed;
  // The truth row at time t, if the file has one within dt/2 (rows are read in order).
  auto truth_at = [&](double t) -> const io::TruthRecord* {
    if (!truth) return nullptr;
    while (have_tr && tr.t < t - 0.5 * dt) have_tr = truth->next(tr);
    if (!have_tr || std::abs(tr.t - t) > 0.5 * dt) return nullptr;
    return &tr;
  };
  ErrorStatistics& forward_stats = ao.smooth ? res.aiding->forward : res.stats;
  const bool stream_out = sink && !ao.smooth;
  // With the smoother: the truth at each of its epochs, for the comparison after the backward pass.
  // and the gimbal attitude (the body attitude of a smoothed epoch is C_n_p·C_b_pᵀ).
  std::vector<std::optional<io::TruthRecord>> epoch_truth;
  std::vector<Mat3> epoch_gimbal;
  auto note_epochs = [&](double t) {
    if (!ao.smooth) return;
    while (epoch_truth.size() < an->recorded_epochs()) {
      const io::TruthRecord* r = truth_at(t);
      epoch_truth.push_back(r ? std::optional<io::TruthRecord>(*r) : std::nullopt);
      epoch_gimbal.push_back(C_b_p);
    }
  };
  auto make_epoch = [&](double t) {
    NavEpoch e;
    e.t = t;
    e.state = state();
    e.C_b_p = C_b_p;
    if (aided && !ao.damping) e.sigma = an->sigma();
    return e;
  };
  note_epochs(t_start);
  // The first epoch is the initial state.
  if (stream_out) {
    NavEpoch e = make_epoch(t_start);
    fill_errors(e, truth != nullptr, truth_at(e.t), site, C_n_b0);
    sink(e);
    next_out += decim;
  }
  imu::ImuSample s;
  size_t replayed = 0;
  auto next = [&](imu::ImuSample& x) {
    if (replayed < replay.size()) {
      x = replay[replayed++];
      return true;
    }
    return rd.next(x);
  };
  std::size_t next_fix = 0, next_log = 0;
  // Fixes and log samples before the navigation's start are not used.
  while (next_fix < fixes.size() && fixes[next_fix].t < t_start - 0.5 * T) ++next_fix;
  if (aided)
    for (std::size_t i = next_fix; i + 1 < fixes.size(); ++i)
      if (const double gap = fixes[i + 1].t - fixes[i].t; gap > res.aiding->longest_gnss_gap) {
        res.aiding->longest_gnss_gap = gap;
        res.aiding->longest_gnss_gap_start = fixes[i].t;
      }
  while (next_log < log_v.size() && log_v[next_log].t < t_start - 0.5 * T) ++next_log;
  const bool hold = o.vertical == nav::VerticalChannel::kHold;
  double next_zupt = -std::numeric_limits<double>::infinity();
  while (next(s)) {
    ++consumed;
    C_b_p = gimbal.at(s);
    if (progress && (consumed & 0xFFFF) == 0 && !progress(consumed, 0)) throw Cancelled();
    const bool updated = aided ? an->push(s.dtheta, s.dv, C_b_p) : sd->push(s.dtheta, s.dv);
    if (!updated) continue;
    const std::int64_t k = consumed;
    const double t = hd.t0 + static_cast<double>(k) * dt;
    if (aided) {
      // The aids due now (within half an update).
      while (next_fix < fixes.size() && fixes[next_fix].t <= t + 0.5 * T) {
        const traj::GnssFix& f = fixes[next_fix++];
        ++res.aiding->gnss_fixes;
        if (ao.damping) {
          if (log_v.empty() && fix_velocity) an->set_reference_velocity(f.v_n);
          continue;
        }
        aid::GnssObservation g;
        g.t = f.t;
        g.position = f.position;
        if (fix_velocity) g.v_n = f.v_n;
        g.lever_arm_b = lever;
        g.position_sigma = ao.gnss_position_noise;
        g.velocity_sigma = ao.gnss_velocity_noise;
        an->gnss(g);
      }
      while (next_log < log_v.size() && log_v[next_log].t <= t + 0.5 * T) {
        const LogVelocity& lv = log_v[next_log++];
        ++res.aiding->velocity_log_samples;
        if (ao.damping) {
          an->set_reference_velocity(an->velocity_log_in_n(lv.v_b));
          continue;
        }
        an->velocity_log(lv.t, lv.v_b, ao.velocity_log_noise);
        // A held vertical channel without fixes: the filter is told so (height and v_U known).
        if (hold && fixes.empty())
          an->vertical_reference(site.h, ao.vertical_reference_height, ao.vertical_reference_velocity);
      }
      // Zero-velocity updates once per filter interval inside the given rests.
      if (!ao.zero_velocity.empty() && t >= next_zupt - 0.5 * T) {
        for (const auto& [z0, z1] : ao.zero_velocity)
          if (t >= z0 && t < z1) {
            an->zero_velocity(ao.zero_velocity_noise);
            ++res.aiding->zero_velocity_updates;
            break;
          }
        next_zupt = t + ao.filter_interval;
      }
      note_epochs(t);
    }
    const bool out_now = stream_out && k >= next_out;
    const bool check_now = k >= next_check || truth;
    if (!out_now && !check_now) continue;
    NavEpoch e = make_epoch(t);
    const bool compared = fill_errors(e, truth != nullptr, truth_at(t), site, C_n_b0);
    if (compared && check_now) forward_stats.add(e.dpos_enu, e.dv_n, e.phi);
    if (k >= next_check) next_check += check_every;
    if (out_now) {
      sink(e);
      next_out += decim;
    }
  }
  res.duration = static_cast<double>(state().index - s0.index) * dt;
  res.final_state = state();
  if (aided) {
    LogAidingSummary& sm = *res.aiding;
    sm.updates = an->updates();
    sm.rejected = an->rejected();
    sm.sensors = an->sensors();
    sm.sigma = an->sigma();
    const filter::LayoutVec& c = an->compensation();
    const filter::LayoutMat& P = an->filter().P();
    for (int i = 0; i < c.size(); ++i) {
      sm.state_estimate.push_back(c(i));
      sm.state_sigma.push_back(std::sqrt(std::max(0.0, P(i, i))));
    }
    for (int i = 0; i < c.size(); ++i)
      for (int k = 0; k < c.size(); ++k) sm.state_covariance.push_back(P(i, k));
    if (ao.smooth) {
      sm.smoother_epochs = an->recorded_epochs();
      sm.smoother_bytes_per_epoch = an->bytes_per_epoch();
      const std::vector<aid::SmoothedEpoch> sm_epochs = an->smooth();
      double next_t = -1e300;
      for (std::size_t i = 0; i < sm_epochs.size(); ++i) {
        const aid::SmoothedEpoch& se = sm_epochs[i];
        NavEpoch e;
        e.t = se.t;
        e.state = se.state;
        e.sigma = se.sigma;
        e.C_b_p = i < epoch_gimbal.size() ? epoch_gimbal[i] : C_b_p;
        const io::TruthRecord* r = i < epoch_truth.size() && epoch_truth[i] ? &*epoch_truth[i] : nullptr;
        if (fill_errors(e, truth != nullptr, r, site, C_n_b0)) res.stats.add(e.dpos_enu, e.dv_n, e.phi);
        if (sink && se.t >= next_t - 0.5 * dt) {
          sink(e);
          next_t = se.t + o.output_interval;
        }
      }
      sm.sensors = sm_epochs.back().sensors;
    }
  }
  return res;
}

}  // namespace rinskit::pipeline
