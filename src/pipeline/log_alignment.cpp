#include "rinskit/pipeline/log_alignment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {

GimbalAttitude::GimbalAttitude(const rotation::Scheme& scheme)
    : tt_(std::make_shared<const rotation::TurntableMotion>(scheme)) {}

GimbalAttitude GimbalAttitude::of_log(const io::ImuHeader& header, const std::string& scheme_name) {
  const std::string scheme = !scheme_name.empty() ? scheme_name : header.scheme;
  if (!header.has_gimbal || scheme.empty()) return GimbalAttitude();
  return GimbalAttitude(io::load_scheme(scheme));
}

Mat3 GimbalAttitude::at(const imu::ImuSample& s) const {
  if (tt_ && s.has_gimbal()) return tt_->C_b_p(s.inner, s.outer);
  return Mat3::Identity();
}

Mat3 GimbalAttitude::at_zero() const { return tt_ ? tt_->C_b_p(0.0, 0.0) : Mat3::Identity(); }

void AlignWindowOptions::validate() const {
  const char* where = "alignment options";
  if (!(start >= 0.0) || !std::isfinite(start)) throw io::InputError(where, 0, "start", "must be >= 0 s");
  if (!(coarse > 0.0) || !std::isfinite(coarse)) throw io::InputError(where, 0, "coarse", "must be > 0 s");
  if (!(length >= coarse) || !std::isfinite(length))
    throw io::InputError(where, 0, "length", "the window must be > 0 and at least as long as the coarse part");
  if (samples_per_update < 1 || samples_per_update > 4)
    throw io::InputError(where, 0, "samples_per_update", fmt::format("expected 1 to 4, got {}", samples_per_update));
  if (const std::string r = rest.invalid_reason(); !r.empty()) throw io::InputError(where, 0, "rest", r);
}

WindowAlignment align_window(io::ImuReader& rd, const earth::Geodetic& site, const AlignWindowOptions& f,
                             const GimbalAttitude& gimbal, const std::string& path, const ProgressFn& progress) {
  f.validate();
  const auto check = [&](std::int64_t done) {
    if (progress && (done & 0xFFFF) == 0 && !progress(done, 0)) throw Cancelled();
  };
  const double dt = rd.header().dt;
  const std::int64_t skip = std::llround(f.start / dt);
  const std::int64_t n_coarse = std::max<std::int64_t>(1, std::llround(f.coarse / dt));
  const std::int64_t n_total = std::max(n_coarse, static_cast<std::int64_t>(std::llround(f.length / dt)));
  imu::ImuSample s;
  WindowAlignment out;
  // Gimbal attitude at the start of the current sample: the previous record's, or zero angles.
  Mat3 C_b_p_prev = gimbal.at_zero();
  for (std::int64_t k = 0; k < skip; ++k) {
    if (!rd.next(s))
      throw io::InputError(path, 0, "", fmt::format("the log ends before the window start ({} s)", f.start));
    C_b_p_prev = gimbal.at(s);
    check(++out.samples);
  }
  const Mat3 C_b_p_window_start = C_b_p_prev;
  // The whole window is read first: without encoder angles it must rest, which is known only
  // once its samples are seen.
  std::vector<imu::ImuSample> win;
  win.reserve(static_cast<size_t>(n_total));
  while (static_cast<std::int64_t>(win.size()) < n_total && rd.next(s)) {
    win.push_back(s);
    check(out.samples + static_cast<std::int64_t>(win.size()));
  }
  if (static_cast<std::int64_t>(win.size()) < n_coarse)
    throw io::InputError(path, 0, "", "the log ends inside the coarse-alignment window");
  const std::int64_t n_read = static_cast<std::int64_t>(win.size());
  std::int64_t n_use = n_read;
  if (!rd.header().has_gimbal) {
    // Times from the log's first sample, as the window's flags give them.
    const double t_start = static_cast<double>(skip) * dt;
    imu::RestDetector det(dt, f.rest);
    for (std::int64_t k = 0; k < n_read; ++k) {
      imu::ImuSample x = win[static_cast<size_t>(k)];
      x.t = t_start + static_cast<double>(k + 1) * dt;
      det.push(x);
      check(k + 1);  // a long window is seconds of work: Ctrl-C must reach it
    }
    const imu::MotionSegments m = det.segments();
    if (!m.turns.empty()) {
      const imu::Turn& turn = m.turns.front();
      const double rest = m.initial_rest_end() - t_start;
      const std::string what = fmt::format(
          "{} turns from t = {:.2f} s ({:.1f} deg by t = {:.2f} s), inside the alignment window [{:g} s, {:g} s], "
          "and has no encoder angles to follow the turn",
          path, turn.start, turn.angle() / units::deg, turn.end, t_start, t_start + static_cast<double>(n_total) * dt);
      if (!f.shorten_to_rest)
        throw io::InputError("alignment options", 0, "length",
                             fmt::format("{}: end the window by t = {:.1f} s, or start it after the turns", what,
                                         std::floor(10.0 * turn.start) / 10.0));
      n_use = static_cast<std::int64_t>(std::floor(rest / dt + 1e-9));
      if (n_use < n_coarse)
        throw io::InputError("alignment options", 0, "coarse",
                             fmt::format("{}: it rests only {:.2f} s from the window start, less than the coarse "
                                         "part ({:g} s); shorten the coarse part or start the window in a longer rest",
                                         what, rest, f.coarse));
      out.shortened_at = t_start + static_cast<double>(n_use) * dt;
      out.turn_start = turn.start;
      // No file name: the note is part of the result, which must not depend on where the record is.
      out.note = fmt::format("note: the IMU turns from t = {:.2f} s: the alignment window ends there ({:.2f} s instead "
                             "of {:g} s); give the window length to align elsewhere",
                             turn.start, static_cast<double>(n_use) * dt, f.length);
      out.unread.assign(win.begin() + n_use, win.end());
      win.resize(static_cast<size_t>(n_use));
    }
  }
  if (!out.shortened_at && n_read < n_total)
    throw io::InputError(path, 0, "", "the log ends inside the alignment window");
  nav::CoarseAligner ca;
  for (std::int64_t k = 0; k < n_coarse; ++k) {
    const imu::ImuSample& x = win[static_cast<size_t>(k)];
    const Mat3 C_b_p = gimbal.at(x);
    if (gimbal.turning())
      ca.push_turning(x.dtheta, x.dv, C_b_p_prev, C_b_p);
    else
      ca.push(x.dtheta, x.dv);
    C_b_p_prev = C_b_p;
  }
  nav::FineAlignmentOptions fo;
  fo.gravity_offset = f.gravity_offset;
  fo.samples_per_update = f.samples_per_update;
  // The fine filter replays the window from its start, so it starts from C_n_b·C_b_p(start).
  nav::FineAligner fa(ca.C_n_p(site.lat, dt, C_b_p_window_start), site, dt, fo);
  std::int64_t replayed = 0;
  for (const imu::ImuSample& x : win) {
    fa.push(x.dtheta, x.dv);
    C_b_p_prev = gimbal.at(x);
    check(++replayed);
  }
  out.samples += n_use;
  out.result = fa.result(C_b_p_prev);
  out.state = fa.state();
  out.state.index = out.samples;
  out.t_end = rd.header().t0 + static_cast<double>(out.samples) * dt;
  out.C_b_p_end = C_b_p_prev;
  return out;
}

Vec3 alignment_error(const nav::AlignmentResult& r, const Mat3& C_n_b_true) {
  const Vec3 at = m2a(C_n_b_true);
  return Vec3(wrap_pi(r.att.x() - at.x()), wrap_pi(r.att.y() - at.y()), wrap_pi(at.z() - r.att.z()));
}

}  // namespace rinskit::pipeline
