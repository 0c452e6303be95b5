#include "rinskit/calib/calibration.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <chrono>
#include <cmath>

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
// coarse alignment on its first part, then the fine alignment over all of it.
Mat3 align_static(const RecordOpener& open, const RecordInfo& info, const CalibrationOptions& o,
                  const ImuErrorModel& cal, double gravity_offset, std::int64_t first, std::int64_t last) {
  std::unique_ptr<imu::SampleSource> src = open();
  ImuSample s;
  if (!skip_to(*src, first, &s)) throw CalibrationError("the record ends before its static start");
  imu::Compensator comp(cal, info.dt);
  const std::int64_t n = last - first + 1;
  const std::int64_t n_coarse = std::min<std::int64_t>(n, std::max<std::int64_t>(1, samples_in(o.coarse_time, info.dt)));
  std::vector<ImuSample> head;
  head.reserve(static_cast<size_t>(n_coarse));
  nav::CoarseAligner ca;
  for (std::int64_t k = 0; k < n_coarse; ++k) {
    if (!src->next(s)) throw CalibrationError("the record ends inside its static start");
    comp.apply(&s);
    ca.push(s.dtheta, s.dv);
    head.push_back(s);
  }
  const Mat3 C0 = ca.C_n_p(o.site->lat, info.dt);
  nav::FineAlignmentOptions fo;
  fo.samples_per_update = o.samples_per_update;
  fo.angle_random_walk = o.noise.gyro_arw;
  fo.velocity_random_walk = o.noise.accel_vrw;
  fo.gravity_offset = gravity_offset;
  nav::FineAligner fa(C0, *o.site, info.dt, fo);
  for (const ImuSample& x : head) fa.push(x.dtheta, x.dv);
  for (std::int64_t k = n_coarse; k < n; ++k) {
    if (!src->next(s)) throw CalibrationError("the record ends inside its static start");
    comp.apply(&s);
    fa.push(s.dtheta, s.dv);
  }
  return q2m(fa.result().q_n_p);
}

struct PassOutput {
  LayoutVec x;
  LayoutMat P;
  nav::NavState final_state;
  PassSummary summary;
  ConvergenceCurves curves;
};

// One pass of the filter over the record from sample `first` on, compensating with cal.
PassOutput run_pass(const RecordOpener& open, const RecordInfo& info, const CalibrationOptions& o,
                    const StateLayout& L, const ImuErrorModel& cal, const Mat3& C_n_p0, double gravity,
                    std::int64_t first, std::int64_t total, int pass, bool keep_curves) {
  const auto t_start = std::chrono::steady_clock::now();
  const earth::Geodetic site = *o.site;
  const double dt = info.dt;
  const int window = static_cast<int>(std::lround(o.measurement_interval / dt));
  CalibrationFilter kf(L, FilterSite{site.lat, site.h, gravity}, o.noise, window * dt, o.propagation);
  // Each pass starts from the estimates so far with the prior covariance, as the field's
  // calibration does: the passes then converge to where the data alone call for no further
  // correction (the maximum-likelihood point), not to a compromise with a zero-mean prior,
  // which would pull every well-determined state towards zero by (σ_post/σ_prior)².
  kf.reset(LayoutVec::Zero(L.size()), prior_covariance(L, o.prior, site));

  nav::StrapdownOptions so;
  so.samples_per_update = o.samples_per_update;
  so.vertical = nav::VerticalChannel::kFree;  // the zero-velocity measurement holds it, as the model has it
  so.earth_refresh_angle = so.earth_refresh_height = 0.0;  // gravity at the computed height: the model's gradient
  so.gravity_offset = gravity - earth::normal_gravity(site.lat, site.h);
  nav::NavState init;
  init.q_n_p = m2q(C_n_p0);
  init.pos = site;
  nav::Strapdown sd(init, dt, so);
  imu::Compensator comp(cal, dt);

  std::array<int, 6> idx{};
  Vec<6> r = Vec<6>::Zero();
  int rows = 0;
  for (int i = 0; i < 3; ++i) {
    idx[static_cast<size_t>(rows)] = L.vel() + i;
    r(rows++) = o.velocity_noise * o.velocity_noise;
  }
  const bool measure_pos = o.measure_position && L.pos() >= 0;
  if (measure_pos) {
    const double rm = earth::meridian_radius(site.lat) + site.h;
    const double rn = (earth::prime_vertical_radius(site.lat) + site.h) * std::cos(site.lat);
    const double s[3] = {o.position_noise / rm, o.position_noise / rn, o.position_noise};
    for (int i = 0; i < 3; ++i) {
      idx[static_cast<size_t>(rows)] = L.pos() + i;
      r(rows++) = s[i] * s[i];
    }
  }
  const double rest_rate = earth::kOmegaIe + o.rest_threshold;

  std::unique_ptr<imu::SampleSource> src = open();
  ImuSample s;
  if (!skip_to(*src, first, &s)) throw CalibrationError("the record ends before the calibration starts");
  PassOutput out;
  out.summary.pass = pass;
  const Vec3 att0 = m2a(C_n_p0);
  out.summary.attitude = att0;
  const int n_nav = L.num_nav(), n_s = L.size() - n_nav;
  const LayoutVec cal_states = sensor_states(cal, L);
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

  Vec3 pending = Vec3::Zero();     // Σ Δθ since the last strapdown update
  Vec3 window_dtheta = Vec3::Zero();  // Σ Δθ over the window (rest detection)
  int in_window = 0;
  std::int64_t k = first - 1;  // samples read
  int diverging = 0;
  double nis_sum = 0.0;
  std::int64_t nis_rows = 0;
  const std::int64_t progress_every = std::max<std::int64_t>(1, total / 200);
  while (src->next(s)) {
    ++k;
    comp.apply(&s);
    // Attitude at mid-sample: the navigator's, turned by the increments not yet integrated.
    const Mat3 C = q2m(sd.state().q_n_p) * (Mat3::Identity() + skew(pending + 0.5 * s.dtheta));
    ++in_window;
    kf.add_sample(C, s.dtheta, s.dv, comp.angular_acceleration(), dt, (window - in_window + 0.5) * dt);
    pending += s.dtheta;
    window_dtheta += s.dtheta;
    if (sd.push(s.dtheta, s.dv)) pending.setZero();
    if (in_window < window) continue;
    in_window = 0;
    kf.predict();
    const double t = static_cast<double>(k - first + 1) * dt;
    const bool rests = window_dtheta.norm() / (window * dt) < rest_rate;
    window_dtheta.setZero();
    if (rests || o.measure_while_turning) {
      const nav::NavState& ns = sd.state();
      Vec<6> z = Vec<6>::Zero();
      z.head<3>() = ns.v_n;
      if (measure_pos) z.segment<3>(3) << ns.pos.lat - site.lat, ns.pos.lon - site.lon, ns.pos.h - site.h;
      UpdateStats st;
      try {
        st = kf.update(z, idx, rows, r);
      } catch (const FilterError& e) {
        throw CalibrationError(fmt::format("pass {}, t = {:.1f} s: {}", pass, t, e.what()));
      }
      ++out.summary.measurements;
      nis_sum += st.nis;
      nis_rows += st.rows;
      if (st.nis > o.divergence_nis * st.rows) {
        if (++diverging >= o.divergence_count) {
          const double sv = std::sqrt(kf.P()(L.vel(), L.vel()) + r(0));
          throw CalibrationError(fmt::format(
              "the calibration filter diverges (pass {}, t = {:.1f} s): the velocity innovations reach {:.3g} m/s "
              "against a predicted 1 sigma of {:.3g} m/s for {} updates in a row. The record does not fit the model: "
              "check the site (latitude {:.4f} deg), gravity ({:.6f} m/s^2), the record's units and axes, and that "
              "the base is static",
              pass, t, st.innovation.head<3>().norm(), sv, diverging, site.lat / units::deg, gravity));
        }
      } else {
        diverging = 0;
      }
      record_curve(t);
      // Feedback of the navigation errors: C_n_p = (I − [φ×])⁻¹·C_n'_p, v −= δv, p −= δp.
      const LayoutVec& x = kf.x();
      nav::NavState ns2 = ns;
      ns2.q_n_p = (rv2q(Vec3(x.segment<3>(L.att()))) * ns2.q_n_p).normalized();
      ns2.v_n -= x.segment<3>(L.vel());
      if (L.pos() >= 0) {
        ns2.pos.lat -= x(L.pos());
        ns2.pos.lon -= x(L.pos() + 1);
        ns2.pos.h -= x(L.pos() + 2);
      }
      sd.set_state(ns2);
      kf.clear_navigation();
    } else {
      record_curve(t);
    }
    if (o.progress && (k % progress_every) < window)
      o.progress((pass - 1 + static_cast<double>(k - first) / static_cast<double>(total)) / o.max_passes);
  }
  if (out.summary.measurements == 0)
    throw CalibrationError(fmt::format(
        "the IMU never rests after its static start (no {} s window with |rate| below {:.3g} deg/h), so there is no "
        "zero-velocity measurement: use a scheme with dwells, or measure while turning",
        o.measurement_interval, rest_rate / units::deg_per_h));
  out.x = kf.x();
  out.P = kf.P();
  out.final_state = sd.state();
  out.summary.mean_nis = nis_rows > 0 ? nis_sum / static_cast<double>(nis_rows) : 0.0;
  out.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

}  // namespace

double detect_static_end(imu::SampleSource& src, const RecordInfo& info, double begin,
                         const imu::RestDetectorOptions& rest) {
  const std::int64_t first = samples_in(begin, info.dt) + 1;
  ImuSample s;
  if (!skip_to(src, first, &s)) throw CalibrationError("the record ends before the static start's beginning");
  imu::RestDetector det(info.dt, rest);
  const std::int64_t max_samples = samples_in(1800.0, info.dt);  // look at most 30 min ahead
  // Times from the record's first sample (the detector uses no time stamps of the file).
  std::int64_t n = 0;
  while (n < max_samples && src.next(s)) {
    ++n;
    s.t = begin + static_cast<double>(n) * info.dt;
    det.push(s);
  }
  const imu::MotionSegments m = det.segments();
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
  CalibrationResult res;
  res.layout = StateLayout(options.states);
  const StateLayout& L = res.layout;
  CalibrationOptions o = options;
  const earth::Geodetic site = *o.site;
  if (o.gravity == 0.0) o.gravity = earth::normal_gravity(site.lat, site.h);
  const double gravity_offset = o.gravity - earth::normal_gravity(site.lat, site.h);
  const double dt = info.dt;

  // The record's length, and the static start. The record is kept in memory as it is counted
  // (when it fits o.record_memory): every later pass then reads memory instead of decoding a
  // file or simulating again, with the same samples.
  std::int64_t total = 0;
  auto kept = std::make_shared<std::vector<ImuSample>>();
  {
    const std::size_t most = o.record_memory / sizeof(ImuSample);
    bool keep = most > 0;
    std::unique_ptr<imu::SampleSource> src = open();
    ImuSample s;
    while (src->next(s)) {
      ++total;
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
  const RecordOpener read = kept ? RecordOpener([kept] { return std::make_unique<HeldRecord>(kept); }) : open;
  res.samples = total;
  res.duration = static_cast<double>(total) * dt;
  double begin = std::max(0.0, o.static_begin), end = begin;
  if (!o.initial_attitude) {
    if (o.static_end >= 0.0) {
      end = o.static_end;
    } else {
      std::unique_ptr<imu::SampleSource> src = read();
      end = detect_static_end(*src, info, begin, o.rest_detector);
    }
    if (end - begin < o.min_static)
      throw CalibrationError(fmt::format(
          "the static start is too short to align on: {:.1f} s at rest from t = {:.1f} s, at least {:.0f} s needed "
          "(the IMU turns at t = {:.1f} s)",
          end - begin, begin, o.min_static, end));
  }
  const std::int64_t first = samples_in(begin, dt) + 1;
  if (res.duration - begin < 2.0 * o.measurement_interval + (end - begin))
    throw CalibrationError(fmt::format("the record is too short: {:.1f} s, and the calibration starts at {:.1f} s",
                                       res.duration, begin));
  res.static_begin = begin;
  res.static_end = end;

  ImuErrorModel cal = imu::perfect_imu();
  cal.name = "calibration";
  const int n_nav = L.num_nav();
  for (int pass = 1; pass <= o.max_passes; ++pass) {
    const Mat3 C0 = o.initial_attitude ? *o.initial_attitude
                                       : align_static(read, info, o, cal, gravity_offset, first,
                                                      samples_in(end, dt));
    PassOutput po = run_pass(read, info, o, L, cal, C0, o.gravity, first, total - first + 1, pass, true);
    // The pass's correction, relative to its 1σ.
    double worst = 0.0;
    int worst_i = n_nav;
    for (int i = n_nav; i < L.size(); ++i) {
      const double sd = std::sqrt(std::max(po.P(i, i), 0.0));
      const double rel = sd > 0.0 ? std::abs(po.x(i)) / sd : 0.0;
      if (rel > worst) worst = rel, worst_i = i;
    }
    po.summary.correction = worst;
    po.summary.largest = L.name(worst_i);
    apply_correction(L, po.x, &cal);
    res.passes.push_back(po.summary);
    res.covariance = po.P;
    res.curves = std::move(po.curves);
    res.sigma = po.P.diagonal().cwiseMax(0.0).cwiseSqrt();
    res.estimate = po.x;  // navigation states: the last estimate before its feedback
    res.final_state = po.final_state;
    if (pass >= o.min_passes && worst < o.tolerance) {
      res.converged = true;
      break;
    }
  }
  const LayoutVec cs = sensor_states(cal, L);
  res.estimate.tail(L.size() - n_nav) = cs.tail(L.size() - n_nav);
  res.estimate.head(n_nav).setZero();
  res.calibration = cal;
  res.record = info;
  res.options = o;
  res.options.progress = nullptr;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace rinskit::calib
