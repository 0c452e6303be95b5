#include "rinskit/pipeline/allan_run.hpp"

#include <chrono>
#include <memory>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <vector>

#include "rinskit/io/calibration_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/pipeline/json.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {
namespace u = rinskit::units;
using noise::kChannels;

bool is_gyro(int ch) { return ch < 3; }
// The edge units of a channel's deviation.
double dev_unit(int ch) { return is_gyro(ch) ? u::deg_per_h : u::ug; }
const char* dev_unit_name(int ch) { return is_gyro(ch) ? "deg/h" : "ug"; }

// Units of each fitted term at the edges: (factor of one unit in SI, name).
struct EdgeUnit {
  double factor;
  const char* name;
};
EdgeUnit term_unit(int term, bool gyro) {
  switch (term) {
    case noise::kQuantization: return gyro ? EdgeUnit{u::arcsec, "arcsec"} : EdgeUnit{1.0, "m/s"};
    case noise::kRandomWalk: return gyro ? EdgeUnit{u::deg_per_sqrt_h, "deg/sqrt(h)"} : EdgeUnit{u::ug_per_sqrt_hz, "ug/sqrt(Hz)"};
    case noise::kBiasInstability: return gyro ? EdgeUnit{u::deg_per_h, "deg/h"} : EdgeUnit{u::ug, "ug"};
    case noise::kRateRandomWalk:
      return gyro ? EdgeUnit{u::deg_per_h / 60.0, "deg/h/sqrt(h)"} : EdgeUnit{u::ug / 60.0, "ug/sqrt(h)"};
    default: return gyro ? EdgeUnit{u::deg_per_h / u::hour, "deg/h/h"} : EdgeUnit{u::ug / u::hour, "ug/h"};
  }
}

const char* kEdfSource =
    "overlapping: SP1065 Table 5 (Howe, Allan & Barnes 1981) with the noise type from the local slope; "
    "modified and hadamard: the non-overlapped count K-2 (conservative)";

// Windowed rest check and time selection in front of the accumulator. Windows are fed one
// behind, so that with rest_only the window before a turn is dropped with it (a turn's start
// may hide in it below the threshold), and so is the window after.
class Feeder {
 public:
  Feeder(double dt, const AllanRequest& r, const std::string& origin)
      : dt_(dt), r_(r), origin_(origin), window_(std::max<std::int64_t>(1, std::llround(r.rest_window / dt))) {
    buf_.reserve(static_cast<std::size_t>(window_));
  }
  void add(const imu::ImuSample& s) {
    ++seen_;
    const double t_rel = static_cast<double>(seen_ - 1) * dt_;  // start of its interval after the record's start
    if (!have_t0_) {
      t0_ = s.t - dt_;
      have_t0_ = true;
    }
    if (t_rel < r_.start - 0.5 * dt_) return;
    if (r_.length > 0.0 && t_rel + dt_ > r_.start + r_.length + 0.5 * dt_) return;
    if (first_used_ < 0) first_used_ = seen_;
    buf_.push_back(s);
    if (static_cast<std::int64_t>(buf_.size()) == window_) window_done(false);
  }
  /// The end of the record: the last windows, the last interval.
  void finish() {
    if (!buf_.empty()) window_done(true);
    feed(held_);
    held_.clear();
    end_segment();
  }
  std::vector<noise::AllanResult>& parts() { return parts_; }
  const std::vector<std::pair<double, double>>& intervals() const { return intervals_; }
  int skipped() const { return skipped_; }
  int turns() const { return turns_; }
  std::int64_t used() const { return used_; }
  double t0() const { return t0_; }
  std::int64_t first_used() const { return first_used_; }
  std::int64_t seen() const { return seen_; }
  const std::string& last_error() const { return last_error_; }

 private:
  void window_done(bool last) {
    Vec3 sum = Vec3::Zero();
    for (const auto& x : buf_) sum += x.dtheta;
    const double T = static_cast<double>(buf_.size()) * dt_;
    const double rate = sum.norm() / T;
    // A partial last window is judged only if it spans a tenth of a window (shorter: too noisy).
    const bool judged = !last || static_cast<std::int64_t>(buf_.size()) * 10 >= window_;
    if (judged && rate > r_.rest_threshold) {
      ++turns_;
      if (!r_.rest_only)
        throw io::InputError(
            origin_, 0, "",
            fmt::format("the record turns at t = {:.3f} s (sample {}): the mean rate over {:g} s is {:.4g} deg/s, "
                        "above the rest threshold {:.4g} deg/s. The Allan deviation needs the IMU at rest: choose a "
                        "rest interval with --start and --length, or analyse the rest intervals with --rest-only",
                        buf_.front().t - dt_, buf_.front().index, T, rate / u::deg, r_.rest_threshold / u::deg));
      held_.clear();  // the window before the turn
      end_segment();
      skip_next_ = true;
    } else if (skip_next_) {
      skip_next_ = false;  // the window after a turn
    } else {
      feed(held_);
      held_ = buf_;
    }
    buf_.clear();
  }
  void feed(const std::vector<imu::ImuSample>& w) {
    for (const auto& x : w) {
      if (!acc_) {
        acc_ = std::make_unique<noise::AllanAccumulator>(dt_, r_.allan);
        seg_start_ = x.t - dt_;
      }
      try {
        acc_->add({x.dtheta.x(), x.dtheta.y(), x.dtheta.z(), x.dv.x(), x.dv.y(), x.dv.z()});
      } catch (const noise::AllanError&) {
        throw io::InputError(origin_, 0, "",
                             fmt::format("sample {} (t = {:.6g} s): an increment is not a finite number", x.index, x.t));
      }
      ++used_;
    }
  }
  // Close the current interval: its result joins the parts, or, too short, it is skipped.
  void end_segment() {
    if (!acc_) return;
    const std::int64_t n = acc_->samples();
    try {
      parts_.push_back(acc_->result());
      intervals_.emplace_back(seg_start_, static_cast<double>(n) * dt_);
    } catch (const noise::AllanError& e) {
      if (!r_.rest_only) throw io::InputError(origin_, 0, "", e.what());
      ++skipped_;
      last_error_ = e.what();
    }
    acc_.reset();
  }

  double dt_;
  const AllanRequest& r_;
  const std::string& origin_;
  std::int64_t window_;
  std::vector<imu::ImuSample> buf_, held_;
  std::unique_ptr<noise::AllanAccumulator> acc_;
  std::vector<noise::AllanResult> parts_;
  std::vector<std::pair<double, double>> intervals_;  // start [s], length [s]
  bool skip_next_ = false;
  int skipped_ = 0, turns_ = 0;
  std::int64_t seen_ = 0, first_used_ = -1, used_ = 0;
  double t0_ = 0.0, seg_start_ = 0.0;
  bool have_t0_ = false;
  std::string last_error_;
};

Json array_in(const std::vector<double>& v, double unit) {
  Json a = Json::array();
  for (double x : v) a.push_back(x / unit);
  return a;
}

}  // namespace

bool AllanRequest::is_valid(std::string* why) const {
  if (!allan.is_valid(why)) return false;
  auto fail = [&](std::string s) {
    if (why) *why = std::move(s);
    return false;
  };
  if (!(start >= 0.0) || !std::isfinite(start)) return fail(fmt::format("the start must be >= 0 s, got {} s", start));
  if (!(length >= 0.0) || !std::isfinite(length)) return fail(fmt::format("the length must be >= 0 s, got {} s", length));
  if (!(rest_threshold > 0.0)) return fail("the rest threshold must be > 0");
  if (!(rest_window > 0.0)) return fail("the rest window must be > 0 s");
  if (!(fit.dominance > 0.0 && fit.dominance < 1.0)) return fail("the fit's dominance share must be between 0 and 1");
  if (fit.min_points < 1) return fail("the fit needs at least one point per term");
  return true;
}

Json allan_request_json(const AllanRequest& r) {
  Json j;
  j["kind"] = noise::kind_name(r.allan.kind);
  j["points_per_decade"] = r.allan.points_per_decade;
  j["max_tau_fraction"] = r.allan.max_tau_fraction;
  j["confidence"] = r.allan.confidence;
  j["start_s"] = r.start;
  j["length_s"] = r.length;
  j["rest_threshold_deg_s"] = r.rest_threshold / u::deg;
  j["rest_window_s"] = r.rest_window;
  j["rest_only"] = r.rest_only;
  j["exact_max_m"] = r.allan.exact_max_m;
  j["decimated_points"] = r.allan.decimated_points;
  j["min_taus"] = r.allan.min_taus;
  j["fit_dominance"] = r.fit.dominance;
  j["fit_min_points"] = r.fit.min_points;
  return j;
}

AllanRequest allan_request_from_json(const Json& j, const std::string& origin) {
  if (!j.is_object()) throw io::InputError(origin, 0, "", "expected a JSON object of Allan options");
  AllanRequest r;
  auto number = [&](const std::string& key, const Json& v) {
    if (!v.is_number()) throw io::InputError(origin, 0, key, "expected a number");
    return v.get<double>();
  };
  auto whole = [&](const std::string& key, const Json& v) {
    if (!v.is_number_integer()) throw io::InputError(origin, 0, key, "expected a whole number");
    return v.get<std::int64_t>();
  };
  for (const auto& [key, v] : j.items()) {
    if (key == "kind") {
      if (!v.is_string() || !noise::parse_kind(v.get<std::string>(), &r.allan.kind))
        throw io::InputError(origin, 0, key, "expected \"overlapping\", \"modified\" or \"hadamard\"");
    } else if (key == "points_per_decade") r.allan.points_per_decade = static_cast<int>(whole(key, v));
    else if (key == "max_tau_fraction") r.allan.max_tau_fraction = number(key, v);
    else if (key == "confidence") r.allan.confidence = number(key, v);
    else if (key == "start_s") r.start = number(key, v);
    else if (key == "length_s") r.length = number(key, v);
    else if (key == "rest_threshold_deg_s") r.rest_threshold = number(key, v) * u::deg;
    else if (key == "rest_window_s") r.rest_window = number(key, v);
    else if (key == "rest_only") {
      if (!v.is_boolean()) throw io::InputError(origin, 0, key, "expected true or false");
      r.rest_only = v.get<bool>();
    }
    else if (key == "exact_max_m") r.allan.exact_max_m = whole(key, v);
    else if (key == "decimated_points") r.allan.decimated_points = whole(key, v);
    else if (key == "min_taus") r.allan.min_taus = static_cast<int>(whole(key, v));
    else if (key == "fit_dominance") r.fit.dominance = number(key, v);
    else if (key == "fit_min_points") r.fit.min_points = static_cast<int>(whole(key, v));
    else
      throw io::InputError(origin, 0, key,
                           "unknown key; expected kind, points_per_decade, max_tau_fraction, confidence, start_s, "
                           "length_s, rest_threshold_deg_s, rest_window_s, rest_only, exact_max_m, decimated_points, min_taus, "
                           "fit_dominance or fit_min_points");
  }
  std::string why;
  if (!r.is_valid(&why)) throw io::InputError(origin, 0, "", why);
  return r;
}

AllanAnalysis analyse_allan(imu::SampleSource& source, double dt, const AllanRequest& request,
                            const std::string& origin, const std::function<void(std::int64_t)>& progress) {
  std::string why;
  if (!request.is_valid(&why)) throw std::invalid_argument("allan: " + why);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw io::InputError(origin, 0, "dt", fmt::format("the sampling interval must be > 0 s, got {} s", dt));
  const auto t_begin = std::chrono::steady_clock::now();
  Feeder feed(dt, request, origin);
  imu::ImuSample s;
  while (source.next(s)) {
    feed.add(s);
    if (progress && (feed.seen() & ((std::int64_t{1} << 20) - 1)) == 0) progress(feed.seen());
  }
  feed.finish();
  AllanAnalysis a;
  a.source = origin;
  a.request = request;
  if (feed.used() == 0 && feed.turns() == 0)
    throw io::InputError(origin, 0, "",
                         fmt::format("no samples in the interval from {:g} s{}: the record has {} samples ({:.6g} s)",
                                     request.start,
                                     request.length > 0.0 ? fmt::format(" for {:g} s", request.length) : std::string(),
                                     feed.seen(), static_cast<double>(feed.seen()) * dt));
  std::vector<noise::AllanResult>& parts = feed.parts();
  if (parts.empty())
    throw io::InputError(origin, 0, "",
                         fmt::format("no rest interval is long enough: {} turn window(s), {} interval(s) too short ({})",
                                     feed.turns(), feed.skipped(), feed.last_error()));
  if (parts.size() == 1 && feed.turns() == 0) {
    a.deviation = std::move(parts.front());
  } else {
    a.deviation = noise::pool_results(parts);
    if (static_cast<int>(a.deviation.tau.size()) < request.allan.min_taus)
      throw io::InputError(origin, 0, "",
                           fmt::format("the rest intervals are too short: together they give {} cluster time(s), and "
                                       "at least {} are needed",
                                       a.deviation.tau.size(), request.allan.min_taus));
  }
  a.intervals = feed.intervals();
  a.skipped_intervals = feed.skipped();
  a.t_start = feed.intervals().front().first;
  a.duration = static_cast<double>(a.deviation.samples) * dt;
  a.fit = noise::fit_noise(a.deviation, request.fit);
  a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return a;
}

AllanAnalysis analyse_allan_log(const std::string& path, const AllanRequest& request,
                                const std::function<void(std::int64_t)>& progress) {
  auto rd = io::open_imu_log(path);
  return analyse_allan(*rd, rd->header().dt, request, path, progress);
}

Json allan_json(const AllanAnalysis& a) {
  const noise::AllanResult& r = a.deviation;
  Json j = document(io::documents::kAllan);
  j["source"] = a.source;
  j["kind"] = noise::kind_name(r.kind);
  j["dt_s"] = r.dt;
  j["samples"] = r.samples;
  j["start_s"] = a.t_start;
  j["duration_s"] = a.duration;
  j["confidence"] = r.confidence;
  j["edf_source"] = kEdfSource;
  j["memory_bytes"] = r.memory_bytes;
  j["request"] = allan_request_json(a.request);
  Json iv = Json::array();
  for (const auto& [t, len] : a.intervals) iv.push_back(Json{{"start_s", t}, {"duration_s", len}});
  j["rest_intervals"] = iv;
  j["rest_intervals_skipped"] = a.skipped_intervals;
  j["tau_s"] = r.tau;
  j["m"] = r.m;
  j["stride"] = r.stride;
  for (int ch = 0; ch < kChannels; ++ch) {
    const double unit = dev_unit(ch);
    Json c;
    c["unit"] = dev_unit_name(ch);
    c["mean"] = r.mean[ch] / unit;
    c["constant"] = r.constant[ch];
    c["adev"] = array_in(r.dev[ch], unit);
    c["adev_low"] = array_in(r.low[ch], unit);
    c["adev_high"] = array_in(r.high[ch], unit);
    c["edf"] = r.edf[ch];
    Json fit = Json::object(), reasons = Json::object();
    const noise::NoiseFit& f = a.fit[ch];
    for (int k = 0; k < noise::kNoiseTerms; ++k) {
      const char* key = noise::term_key(k, is_gyro(ch));
      const noise::FittedTerm& t = f.terms[k];
      if (!t.identified) {
        fit[key] = nullptr;
        reasons[key] = t.reason;
        continue;
      }
      const EdgeUnit eu = term_unit(k, is_gyro(ch));
      fit[key] = Json{{"value", t.value / eu.factor},
                      {"unit", eu.name},
                      {"sigma", t.sigma / eu.factor},
                      {"tau_range_s", Json::array({t.tau_low, t.tau_high})}};
    }
    c["fit"] = fit;
    c["fit_notes"] = reasons;
    c["fit_rms_residual"] = f.rms_residual;
    if (!f.status.empty()) c["fit_status"] = f.status;
    j[noise::channel_name(ch)] = c;
  }
  return j;
}

std::string allan_csv(const AllanAnalysis& a) {
  const noise::AllanResult& r = a.deviation;
  std::string out = "tau_s";
  for (int ch = 0; ch < kChannels; ++ch) {
    const std::string n = noise::channel_name(ch), unit = is_gyro(ch) ? "deg_h" : "ug";
    out += fmt::format(",{0}_{1},{0}_low_{1},{0}_high_{1}", n, unit);
  }
  out += ",edf_gyro_x\n";
  for (std::size_t i = 0; i < r.tau.size(); ++i) {
    out += fmt::format("{:.9g}", r.tau[i]);
    for (int ch = 0; ch < kChannels; ++ch) {
      const double unit = dev_unit(ch);
      out += fmt::format(",{:.9g},{:.9g},{:.9g}", r.dev[ch][i] / unit, r.low[ch][i] / unit, r.high[ch][i] / unit);
    }
    out += fmt::format(",{:.6g}\n", r.edf[0][i]);
  }
  return out;
}

imu::ImuErrorModel allan_error_model(const AllanAnalysis& a) {
  imu::ImuErrorModel m = imu::perfect_imu();
  m.name = "allan";
  m.description = fmt::format("Noise fitted to the Allan deviation of {}", a.source);
  m.source = fmt::format("rinskit allan, {} samples at {:g} s from t = {:.6g} s", a.deviation.samples,
                         a.deviation.dt, a.t_start);
  auto v = [&](int ch, int term) {
    const noise::FittedTerm& t = a.fit[ch].terms[term];
    return t.identified ? t.value : 0.0;
  };
  const double sqrt12 = std::sqrt(12.0);
  for (int k = 0; k < 3; ++k) {
    m.gyro.angle_random_walk(k) = v(k, noise::kRandomWalk);
    m.gyro.rate_random_walk(k) = v(k, noise::kRateRandomWalk);
    m.gyro.quantum(k) = sqrt12 * v(k, noise::kQuantization);
    m.accel.velocity_random_walk(k) = v(3 + k, noise::kRandomWalk);
    m.accel.random_walk(k) = v(3 + k, noise::kRateRandomWalk);
    m.accel.quantum(k) = sqrt12 * v(3 + k, noise::kQuantization);
  }
  return m;
}

std::string allan_error_model_text(const AllanAnalysis& a) {
  std::string out;
  out += "# The noise section fitted by `rinskit allan` (docs/noise.md). Only the random terms are set;\n";
  out += "# quantum = sqrt(12)*Q (Q the quantization coefficient, sigma(tau) = sqrt(3)*Q/tau).\n";
  // Terms the format has no key for, and what the record could not identify.
  std::string notes;
  for (int ch = 0; ch < kChannels; ++ch) {
    const bool gyro = is_gyro(ch);
    for (int k = 0; k < noise::kNoiseTerms; ++k) {
      const noise::FittedTerm& t = a.fit[ch].terms[k];
      const char* key = noise::term_key(k, gyro);
      if (!t.identified) {
        notes += fmt::format("# {} {}: {}\n", noise::channel_name(ch), key, t.reason);
        continue;
      }
      if (k == noise::kBiasInstability || k == noise::kRateRamp) {
        const EdgeUnit eu = term_unit(k, gyro);
        notes += fmt::format("# {} {} = \"{:.4g} {}\"  (1 sigma {:.2g}, from tau {:.4g} to {:.4g} s){}\n",
                             noise::channel_name(ch), key, t.value / eu.factor, eu.name, t.sigma / eu.factor,
                             t.tau_low, t.tau_high,
                             k == noise::kBiasInstability
                                 ? ": flicker bias, not the format's Gauss-Markov bias_instability (sigma with a "
                                   "correlation_time), so not written as a key"
                                 : ": the error-model format has no rate-ramp key");
      }
    }
  }
  out += notes;
  out += "\n";
  out += io::format_error_model(allan_error_model(a));
  return out;
}

}  // namespace rinskit::pipeline
