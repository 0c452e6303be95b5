#include "rinskit/pipeline/log_navigation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"

namespace rinskit::pipeline {

void LogNavigationOptions::validate() const {
  const char* where = "navigation options";
  if (init != "align" && init != "truth")
    throw io::InputError(where, 0, "init", fmt::format("expected 'align' or 'truth', got '{}'", init));
  if (!(output_interval > 0.0) || !std::isfinite(output_interval))
    throw io::InputError(where, 0, "output_interval", "must be > 0 s");
  align.validate();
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

LogNavigationResult navigate_log(io::ImuReader& rd, const std::string& origin, const earth::Geodetic& site,
                                 const GimbalAttitude& gimbal, io::TruthCsvReader* truth,
                                 const LogNavigationOptions& o, const EpochSink& sink, const ProgressFn& progress) {
  o.validate();
  const io::ImuHeader& hd = rd.header();
  const double dt = hd.dt;
  nav::StrapdownOptions so;
  so.samples_per_update = o.align.samples_per_update;
  so.vertical = o.vertical;
  so.reference_height = site.h;

  io::TruthRecord tr;
  bool have_tr = truth && truth->next(tr);

  LogNavigationResult res;
  res.init = o.init;
  res.against_truth = truth != nullptr;
  res.samples_per_update = so.samples_per_update;
  res.vertical = o.vertical;
  nav::NavState s0;
  s0.pos = site;
  std::int64_t consumed = 0;
  // The gimbal attitude at the epoch of the initial state: at the end of the alignment window,
  // or before the first record.
  Mat3 C_b_p = gimbal.at_zero();
  // Samples a shortened alignment window read beyond its end: navigated first.
  std::vector<imu::ImuSample> replay;
  if (o.init == "align") {
    WindowAlignment a = align_window(rd, site, o.align, gimbal, origin, progress);
    replay = std::move(a.unread);
    a.unread.clear();
    s0 = a.state;
    s0.v_n.setZero();
    s0.pos = site;
    consumed = a.samples;
    C_b_p = a.C_b_p_end;
    res.alignment = std::move(a);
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
  nav::Strapdown sd(s0, dt, so);

  const std::int64_t decim = std::max<std::int64_t>(1, std::llround(o.output_interval / dt));
  const std::int64_t check_every = std::max<std::int64_t>(1, std::llround(1.0 / dt));  // 1 Hz statistics
  std::int64_t next_out = consumed, next_check = consumed;
  auto compare = [&](NavEpoch& e) {
    e.has_error = false;
    const double t = e.t;
    if (truth) {
      // Truth rows are compared at the first update within dt/2 of their time.
      while (have_tr && tr.t < t - 0.5 * dt) have_tr = truth->next(tr);
      if (!have_tr || std::abs(tr.t - t) > 0.5 * dt) return false;
      e.dpos_enu = tr.pos ? nav::position_error_enu(e.state.pos, *tr.pos) : Vec3::Zero();
      e.dv_n = tr.v_n ? Vec3(e.state.v_n - *tr.v_n) : Vec3::Zero();
      if (tr.C_n_p)
        e.phi = nav::misalignment(e.state.q_n_p.toRotationMatrix(), *tr.C_n_p);
      else if (tr.C_n_b)
        e.phi = nav::misalignment(e.C_n_b(), *tr.C_n_b);
      else
        e.phi.setZero();
    } else {
      e.dpos_enu = nav::position_error_enu(e.state.pos, site);
      e.dv_n = e.state.v_n;
      e.phi = nav::misalignment(e.C_n_b(), C_n_b0);
    }
    e.has_error = true;
    return true;
  };
  // The first epoch is the initial state.
  if (sink) {
    NavEpoch e;
    e.t = hd.t0 + static_cast<double>(consumed) * dt;
    e.state = sd.state();
    e.C_b_p = C_b_p;
    compare(e);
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
  while (next(s)) {
    ++consumed;
    C_b_p = gimbal.at(s);
    if (progress && (consumed & 0xFFFF) == 0 && !progress(consumed, 0)) throw Cancelled();
    if (!sd.push(s.dtheta, s.dv)) continue;
    const std::int64_t k = consumed;
    const bool out_now = sink && k >= next_out;
    const bool check_now = k >= next_check || truth;
    if (!out_now && !check_now) continue;
    NavEpoch e;
    e.t = hd.t0 + static_cast<double>(k) * dt;
    e.state = sd.state();
    e.C_b_p = C_b_p;
    const bool compared = compare(e);
    if (compared && check_now) res.stats.add(e.dpos_enu, e.dv_n, e.phi);
    if (k >= next_check) next_check += check_every;
    if (out_now) {
      sink(e);
      next_out += decim;
    }
  }
  res.duration = static_cast<double>(sd.state().index - s0.index) * dt;
  res.final_state = sd.state();
  return res;
}

}  // namespace rinskit::pipeline
