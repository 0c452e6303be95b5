#include "rinskit/calib/calibration.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "rinskit/imu/compensation.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/alignment.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::calib {
namespace {

using imu::ImuErrorModel;
using imu::ImuSample;

// Sample k (1-based) of a record covers ((k − 1)·dt, k·dt] from its start.
std::int64_t samples_in(double seconds, double dt) { return static_cast<std::int64_t>(std::llround(seconds / dt)); }

// Skip the samples before `first` (1-based index of the first sample wanted). False at the end.
bool skip_to(imu::SampleSource& src, std::int64_t first, ImuSample* s) {
  for (std::int64_t k = 1; k < first; ++k)
    if (!src.next(*s)) return false;
  return true;
}

void check_options(const CalibrationOptions& o, const RecordInfo& info) {
  auto bad = [](const std::string& m) { throw CalibrationError(m); };
  if (!o.site)
    bad("the site is missing: give --latitude, --longitude and --height (the record's header does not state them)");
  if (!(info.dt > 0.0) || !std::isfinite(info.dt)) bad("the record's sampling interval must be positive");
  const double lat = o.site->lat;
  if (!std::isfinite(lat) || std::abs(lat) > 89.0 * units::deg)
    bad(fmt::format("latitude {:.6g} deg: a static calibration needs |latitude| < 89 deg (heading from Earth rate)",
                    lat / units::deg));
  if (o.gravity != 0.0) {
    const double gamma = earth::normal_gravity(lat, o.site->h);
    if (!std::isfinite(o.gravity) || std::abs(o.gravity - gamma) > 0.01)
      bad(fmt::format("gravity {} m/s^2 differs from normal gravity at the site ({:.6f} m/s^2) by more than any real "
                      "anomaly (0.01 m/s^2): check its unit, or give 0 for normal gravity",
                      o.gravity, gamma));
  }
  if (o.samples_per_update < 1 || o.samples_per_update > 4) bad("samples per strapdown update must be 1 to 4");
  const double upd = info.dt * o.samples_per_update;
  const double ratio = o.measurement_interval / upd;
  if (!(o.measurement_interval > 0.0) || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio || std::round(ratio) < 1)
    bad(fmt::format("the measurement interval {} s must be a whole multiple of the strapdown update {} s",
                    o.measurement_interval, upd));
  if (o.max_passes < 1 || o.max_passes > 20 || o.min_passes < 1 || o.min_passes > o.max_passes)
    bad("passes: 1 <= min passes <= max passes <= 20");
  if (!(o.tolerance > 0.0)) bad("the convergence tolerance must be > 0");
  if (!(o.velocity_noise > 0.0) || !(o.position_noise > 0.0)) bad("measurement noise must be > 0");
  if (!(o.min_static > 0.0) || !(o.coarse_time > 0.0)) bad("the static start and coarse alignment must be > 0 s");
  if (!(o.rest_threshold > 0.0)) bad("the rest threshold must be > 0");
  if (const std::string r = o.rest_detector.invalid_reason(); !r.empty()) bad("rest detector: " + r);
  if (!(o.curve_interval >= 0.0)) bad("the curve interval must be >= 0");
  const PriorSigma& p = o.prior;
  for (double v : {p.tilt, p.heading, p.velocity, p.position, p.gyro_bias, p.accel_bias, p.scale_factor,
                   p.misalignment, p.nonlinearity, p.lever_arm, p.time_offset})
    if (!(v > 0.0) || !std::isfinite(v)) bad("every prior sigma must be positive and finite");
}

// Prior covariance of a layout (diagonal).
LayoutMat prior_covariance(const StateLayout& L, const PriorSigma& p, const earth::Geodetic& site) {
  LayoutVec sd = LayoutVec::Zero(L.size());
  sd.segment<3>(L.att()) << p.tilt, p.tilt, p.heading;
  sd.segment<3>(L.vel()).setConstant(p.velocity);
  if (L.pos() >= 0) {
    sd(L.pos()) = p.position / (earth::meridian_radius(site.lat) + site.h);
    sd(L.pos() + 1) = p.position / ((earth::prime_vertical_radius(site.lat) + site.h) * std::cos(site.lat));
    sd(L.pos() + 2) = p.position;
  }
  sd.segment<3>(L.gyro_bias()).setConstant(p.gyro_bias);
  sd.segment<3>(L.accel_bias()).setConstant(p.accel_bias);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      const double v = r == c ? p.scale_factor : p.misalignment;
      if (const int i = L.gyro_matrix_index(r, c); i >= 0) sd(i) = v;
      if (const int i = L.accel_matrix_index(r, c); i >= 0) sd(i) = v;
    }
  if (L.nonlinearity() >= 0) sd.segment<3>(L.nonlinearity()).setConstant(p.nonlinearity);
  for (int k = 0; k < 9; ++k)
    if (const int i = L.lever_index(k / 3, k % 3); i >= 0) sd(i) = p.lever_arm;
  if (L.time_offset() >= 0) sd(L.time_offset()) = p.time_offset;
  return sd.cwiseAbs2().asDiagonal();
}

// Attitude at the end of the static start (the IMU rests, so also at its beginning):
// coarse alignment on its first part, then the fine alignment over all of it. Fed the static
// start's samples one by one (a record's samples first to last, from `first` to `last`).
class StaticAligner {
 public:
  StaticAligner(const CalibrationOptions& o, double dt, const ImuErrorModel& cal, double gravity_offset,
                std::int64_t first, std::int64_t last)
      : o_(o), dt_(dt), gravity_offset_(gravity_offset), comp_(cal, dt), n_(last - first + 1),
        n_coarse_(std::min<std::int64_t>(n_, std::max<std::int64_t>(1, samples_in(o.coarse_time, dt)))) {
    head_.reserve(static_cast<size_t>(n_coarse_));
  }
  bool done() const { return k_ >= n_; }
  void push(ImuSample s) {
    comp_.apply(&s);
    if (k_ < n_coarse_) {
      ca_.push(s.dtheta, s.dv);
      head_.push_back(s);
      if (k_ + 1 == n_coarse_) start_fine();
    } else {
      fa_->push(s.dtheta, s.dv);
    }
    ++k_;
  }
  Mat3 result() const {
    if (!done()) throw CalibrationError("the record ends inside its static start");
    if (!fa_) throw CalibrationError("the static start is shorter than one sample: give a longer one");
    return q2m(fa_->result().q_n_p);
  }

 private:
  void start_fine() {
    const Mat3 C0 = ca_.C_n_p(o_.site->lat, dt_);
    nav::FineAlignmentOptions fo;
    fo.samples_per_update = o_.samples_per_update;
    fo.angle_random_walk = o_.noise.gyro_arw;
    fo.velocity_random_walk = o_.noise.accel_vrw;
    fo.gravity_offset = gravity_offset_;
    fa_.emplace(C0, *o_.site, dt_, fo);
    for (const ImuSample& x : head_) fa_->push(x.dtheta, x.dv);
    std::vector<ImuSample>().swap(head_);
  }
  const CalibrationOptions& o_;
  double dt_, gravity_offset_;
  imu::Compensator comp_;
  std::int64_t n_, n_coarse_, k_ = 0;
  std::vector<ImuSample> head_;
  nav::CoarseAligner ca_;
  std::optional<nav::FineAligner> fa_;
};

// What every record of a pass measures: the velocity rows, and the position rows if asked.
struct Measurement {
  std::array<int, 6> idx{};
  Vec<6> r = Vec<6>::Zero();
  int rows = 0;
  bool position = false;
};

Measurement pass_measurement(const CalibrationOptions& o, const StateLayout& L, const earth::Geodetic& site) {
  Measurement m;
  for (int i = 0; i < 3; ++i) {
    m.idx[static_cast<size_t>(m.rows)] = L.vel() + i;
    m.r(m.rows++) = o.velocity_noise * o.velocity_noise;
  }
  m.position = o.measure_position && L.pos() >= 0;
  if (m.position) {
    const double rm = earth::meridian_radius(site.lat) + site.h;
    const double rn = (earth::prime_vertical_radius(site.lat) + site.h) * std::cos(site.lat);
    const double s[3] = {o.position_noise / rm, o.position_noise / rn, o.position_noise};
    for (int i = 0; i < 3; ++i) {
      m.idx[static_cast<size_t>(m.rows)] = L.pos() + i;
      m.r(m.rows++) = s[i] * s[i];
    }
  }
  return m;
}

// One record's navigator through a pass: the compensation with the estimates so far, the
// strapdown from the aligned attitude at the site, and the rotation over each window.
class PassNavigator {
 public:
  PassNavigator(const CalibrationOptions& o, double dt, const ImuErrorModel& cal, const Mat3& C_n_p0, double gravity)
      : comp_(cal, dt), sd_(initial(o, C_n_p0), dt, strapdown_options(o, gravity)) {}

  // Compensate s in place and step the navigator; returns the attitude C_n_p at mid-sample:
  // the navigator's, turned by the increments not yet integrated.
  Mat3 step(ImuSample* s) {
    comp_.apply(s);
    const Mat3 C = q2m(sd_.state().q_n_p) * (Mat3::Identity() + skew(pending_ + 0.5 * s->dtheta));
    pending_ += s->dtheta;
    window_dtheta_ += s->dtheta;
    if (sd_.push(s->dtheta, s->dv)) pending_.setZero();
    return C;
  }
  Vec3 angular_acceleration() const { return comp_.angular_acceleration(); }
  // Whether the IMU rested over the window just ended (|mean ω| below rest_rate); starts the next.
  bool rested(double window_time, double rest_rate) {
    const bool r = window_dtheta_.norm() / window_time < rest_rate;
    window_dtheta_.setZero();
    return r;
  }
  Vec<6> measurement(const Measurement& m, const earth::Geodetic& site) const {
    const nav::NavState& ns = sd_.state();
    Vec<6> z = Vec<6>::Zero();
    z.head<3>() = ns.v_n;
    if (m.position) z.segment<3>(3) << ns.pos.lat - site.lat, ns.pos.lon - site.lon, ns.pos.h - site.h;
    return z;
  }
  // Feedback of the navigation errors: C_n_p = (I − [φ×])⁻¹·C_n'_p, v −= δv, p −= δp.
  void feedback(const LayoutVec& x, const StateLayout& L) {
    nav::NavState ns = sd_.state();
    ns.q_n_p = (rv2q(Vec3(x.segment<3>(L.att()))) * ns.q_n_p).normalized();
    ns.v_n -= x.segment<3>(L.vel());
    if (L.pos() >= 0) {
      ns.pos.lat -= x(L.pos());
      ns.pos.lon -= x(L.pos() + 1);
      ns.pos.h -= x(L.pos() + 2);
    }
    sd_.set_state(ns);
  }
  const nav::NavState& state() const { return sd_.state(); }

 private:
  static nav::NavState initial(const CalibrationOptions& o, const Mat3& C_n_p0) {
    nav::NavState init;
    init.q_n_p = m2q(C_n_p0);
    init.pos = *o.site;
    return init;
  }
  static nav::StrapdownOptions strapdown_options(const CalibrationOptions& o, double gravity) {
    nav::StrapdownOptions so;
    so.samples_per_update = o.samples_per_update;
    so.vertical = nav::VerticalChannel::kFree;  // the zero-velocity measurement holds it, as the model has it
    so.earth_refresh_angle = so.earth_refresh_height = 0.0;  // gravity at the computed height: the model's gradient
    so.gravity_offset = gravity - earth::normal_gravity(o.site->lat, o.site->h);
    return so;
  }
  imu::Compensator comp_;
  nav::Strapdown sd_;
  Vec3 pending_ = Vec3::Zero();        // Σ Δθ since the last strapdown update
  Vec3 window_dtheta_ = Vec3::Zero();  // Σ Δθ over the window (rest detection)
};

// A record's innovations over a pass: their NIS, and the run of updates far beyond the model.
struct NisWatch {
  int diverging = 0;
  double sum = 0.0;
  std::int64_t rows = 0;
  int measurements = 0;
};

// A batch's pass: every active record's state, covariance and navigator at the end.
struct PassOutput {
  std::vector<LayoutVec> x;               // per record
  std::vector<LayoutMat> P;               // per record: record 0's, or the record's own if it never shared
  std::vector<nav::NavState> final_state;
  std::vector<PassSummary> summary;
  ConvergenceCurves curves;               // record 0's
  int rest_disagreements = 0;             // windows whose rest some record judged otherwise than record 0
  double latest_share = 0.0;              // [s into the pass] when the last record took record 0's covariance
  int own_to_end = 0;                     // records that kept their own covariance to the end
};

// A batch of one record read from a SampleSource.
class SingleBank final : public SampleBank {
 public:
  explicit SingleBank(std::unique_ptr<imu::SampleSource> src) : src_(std::move(src)) {}
  bool next(ImuSample* out) override { return src_->next(*out); }

 private:
  std::unique_ptr<imu::SampleSource> src_;
};

// Largest |P_ii / Q_ii − 1| over the states: how far one covariance is from another.
double covariance_difference(const LayoutMat& P, const LayoutMat& Q) {
  double worst = 0.0;
  for (int i = 0; i < P.rows(); ++i) worst = std::max(worst, std::abs(P(i, i) / Q(i, i) - 1.0));
  return worst;
}

// One pass of the filter over the batch from sample `first` on, each record compensated with
// its cal. Record 0 drives the shared filter. Every other record starts the pass with a filter
// of its own and takes record 0's covariance once its own agrees with it within
// share_tolerance (relative, every variance): from then on it carries only its state, propagated
// by its own samples' terms (CalibrationFilter::add_sample_of, propagate) and updated with record
// 0's gains (update_other). A batch of one record is the calibration of that record.
PassOutput run_pass(const RecordBatch& batch, const CalibrationOptions& o, const StateLayout& L,
                    const std::vector<ImuErrorModel>& cal, const std::vector<Mat3>& C_n_p0, double gravity,
                    std::int64_t first, std::int64_t total, int pass, const std::vector<char>& active,
                    bool keep_curves, double share_tolerance) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t N = batch.info.size();
  const earth::Geodetic site = *o.site;
  const double dt = batch.info[0].dt;
  const int window = static_cast<int>(std::lround(o.measurement_interval / dt));
  const int n_nav = L.num_nav(), n_s = L.size() - n_nav;
  std::vector<std::optional<CalibrationFilter>> filters(N);  // [0]: the shared one; [j]: j's own until it shares
  for (std::size_t j = 0; j < N; ++j) {
    if (j > 0 && active[j] == 0) continue;
    filters[j].emplace(L, FilterSite{site.lat, site.h, gravity}, o.noise, window * dt, o.propagation);
    // Each pass starts from the estimates so far with the prior covariance, as the field's
    // calibration does: the passes then converge to where the data alone call for no further
    // correction (the maximum-likelihood point), not to a compromise with a zero-mean prior,
    // which would pull every well-determined state towards zero by (σ_post/σ_prior)².
    filters[j]->reset(LayoutVec::Zero(L.size()), prior_covariance(L, o.prior, site));
  }
  CalibrationFilter& kf = *filters[0];
  const Measurement meas = pass_measurement(o, L, site);
  const double rest_rate = earth::kOmegaIe + o.rest_threshold;

  std::vector<std::optional<PassNavigator>> navs(N);
  for (std::size_t j = 0; j < N; ++j)
    if (active[j] != 0) navs[j].emplace(o, dt, cal[j], C_n_p0[j], gravity);
  PassOutput out;
  out.x.assign(N, LayoutVec::Zero(L.size()));
  out.summary.assign(N, PassSummary{});
  for (std::size_t j = 0; j < N; ++j) {
    out.summary[j].pass = pass;
    out.summary[j].attitude = m2a(C_n_p0[j]);
  }
  std::vector<NisWatch> watch(N);
  // A record on the shared covariance propagates its own state with its own samples' terms: its
  // attitude differs from record 0's by its own alignment (arcminutes of heading after a short
  // static start), so record 0's Φ_ns applied to its sensor estimate would be off by that much.
  std::vector<CalibrationFilter::StateMoments> moments(N);
  auto covariance_of = [&](std::size_t j) -> const CalibrationFilter& { return filters[j] ? *filters[j] : kf; };

  std::unique_ptr<SampleBank> bank = batch.open_all();
  std::vector<ImuSample> s(N);
  for (std::int64_t k = 1; k < first; ++k)
    if (!bank->next(s.data())) throw CalibrationError("the record ends before the calibration starts");
  const LayoutVec cal_states = sensor_states(cal[0], L);
  double next_curve = 0.0;
  auto record_curve = [&](double t) {
    if (!keep_curves || o.curve_interval <= 0.0 || t + 1e-9 < next_curve) return;
    next_curve = t + o.curve_interval;
    LayoutVec est = kf.x();
    est.tail(n_s) += cal_states.tail(n_s);
    out.curves.t.push_back(t);
    out.curves.estimate.push_back(est);
    out.curves.sigma.push_back(kf.P().diagonal().cwiseMax(0.0).cwiseSqrt());
  };
  record_curve(0.0);

  // A record's update watched for divergence.
  auto watch_update = [&](std::size_t j, const UpdateStats& st, double t) {
    NisWatch& w = watch[j];
    ++w.measurements;
    w.sum += st.nis;
    w.rows += st.rows;
    if (st.nis > o.divergence_nis * st.rows) {
      if (++w.diverging >= o.divergence_count) {
        const double sv = std::sqrt(covariance_of(j).P()(L.vel(), L.vel()) + meas.r(0));
        throw BatchRecordError(
            static_cast<int>(j),
            fmt::format("the calibration filter diverges (pass {}, t = {:.1f} s): the velocity innovations reach "
                        "{:.3g} m/s against a predicted 1 sigma of {:.3g} m/s for {} updates in a row. The record "
                        "does not fit the model: check the site (latitude {:.4f} deg), gravity ({:.6f} m/s^2), the "
                        "record's units and axes, and that the base is static",
                        pass, t, st.innovation.head<3>().norm(), sv, w.diverging, site.lat / units::deg, gravity));
      }
    } else {
      w.diverging = 0;
    }
  };

  int in_window = 0;
  bool turned = false;  // the IMU has turned in this pass: no record shares before (see calibrate_batch)
  std::int64_t k = first - 1;  // samples read
  const std::int64_t progress_every = std::max<std::int64_t>(1, total / 200);
  while (bank->next(s.data())) {
    ++k;
    ++in_window;
    const double tau = (window - in_window + 0.5) * dt;
    for (std::size_t j = 0; j < N; ++j) {
      if (!navs[j]) continue;
      const Mat3 C = navs[j]->step(&s[j]);
      if (filters[j])
        filters[j]->add_sample(C, s[j].dtheta, s[j].dv, navs[j]->angular_acceleration(), dt, tau);
      else
        kf.add_sample_of(C, s[j].dtheta, s[j].dv, navs[j]->angular_acceleration(), dt, tau, out.x[j], &moments[j]);
    }
    if (in_window < window) continue;
    in_window = 0;
    for (std::size_t j = 0; j < N; ++j) {
      if (!navs[j]) continue;
      if (filters[j])
        filters[j]->predict();
      else
        kf.propagate(&out.x[j], &moments[j]);
    }
    const double t = static_cast<double>(k - first + 1) * dt;
    const bool rests = navs[0]->rested(window * dt, rest_rate);
    turned = turned || !rests;
    for (std::size_t j = 1; j < N; ++j)
      if (navs[j] && navs[j]->rested(window * dt, rest_rate) != rests) ++out.rest_disagreements;
    if (rests || o.measure_while_turning) {
      for (std::size_t j = 0; j < N; ++j) {
        if (!navs[j]) continue;
        UpdateStats st;
        const Vec<6> z = navs[j]->measurement(meas, site);
        try {
          st = filters[j] ? filters[j]->update(z, meas.idx, meas.rows, meas.r) : kf.update_other(z, &out.x[j]);
        } catch (const FilterError& e) {
          throw BatchRecordError(static_cast<int>(j), fmt::format("pass {}, t = {:.1f} s: {}", pass, t, e.what()));
        }
        watch_update(j, st, t);
        if (j == 0) record_curve(t);
        if (filters[j]) {
          navs[j]->feedback(filters[j]->x(), L);
          filters[j]->clear_navigation();
          if (j > 0 && turned && covariance_difference(filters[j]->P(), kf.P()) <= share_tolerance) {
            out.x[j] = filters[j]->x();  // from now on on record 0's covariance
            filters[j].reset();
            out.latest_share = std::max(out.latest_share, t);
          }
        } else {
          navs[j]->feedback(out.x[j], L);
          out.x[j].head(n_nav).setZero();
        }
      }
    } else {
      record_curve(t);
    }
    if (o.progress && (k % progress_every) < window)
      o.progress((pass - 1 + static_cast<double>(k - first) / static_cast<double>(total)) / o.max_passes);
  }
  if (watch[0].measurements == 0)
    throw BatchRecordError(
        0, fmt::format("the IMU never rests after its static start (no {} s window with |rate| below {:.3g} deg/h), "
                       "so there is no zero-velocity measurement: use a scheme with dwells, or measure while turning",
                       o.measurement_interval, rest_rate / units::deg_per_h));
  out.final_state.resize(N);
  out.P.resize(N);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  for (std::size_t j = 0; j < N; ++j) {
    if (!navs[j]) continue;
    if (filters[j]) {
      out.x[j] = filters[j]->x();
      out.P[j] = filters[j]->P();
      if (j > 0) ++out.own_to_end;
    } else {
      out.P[j] = kf.P();
    }
    out.final_state[j] = navs[j]->state();
    out.summary[j].measurements = watch[j].measurements;
    out.summary[j].mean_nis = watch[j].rows > 0 ? watch[j].sum / static_cast<double>(watch[j].rows) : 0.0;
    out.summary[j].seconds = seconds;
  }
  return out;
}
}  // namespace

namespace {
// The static start's end from the rests and turns of the samples after `begin` (detect_static_end).
double static_end_of(const imu::MotionSegments& m, double begin, const imu::RestDetectorOptions& rest) {
  if (m.end - m.start < rest.window)
    throw CalibrationError(fmt::format("the record is shorter than {:g} s after the static start's beginning",
                                       rest.window));
  if (m.turns.empty())
    throw CalibrationError(fmt::format(
        "the IMU does not turn in the first {:.0f} s (no {:g}-s window turns by more than {:g} deg): a calibration "
        "needs a rotation scheme (the static start ends where the turntable first turns)",
        m.end - m.start, rest.window, rest.turn_angle / units::deg));
  const double rest_end = m.initial_rest_end();
  if (rest_end - m.start < rest.window) {
    const imu::Turn& t = m.turns.front();
    if (m.turns.size() > 1 || t.end < m.end)
      throw CalibrationError(fmt::format(
          "the record has no static start to align on: the IMU turns from t = {:.1f} s on ({:.3g} deg by t = {:.1f} "
          "s) and first rests at t = {:.1f} s; give the static start around a rest (--align-start, --align-length)",
          begin, t.angle() / units::deg, t.end, t.end));
    throw CalibrationError(fmt::format(
        "the IMU never rests: it turns from t = {:.1f} s to the end of the {:.0f} s examined; a calibration needs "
        "a static start and dwells",
        begin, m.end - m.start));
  }
  // One window's guard before the turn: PSINS-style smoothed rotations start softly.
  return std::max(begin, rest_end - rest.window);
}

constexpr double kStaticLookAhead = 1800.0;  // [s]: the rest detector looks at most 30 min ahead
// Samples between two calls of CalibrationOptions::progress while the static start is read: it
// is also the caller's stop, and a batch of many records reads it slowly.
constexpr std::int64_t kProgressSamples = 1024;
}  // namespace

double detect_static_end(imu::SampleSource& src, const RecordInfo& info, double begin,
                         const imu::RestDetectorOptions& rest) {
  const std::int64_t first = samples_in(begin, info.dt) + 1;
  ImuSample s;
  if (!skip_to(src, first, &s)) throw CalibrationError("the record ends before the static start's beginning");
  imu::RestDetector det(info.dt, rest);
  const std::int64_t max_samples = samples_in(kStaticLookAhead, info.dt);
  // Times from the record's first sample (the detector uses no time stamps of the file).
  std::int64_t n = 0;
  while (n < max_samples && src.next(s)) {
    ++n;
    s.t = begin + static_cast<double>(n) * info.dt;
    det.push(s);
  }
  return static_end_of(det.segments(), begin, rest);
}

LayoutVec sensor_states(const ImuErrorModel& cal, const StateLayout& L) {
  LayoutVec x = LayoutVec::Zero(L.size());
  const imu::ErrorMask on = cal.active();
  auto has = [&](imu::ErrorTerm t) { return (on & t) != 0; };
  if (has(imu::kGyroBias)) x.segment<3>(L.gyro_bias()) = cal.gyro.bias;
  if (has(imu::kAccelBias)) x.segment<3>(L.accel_bias()) = cal.accel.bias;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      const bool diag = r == c;
      if (const int i = L.gyro_matrix_index(r, c);
          i >= 0 && has(diag ? imu::kGyroScaleFactor : imu::kGyroMisalignment))
        x(i) = cal.gyro.E(r, c);
      if (const int i = L.accel_matrix_index(r, c);
          i >= 0 && has(diag ? imu::kAccelScaleFactor : imu::kAccelMisalignment))
        x(i) = cal.accel.K(r, c);
    }
  if (L.nonlinearity() >= 0 && has(imu::kAccelNonlinearity)) x.segment<3>(L.nonlinearity()) = cal.accel.nonlinearity;
  if (has(imu::kAccelLeverArm))
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        if (const int i = L.lever_index(k, j); i >= 0) x(i) = cal.accel.lever_arm(j, k);
  if (L.time_offset() >= 0 && has(imu::kAccelTimeOffset)) x(L.time_offset()) = cal.accel.time_offset;
  return x;
}

void apply_correction(const StateLayout& L, const LayoutVec& dx, ImuErrorModel* cal) {
  const Mat3 I = Mat3::Identity();
  Mat3 dE = Mat3::Zero(), dK = Mat3::Zero();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      if (const int i = L.gyro_matrix_index(r, c); i >= 0) dE(r, c) = dx(i);
      if (const int i = L.accel_matrix_index(r, c); i >= 0) dK(r, c) = dx(i);
    }
  imu::GyroErrors& g = cal->gyro;
  imu::AccelErrors& a = cal->accel;
  // The residual errors are those of the compensated data: ω_c = (I + E)⁻¹(ω̃ − ε), so the
  // sensor's are I + E' = (I + E)(I + δE) and ε' = ε + (I + E)·δε.
  g.bias += (I + g.E) * Vec3(dx.segment<3>(L.gyro_bias()));
  a.bias += (I + a.K) * Vec3(dx.segment<3>(L.accel_bias()));
  g.E = (I + g.E) * (I + dE) - I;
  a.K = (I + a.K) * (I + dK) - I;
  if (L.nonlinearity() >= 0) a.nonlinearity += dx.segment<3>(L.nonlinearity());
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      if (const int i = L.lever_index(k, j); i >= 0) a.lever_arm(j, k) += dx(i);
  if (L.time_offset() >= 0) a.time_offset += dx(L.time_offset());
  imu::ErrorMask m = imu::kGyroBias | imu::kAccelBias | imu::kGyroScaleFactor | imu::kGyroMisalignment |
                     imu::kAccelScaleFactor | imu::kAccelMisalignment;
  if (L.nonlinearity() >= 0) m |= imu::kAccelNonlinearity;
  if (L.options().lever_arms) m |= imu::kAccelLeverArm;
  if (L.time_offset() >= 0) m |= imu::kAccelTimeOffset;
  cal->mask |= m;
}

ImuErrorModel in_layout_form(const ImuErrorModel& truth, const filter::LayoutOptions& lo) {
  ImuErrorModel m = truth;
  const Mat3 I = Mat3::Identity();
  const imu::ErrorMask on = truth.active();
  Mat3 E = Mat3::Zero(), K = Mat3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if ((on & (i == j ? imu::kGyroScaleFactor : imu::kGyroMisalignment)) != 0) E(i, j) = truth.gyro.E(i, j);
      if ((on & (i == j ? imu::kAccelScaleFactor : imu::kAccelMisalignment)) != 0) K(i, j) = truth.accel.K(i, j);
    }
  // Frame p' = R·p with (I + M_ref)·Rᵀ lower triangular: from the QR decomposition of
  // (I + M_ref)ᵀ = Q·U, (I + M_ref) = Uᵀ·Qᵀ, so Rᵀ = Q (signs chosen so diag(U) > 0).
  const Mat3 M = (lo.reference == filter::ReferenceTriad::kGyro ? E : K) + I;
  Eigen::HouseholderQR<Mat3> qr(M.transpose());
  Mat3 Q = qr.householderQ();
  const Mat3 U = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int k = 0; k < 3; ++k)
    if (U(k, k) < 0) Q.col(k) = -Q.col(k);
  const Mat3 R = Q.transpose();  // v_p' = R·v_p
  m.gyro.E = (I + E) * R.transpose() - I;
  m.accel.K = (I + K) * R.transpose() - I;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < c; ++r) {
      // Exactly zero above the diagonal (the decomposition leaves rounding there).
      if (lo.reference == filter::ReferenceTriad::kGyro)
        m.gyro.E(r, c) = 0.0;
      else
        m.accel.K(r, c) = 0.0;
    }
  if ((on & imu::kAccelLeverArm) != 0) {
    const Vec3 r0 = truth.accel.lever_arm.col(lo.lever_reference);
    for (int k = 0; k < 3; ++k) m.accel.lever_arm.col(k) = R * (truth.accel.lever_arm.col(k) - r0);
  }
  m.mask |= imu::kGyroScaleFactor | imu::kGyroMisalignment | imu::kAccelScaleFactor | imu::kAccelMisalignment;
  return m;
}

GroupErrors group_errors(const ImuErrorModel& estimate, const ImuErrorModel& truth, const filter::LayoutOptions& lo) {
  const ImuErrorModel e = in_layout_form(estimate, lo), t = in_layout_form(truth, lo);
  auto off = [](const Mat3& M) {
    Mat3 o = M;
    o.diagonal().setZero();
    return o.cwiseAbs().maxCoeff();
  };
  GroupErrors g;
  g.gyro_scale_factor = (e.gyro.E - t.gyro.E).diagonal().cwiseAbs().maxCoeff();
  g.gyro_misalignment = off(e.gyro.E - t.gyro.E);
  g.accel_scale_factor = (e.accel.K - t.accel.K).diagonal().cwiseAbs().maxCoeff();
  g.accel_misalignment = off(e.accel.K - t.accel.K);
  g.gyro_bias = (e.gyro.bias - t.gyro.bias).cwiseAbs().maxCoeff();
  g.accel_bias = (e.accel.bias - t.accel.bias).cwiseAbs().maxCoeff();
  g.nonlinearity = (e.accel.nonlinearity - t.accel.nonlinearity).cwiseAbs().maxCoeff();
  g.lever_arm = (e.accel.lever_arm - t.accel.lever_arm).cwiseAbs().maxCoeff();
  g.time_offset = std::abs(e.accel.time_offset - t.accel.time_offset);
  return g;
}

StateUnit state_unit(const StateLayout& L, int i) {
  const std::string& n = L.name(i);
  if (n.rfind("phi_", 0) == 0) return {"arcsec", units::arcsec};
  if (n.rfind("dv_", 0) == 0) return {"m/s", 1.0};
  if (n == "dL" || n == "dlambda") return {"arcsec", units::arcsec};
  if (n == "dh") return {"m", 1.0};
  if (n.rfind("eps_", 0) == 0) return {"deg/h", units::deg_per_h};
  if (n.rfind("nabla_", 0) == 0) return {"ug", units::ug};
  if (n.rfind("dS", 0) == 0) return {"ppm", units::ppm};
  if (n.rfind("dM", 0) == 0) return {"arcsec", units::arcsec};
  if (n.rfind("Ka2_", 0) == 0) return {"ug/g^2", units::ug_per_g2};
  if (n == "tGA") return {"ms", 1e-3};
  if (n.size() == 4 && n[0] == 'r' && n[2] == '_') return {"cm", units::cm};
  return {"1", 1.0};
}

FilterNoise filter_noise_of(const ImuErrorModel& m) {
  FilterNoise n;
  n.gyro_arw = m.gyro.angle_random_walk.maxCoeff();
  n.accel_vrw = m.accel.velocity_random_walk.maxCoeff();
  n.gyro_bias_rw = m.gyro.rate_random_walk.maxCoeff();
  n.accel_bias_rw = m.accel.random_walk.maxCoeff();
  return n;
}

namespace {
// A record held in memory, read from its start.
class HeldRecord final : public imu::SampleSource {
 public:
  explicit HeldRecord(std::shared_ptr<const std::vector<ImuSample>> samples) : samples_(std::move(samples)) {}
  bool next(ImuSample& out) override {
    if (k_ >= samples_->size()) return false;
    out = (*samples_)[k_++];
    return true;
  }

 private:
  std::shared_ptr<const std::vector<ImuSample>> samples_;
  std::size_t k_ = 0;
};
}  // namespace

CalibrationResult calibrate(const RecordOpener& open, const RecordInfo& info, const CalibrationOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  check_options(options, info);
  // The record's length. The record is kept in memory as it is counted (when it fits
  // options.record_memory): every later pass then reads memory instead of decoding a file or
  // simulating again, with the same samples.
  std::int64_t total = 0;
  auto kept = std::make_shared<std::vector<ImuSample>>();
  {
    const std::size_t most = options.record_memory / sizeof(ImuSample);
    bool keep = most > 0;
    std::unique_ptr<imu::SampleSource> src = open();
    ImuSample s;
    while (src->next(s)) {
      ++total;
      if (options.progress && total % kProgressSamples == 0) options.progress(0.0);  // the caller's stop
      if (!keep) continue;
      if (kept->size() < most) {
        kept->push_back(s);
      } else {
        keep = false;
        std::vector<ImuSample>().swap(*kept);
      }
    }
    if (!keep) kept.reset();
  }
  RecordBatch one;
  const RecordOpener read = kept ? RecordOpener([kept] { return std::make_unique<HeldRecord>(kept); }) : open;
  one.info = {info};
  one.samples = total;
  one.open_all = [read] { return std::make_unique<SingleBank>(read()); };
  CalibrationResult res = std::move(calibrate_batch(one, options).front());
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

std::vector<CalibrationResult> calibrate_batch(const RecordBatch& batch, const CalibrationOptions& options,
                                               BatchSummary* summary, double share_tolerance) {
  if (!(share_tolerance >= 0.0)) throw std::invalid_argument("calibrate_batch: the share tolerance must be >= 0");
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t N = batch.info.size();
  if (N == 0 || !batch.open_all)
    throw std::invalid_argument("calibrate_batch: the records' info, and a reader of them all");
  check_options(options, batch.info[0]);
  for (const RecordInfo& i : batch.info)
    if (i.dt != batch.info[0].dt || i.t0 != batch.info[0].t0)
      throw std::invalid_argument("calibrate_batch: the records of a batch share their sampling");
  if (N > 1 && options.propagation != Propagation::kFast)
    throw std::invalid_argument("calibrate_batch: a shared covariance needs the fast propagation");
  const StateLayout L(options.states);
  CalibrationOptions o = options;
  const earth::Geodetic site = *o.site;
  if (o.gravity == 0.0) o.gravity = earth::normal_gravity(site.lat, site.h);
  const double gravity_offset = o.gravity - earth::normal_gravity(site.lat, site.h);
  const double dt = batch.info[0].dt;
  const std::int64_t total = batch.samples;
  const double duration = static_cast<double>(total) * dt;

  // The static start of each record (they all begin it at the same sample), found on all the
  // records at once.
  const double begin = std::max(0.0, o.static_begin);
  const std::int64_t first = samples_in(begin, dt) + 1;
  std::vector<double> end(N, begin);
  auto open_at_first = [&](const char* what) {
    std::unique_ptr<SampleBank> bank = batch.open_all();
    std::vector<ImuSample> s(N);
    for (std::int64_t k = 1; k < first; ++k)
      if (!bank->next(s.data())) throw BatchRecordError(0, std::string("the record ends before ") + what);
    return bank;
  };
  if (!o.initial_attitude) {
    if (o.static_end >= 0.0) {
      end.assign(N, o.static_end);
    } else {
      std::unique_ptr<SampleBank> bank = open_at_first("the static start's beginning");
      std::vector<imu::RestDetector> det(N, imu::RestDetector(dt, o.rest_detector));
      std::vector<ImuSample> s(N);
      const std::int64_t max_samples = samples_in(kStaticLookAhead, dt);
      for (std::int64_t n = 1; n <= max_samples && bank->next(s.data()); ++n) {
        if (o.progress && n % kProgressSamples == 0) o.progress(0.0);  // the caller's stop, read often
        for (std::size_t j = 0; j < N; ++j) {
          s[j].t = begin + static_cast<double>(n) * dt;  // times from the record's first sample
          det[j].push(s[j]);
        }
      }
      for (std::size_t j = 0; j < N; ++j) {
        try {
          end[j] = static_end_of(det[j].segments(), begin, o.rest_detector);
        } catch (const CalibrationError& e) {
          throw BatchRecordError(static_cast<int>(j), e.what());
        }
      }
    }
    for (std::size_t j = 0; j < N; ++j) {
      if (end[j] - begin < o.min_static)
        throw BatchRecordError(static_cast<int>(j), fmt::format(
            "the static start is too short to align on: {:.1f} s at rest from t = {:.1f} s, at least {:.0f} s "
            "needed (the IMU turns at t = {:.1f} s)",
            end[j] - begin, begin, o.min_static, end[j]));
      if (duration - begin < 2.0 * o.measurement_interval + (end[j] - begin))
        throw BatchRecordError(static_cast<int>(j), fmt::format(
            "the record is too short: {:.1f} s, and the calibration starts at {:.1f} s", duration, begin));
    }
  }
  if (o.initial_attitude && duration - begin < 2.0 * o.measurement_interval)
    throw BatchRecordError(0, fmt::format("the record is too short: {:.1f} s, and the calibration starts at {:.1f} s",
                                          duration, begin));

  std::vector<CalibrationResult> res(N);
  std::vector<ImuErrorModel> cal(N, imu::perfect_imu());
  for (ImuErrorModel& c : cal) c.name = "calibration";
  std::vector<char> active(N, 1);  // not yet converged (record 0 runs on while any other does)
  std::vector<Mat3> C0(N, Mat3::Identity());
  const int n_nav = L.num_nav();
  int disagreements = 0, passes = 0, own_to_end = 0;
  double latest_share = 0.0;
  for (int pass = 1; pass <= o.max_passes; ++pass) {
    std::vector<char> run = active;
    run[0] = 1;
    if (o.initial_attitude) {
      C0.assign(N, *o.initial_attitude);
    } else {
      // Every running record aligned on its own static start, all read at once.
      std::vector<std::optional<StaticAligner>> al(N);
      for (std::size_t j = 0; j < N; ++j)
        if (run[j] != 0) al[j].emplace(o, dt, cal[j], gravity_offset, first, samples_in(end[j], dt));
      std::unique_ptr<SampleBank> bank = open_at_first("its static start");
      std::vector<ImuSample> s(N);
      auto aligning = [&] { return std::any_of(al.begin(), al.end(), [](const auto& a) { return a && !a->done(); }); };
      for (std::int64_t n = 1; aligning() && bank->next(s.data()); ++n) {
        if (o.progress && n % kProgressSamples == 0) o.progress((pass - 1.0) / o.max_passes);
        for (std::size_t j = 0; j < N; ++j)
          if (al[j] && !al[j]->done()) al[j]->push(s[j]);
      }
      for (std::size_t j = 0; j < N; ++j) {
        if (!al[j]) continue;
        try {
          C0[j] = al[j]->result();
        } catch (const CalibrationError& e) {
          throw BatchRecordError(static_cast<int>(j), e.what());
        }
      }
    }
    PassOutput po = run_pass(batch, o, L, cal, C0, o.gravity, first, total - first + 1, pass, run, true,
                             share_tolerance);
    disagreements += po.rest_disagreements;
    latest_share = std::max(latest_share, po.latest_share);
    own_to_end += po.own_to_end;
    passes = pass;
    for (std::size_t j = 0; j < N; ++j) {
      if (run[j] == 0) continue;
      // The pass's correction, relative to its 1σ.
      double worst = 0.0;
      int worst_i = n_nav;
      for (int i = n_nav; i < L.size(); ++i) {
        const double sd = std::sqrt(std::max(po.P[j](i, i), 0.0));
        const double rel = sd > 0.0 ? std::abs(po.x[j](i)) / sd : 0.0;
        if (rel > worst) worst = rel, worst_i = i;
      }
      apply_correction(L, po.x[j], &cal[j]);
      if (active[j] == 0) continue;  // record 0 after its own convergence: it drives the others only
      CalibrationResult& r = res[j];
      po.summary[j].correction = worst;
      po.summary[j].largest = L.name(worst_i);
      r.passes.push_back(po.summary[j]);
      r.covariance = po.P[j];
      if (j == 0) r.curves = std::move(po.curves);
      r.sigma = po.P[j].diagonal().cwiseMax(0.0).cwiseSqrt();
      r.estimate = po.x[j];  // navigation states: the last estimate before its feedback
      r.final_state = po.final_state[j];
      r.calibration = cal[j];
      if (pass >= o.min_passes && worst < o.tolerance) {
        r.converged = true;
        active[j] = 0;
      }
    }
    if (std::none_of(active.begin(), active.end(), [](char a) { return a != 0; })) break;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  for (std::size_t j = 0; j < N; ++j) {
    CalibrationResult& r = res[j];
    r.layout = L;
    const LayoutVec cs = sensor_states(r.calibration, L);
    r.estimate.tail(L.size() - n_nav) = cs.tail(L.size() - n_nav);
    r.estimate.head(n_nav).setZero();
    r.static_begin = begin;
    r.static_end = o.initial_attitude ? begin : end[j];
    r.samples = total;
    r.duration = duration;
    r.record = batch.info[j];
    r.options = o;
    r.options.progress = nullptr;
    r.seconds = seconds / static_cast<double>(N);
  }
  if (summary) {
    summary->passes = passes;
    summary->rest_disagreements = disagreements;
    summary->latest_share = latest_share;
    summary->own_to_end = own_to_end;
  }
  return res;
}

}  // namespace rinskit::calib
