#include "rinskit/analysis/record_inspection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rinskit::analysis {
namespace {

// The channel's value of a sample: rate [rad/s] or specific force [m/s²].
double value_of(const imu::ImuSample& s, int c, double dt) {
  return (c < 3 ? s.dtheta(c) : s.dv(c - 3)) / dt;
}

double median_of(std::vector<double>& v) {
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
  return 0.5 * (lo + hi);
}

// Angle between two directions [rad], in [0, π]; π/2 if either is zero.
double axis_angle(const Vec3& a, const Vec3& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 0.5 * units::pi;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// One expected move: the rotation it makes in p at its start, and its dwell.
struct Expected {
  int step = 0;
  long period = 0;
  Vec3 rotation_p = Vec3::Zero();
  double dwell = 0.0;
  double turning = 0.0;  // its rotation's duration [s]
};

Expected expected_move(const rotation::TurntableMotion& tm, long index) {
  const auto& steps = tm.steps();
  const long n = static_cast<long>(steps.size());
  Expected e;
  e.period = index / n;
  e.step = static_cast<int>(index % n);
  const rotation::ResolvedStep& r = steps[static_cast<size_t>(e.step)];
  // The gimbal angles accumulate over periods, and an outer move's axis in p depends on the
  // inner angle: take the IMU's attitude at this repetition's step start.
  const double p = static_cast<double>(e.period);
  const Mat3 C_b_p = tm.C_b_p(r.inner_start + p * tm.net_inner(), r.outer_start + p * tm.net_outer());
  const Vec3 axis_p = r.gimbal == rotation::Gimbal::kInner ? r.axis_p : Vec3(C_b_p.transpose() * r.axis_b);
  e.rotation_p = r.step.angle * axis_p;
  e.dwell = r.step.dwell;
  e.turning = r.t_dwell - r.t_start;
  return e;
}

// Angle between a turn's axis and a move's. A half turn's rotation vector has no sign (π about
// a equals π about −a), so there the axes are compared up to sign.
double move_axis_error(const Vec3& found, const Vec3& expected, const InspectionOptions& o) {
  const double e = axis_angle(found, expected);
  const bool half_turn = std::abs(expected.norm() - units::pi) < o.angle_tolerance;
  return half_turn ? std::min(e, units::pi - e) : e;
}

bool alike(const Vec3& found, const Vec3& expected, const InspectionOptions& o) {
  return move_axis_error(found, expected, o) < o.axis_tolerance &&
         std::abs(found.norm() - expected.norm()) < o.angle_tolerance;
}

}  // namespace

const char* channel_name(int c) {
  static const char* const names[] = {"gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z"};
  return c >= 0 && c < 6 ? names[c] : "?";
}

const char* status_name(MoveCheck::Status s) {
  switch (s) {
    case MoveCheck::Status::kMissing:
      return "missing";
    case MoveCheck::Status::kWrong:
      return "wrong";
    case MoveCheck::Status::kUnexpected:
      return "unexpected";
    case MoveCheck::Status::kMatched:
      break;
  }
  return "matched";
}

std::string InspectionOptions::invalid_reason() const {
  if (std::string r = rest.invalid_reason(); !r.empty()) return "rest detector: " + r;
  if (!(gap_factor > 1.0)) return "the gap factor must be > 1";
  if (saturation_run < 2) return "a saturation run must be at least 2 samples";
  if (!(saturation_rms >= 0.0)) return "the saturation RMS ratio must be >= 0";
  if (!(spike_block > 0.0) || !(spike_sigmas > 0.0) || !(spike_floor_rate >= 0.0) ||
      !(spike_floor_force >= 0.0) || !(spike_guard >= 0.0))
    return "the spike block, sigmas, floors and guard must be positive";
  if (!(axis_tolerance > 0.0) || !(angle_tolerance > 0.0) || !(dwell_tolerance > 0.0))
    return "the matching tolerances must be > 0";
  return {};
}

bool RecordInspection::sound() const {
  return gaps == 0 && repeated == 0 && backward == 0 && saturation.empty() && spike_count == 0 &&
         missing == 0 && wrong == 0 && unexpected == 0;
}

RecordInspector::RecordInspector(double dt, bool explicit_time, const InspectionOptions& options)
    : o_(options), dt_(dt), explicit_time_(explicit_time), det_(dt > 0.0 ? dt : 1.0, options.rest) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("RecordInspector: dt must be > 0");
  if (const std::string r = o_.invalid_reason(); !r.empty())
    throw std::invalid_argument("RecordInspector: " + r);
  per_block_ = std::max<std::int64_t>(3, std::llround(o_.spike_block / dt));
  block_.reserve(static_cast<size_t>(per_block_));
}

void RecordInspector::end_run(int c) {
  Channel& h = ch_[c];
  if (h.cur.length < o_.saturation_run) return;
  // Kept only while its value is the channel's extreme so far (a later larger value drops it).
  if (h.cur.value == h.max) h.at_max.push_back(h.cur);
  if (h.cur.value == h.min && h.min != h.max) h.at_min.push_back(h.cur);
}

void RecordInspector::push(const imu::ImuSample& s) {
  ++n_;
  if (n_ == 1) {
    first_t_ = s.t - dt_;
  } else if (explicit_time_) {
    // Steps are judged from the last stamp that went forward, so that one repeated or backward
    // stamp is one fault, not also a gap after it: after a fault, k records on, the stamp may
    // be k·dt later. (A swapped pair still shows as a 2-dt gap, then a backward step.)
    const double step = s.t - last_t_;
    const double since_good = s.t - good_t_;
    TimeFault f;
    f.record = n_;
    f.t = s.t;
    f.step = step;
    bool fault = true;
    if (step == 0.0) {
      f.kind = TimeFault::Kind::kRepeated;
      ++repeated_;
    } else if (step < 0.0 || since_good <= 0.0) {
      f.kind = TimeFault::Kind::kBackward;
      ++backward_;
    } else if (since_good > (static_cast<double>(n_ - good_n_) - 1.0 + o_.gap_factor) * dt_) {
      f.kind = TimeFault::Kind::kGap;
      f.step = since_good;
      f.missing = std::round(since_good / dt_) - static_cast<double>(n_ - good_n_);
      ++gaps_;
    } else {
      fault = false;
    }
    if (fault && faults_.size() < o_.max_listed) faults_.push_back(f);
    if (!fault || f.kind == TimeFault::Kind::kGap) good_t_ = s.t, good_n_ = n_;
  }
  if (n_ == 1) good_t_ = s.t, good_n_ = n_;
  last_t_ = s.t;
  det_.push(s);
  for (int c = 0; c < 6; ++c) {
    const double v = value_of(s, c, dt_);
    Channel& h = ch_[c];
    h.sum_sq += v * v;
    if (c < 3)
      peak_rate_(c) = std::max(peak_rate_(c), std::abs(v));
    else
      peak_force_(c - 3) = std::max(peak_force_(c - 3), std::abs(v));
    if (h.cur.length > 0 && v == h.cur.value) {
      ++h.cur.length;
    } else {
      if (h.cur.length > 0) end_run(c);
      h.cur = Run{v, n_, 1, s.t};
    }
    if (v > h.max) {
      h.max = v;
      h.at_max.clear();
    }
    if (v < h.min) {
      h.min = v;
      h.at_min.clear();
    }
  }
  block_.push_back(s);
  if (static_cast<std::int64_t>(block_.size()) >= per_block_) scan_block();
}

void RecordInspector::scan_block() {
  const std::int64_t first = n_ - static_cast<std::int64_t>(block_.size()) + 1;
  std::vector<double> v(block_.size()), d(block_.size());
  for (int c = 0; c < 6; ++c) {
    for (size_t i = 0; i < block_.size(); ++i) v[i] = value_of(block_[i], c, dt_);
    std::vector<double> w = v;
    const double med = median_of(w);
    for (size_t i = 0; i < v.size(); ++i) d[i] = std::abs(v[i] - med);
    w = d;
    const double sigma = 1.4826 * median_of(w);
    const double floor = c < 3 ? o_.spike_floor_rate : o_.spike_floor_force;
    const double limit = std::max(o_.spike_sigmas * sigma, floor);
    for (size_t i = 0; i < v.size(); ++i) {
      if (!(d[i] > limit)) continue;
      if (spike_candidates_.size() >= 100000) {
        ++spike_candidates_dropped_;  // inside turns, most of these are the turn's
        continue;
      }
      Spike sp;
      sp.channel = c;
      sp.record = first + static_cast<std::int64_t>(i);
      sp.t = block_[i].t;
      sp.value = v[i];
      sp.median = med;
      sp.sigmas = sigma > 0.0 ? d[i] / sigma : std::numeric_limits<double>::infinity();
      spike_candidates_.push_back(sp);
    }
  }
  block_.clear();
}

RecordInspection RecordInspector::finish(const rotation::TurntableMotion* scheme) const {
  RecordInspection r;
  r.samples = n_;
  r.dt = dt_;
  r.start = first_t_;
  r.end = last_t_;
  r.explicit_time = explicit_time_;
  r.gaps = gaps_;
  r.repeated = repeated_;
  r.backward = backward_;
  r.time_faults = faults_;
  r.peak_rate = peak_rate_;
  r.peak_force = peak_force_;
  r.motion = det_.segments();
  // Saturation: the runs at each channel's final extreme, if it stands out of the channel's RMS.
  std::vector<Saturation> sat;
  for (int c = 0; c < 6 && n_ > 0; ++c) {
    Channel h = ch_[c];
    // The run still open at the end.
    if (h.cur.length >= o_.saturation_run) {
      if (h.cur.value == h.max) h.at_max.push_back(h.cur);
      if (h.cur.value == h.min && h.min != h.max) h.at_min.push_back(h.cur);
    }
    const double rms = std::sqrt(h.sum_sq / static_cast<double>(n_));
    for (const std::vector<Run>* runs : {&h.at_max, &h.at_min})
      for (const Run& u : *runs) {
        if (u.value == 0.0 || std::abs(u.value) < o_.saturation_rms * rms) continue;
        sat.push_back({c, u.first, u.length, u.t, u.value});
      }
  }
  std::sort(sat.begin(), sat.end(), [](const Saturation& a, const Saturation& b) {
    return a.first_record != b.first_record ? a.first_record < b.first_record : a.channel < b.channel;
  });
  for (const Saturation& s : sat) {
    r.saturated_samples += s.length;
    if (r.saturation.size() < o_.max_listed) r.saturation.push_back(s);
  }
  // Spikes: not inside or near a turn, not part of a saturated run.
  auto near_turn = [&](double t) {
    for (const imu::Turn& tu : r.motion.turns)
      if (t >= tu.start - o_.spike_guard && t <= tu.end + o_.spike_guard) return true;
    return false;
  };
  auto saturated = [&](const Spike& sp) {
    for (const Saturation& s : sat)
      if (s.channel == sp.channel && sp.record >= s.first_record && sp.record < s.first_record + s.length)
        return true;
    return false;
  };
  std::vector<Spike> spikes;
  for (const Spike& sp : spike_candidates_)
    if (!near_turn(sp.t) && !saturated(sp)) spikes.push_back(sp);
  std::sort(spikes.begin(), spikes.end(), [](const Spike& a, const Spike& b) {
    return a.record != b.record ? a.record < b.record : a.channel < b.channel;
  });
  r.spike_count = static_cast<std::int64_t>(spikes.size());
  if (spikes.size() > o_.max_listed) spikes.resize(o_.max_listed);
  r.spikes = std::move(spikes);
  if (scheme) {
    r.scheme_checked = true;
    r.scheme = scheme->scheme().name;
    r.moves = match_moves(r.motion.turns, r.end, *scheme, o_);
    for (const MoveCheck& m : r.moves) {
      switch (m.status) {
        case MoveCheck::Status::kMatched:
          ++r.matched;
          break;
        case MoveCheck::Status::kMissing:
          ++r.missing;
          break;
        case MoveCheck::Status::kWrong:
          ++r.wrong;
          break;
        case MoveCheck::Status::kUnexpected:
          ++r.unexpected;
          break;
      }
    }
  }
  return r;
}

std::vector<MoveCheck> match_moves(const std::vector<imu::Turn>& turns, double record_end,
                                   const rotation::TurntableMotion& tm, const InspectionOptions& o) {
  std::vector<MoveCheck> out;
  if (tm.steps().empty()) {
    for (size_t i = 0; i < turns.size(); ++i) {
      MoveCheck m;
      m.status = MoveCheck::Status::kUnexpected;
      m.turn = static_cast<int>(i);
      m.found_p = turns[i].rotation_p;
      m.what = "the scheme has no moves";
      out.push_back(m);
    }
    return out;
  }
  auto compare = [&](size_t i, const Expected& e) {
    MoveCheck m;
    m.step = e.step;
    m.period = e.period;
    m.turn = static_cast<int>(i);
    m.expected_p = e.rotation_p;
    m.found_p = turns[i].rotation_p;
    m.axis_error = move_axis_error(m.found_p, m.expected_p, o);
    m.reversed = m.axis_error > units::pi - o.axis_tolerance;
    m.angle_error = m.found_p.norm() - m.expected_p.norm();
    m.dwell_expected = e.dwell;
    m.dwell_known = i + 1 < turns.size();
    m.dwell_found = (m.dwell_known ? turns[i + 1].start : record_end) - turns[i].end;
    std::vector<std::string> why;
    if (m.reversed)
      why.push_back("reversed (turns the other way about the move's axis)");
    else if (!(m.axis_error < o.axis_tolerance))
      why.push_back(fmt::format("axis {:.1f} deg off", m.axis_error / units::deg));
    if (!(std::abs(m.angle_error) < o.angle_tolerance))
      why.push_back(fmt::format("angle {:+.2f} deg", m.angle_error / units::deg));
    if (m.dwell_known && !(std::abs(m.dwell_found - m.dwell_expected) < o.dwell_tolerance))
      why.push_back(fmt::format("dwell {:.1f} s instead of {:.1f} s", m.dwell_found, m.dwell_expected));
    for (size_t k = 0; k < why.size(); ++k) m.what += (k ? ", " : "") + why[k];
    m.status = why.empty() ? MoveCheck::Status::kMatched : MoveCheck::Status::kWrong;
    return m;
  };
  auto missing = [&](const Expected& e) {
    MoveCheck m;
    m.status = MoveCheck::Status::kMissing;
    m.step = e.step;
    m.period = e.period;
    m.expected_p = e.rotation_p;
    m.what = "no turn";
    return m;
  };
  long j = 0;  // next expected move (over repetitions of the scheme)
  size_t i = 0;
  while (i < turns.size()) {
    const Expected e = expected_move(tm, j);
    const Vec3& f = turns[i].rotation_p;
    if (alike(f, e.rotation_p, o)) {
      out.push_back(compare(i, e));
      ++i, ++j;
    } else if (alike(f, expected_move(tm, j + 1).rotation_p, o)) {
      out.push_back(missing(e));
      ++j;
    } else if (i + 1 < turns.size() && alike(turns[i + 1].rotation_p, e.rotation_p, o)) {
      MoveCheck m;
      m.status = MoveCheck::Status::kUnexpected;
      m.turn = static_cast<int>(i);
      m.found_p = f;
      m.what = "a turn the scheme does not make here";
      out.push_back(m);
      ++i;
    } else {
      out.push_back(compare(i, e));
      ++i, ++j;
    }
  }
  // After the last turn: the moves the record's remaining time had room for are missing.
  double t = turns.empty() ? 0.0 : turns.back().end;
  double wait = 0.0;
  if (!turns.empty()) {
    if (j > 0) wait = expected_move(tm, j - 1).dwell;
  } else {
    t = -1.0;  // no turn at all: every move of one repetition is missing
  }
  const long limit = j + static_cast<long>(tm.steps().size());
  while (j < limit) {
    const Expected e = expected_move(tm, j);
    if (t >= 0.0) {
      if (t + wait + e.turning > record_end) break;
      t += wait + e.turning;
      wait = e.dwell;
    }
    out.push_back(missing(e));
    ++j;
  }
  return out;
}

}  // namespace rinskit::analysis
