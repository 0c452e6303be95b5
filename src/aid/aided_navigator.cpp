#include "rinskit/aid/aided_navigator.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/nav_state.hpp"

namespace rinskit::aid {

namespace {
constexpr int kNav = 9;

// Packed lower triangle of a symmetric matrix, column by column.
void pack(const LayoutMat& P, std::vector<double>::iterator out) {
  const int n = static_cast<int>(P.rows());
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) *out++ = P(r, c);
}
LayoutMat unpack(std::vector<double>::const_iterator in, int n) {
  LayoutMat P(n, n);
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) P(r, c) = P(c, r) = *in++;
  return P;
}
std::size_t packed_size(int n) { return static_cast<std::size_t>(n) * static_cast<std::size_t>(n + 1) / 2; }

// Correct a nominal state by an estimated error (estimate − truth): φ, δv, δL, δλ, δh.
nav::NavState corrected(nav::NavState s, const Eigen::Ref<const Eigen::VectorXd>& e) {
  // C_n'_p = (I − [φ×])·C_n_p, so the truth is exp([φ×])·C_n'_p.
  const Vec3 phi = e.segment<3>(0);
  s.q_n_p = (rv2q(phi) * s.q_n_p).normalized();
  s.v_n -= e.segment<3>(3);
  s.pos.lat -= e(6);
  s.pos.lon -= e(7);
  s.pos.h -= e(8);
  return s;
}
}  // namespace

bool AidedOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(interval > 0.0) || !std::isfinite(interval)) return fail("the filter interval must be > 0 s");
  if (!(gate >= 0.0) || !std::isfinite(gate)) return fail("the innovation gate must be >= 0");
  if (damping && filter) return fail("the horizontal damping runs instead of the filter, not beside it");
  if (record_for_smoother && !filter) return fail("the smoother needs the filter");
  if (!(damping_options.damping_ratio > 0.0) || !std::isfinite(damping_options.damping_ratio))
    return fail("the damping ratio must be > 0");
  if (!(damping_options.period >= 0.0) || !std::isfinite(damping_options.period))
    return fail("the damping period must be >= 0 s");
  const InitialSigmas& s = initial;
  for (double v : {s.attitude.x(), s.attitude.y(), s.attitude.z(), s.velocity, s.position, s.gyro_bias, s.accel_bias,
                   s.gyro_matrix, s.accel_matrix, s.velocity_log_scale, s.velocity_log_misalignment})
    if (!(v > 0.0) || !std::isfinite(v)) return fail("every initial 1-sigma must be > 0");
  return strapdown.is_valid(why);
}

namespace {
// P0 from the prior 1σ (position in metres turned into δL, δλ at the start).
LayoutMat initial_covariance(const AidedLayout& L, const InitialSigmas& s, const nav::NavState& s0) {
  const filter::StateLayout& B = L.base();
  LayoutVec d = LayoutVec::Zero(L.size());
  const double rm = earth::meridian_radius(s0.pos.lat) + s0.pos.h;
  const double rn = (earth::prime_vertical_radius(s0.pos.lat) + s0.pos.h) * std::cos(s0.pos.lat);
  for (int i = 0; i < 3; ++i) {
    d(B.att() + i) = s.attitude(i);
    d(B.vel() + i) = s.velocity;
    d(B.gyro_bias() + i) = s.gyro_bias;
    d(B.accel_bias() + i) = s.accel_bias;
  }
  d(B.pos() + 0) = s.position / rm;
  d(B.pos() + 1) = s.position / rn;
  d(B.pos() + 2) = s.position;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      if (const int i = B.gyro_matrix_index(r, c); i >= 0) d(i) = s.gyro_matrix;
      if (const int i = B.accel_matrix_index(r, c); i >= 0) d(i) = s.accel_matrix;
    }
  if (const int v = L.velocity_log(); v >= 0) {
    d(v) = s.velocity_log_scale;
    for (int i = 1; i <= 3; ++i) d(v + i) = s.velocity_log_misalignment;
  }
  return LayoutMat(d.array().square().matrix().asDiagonal());
}
}  // namespace

namespace {
nav::Strapdown make_strapdown(const nav::NavState& s0, double dt, const AidedOptions& o) {
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument("aided navigation: " + why);
  return nav::Strapdown(s0, dt, o.strapdown);
}
AidedFilter make_filter(const nav::NavState& s0, const AidedOptions& o) {
  const AidedLayout L(o.states);
  return AidedFilter(L, o.noise, initial_covariance(L, o.initial, s0));
}
}  // namespace

AidedNavigator::AidedNavigator(const nav::NavState& s0, double t0, double dt, const Mat3& C_b_p0,
                               const AidedOptions& options)
    : opt_(options),
      t0_(t0),
      dt_(dt),
      index0_(s0.index),
      sd_(make_strapdown(s0, dt, options)),
      kf_(make_filter(s0, options)),
      compensator_(imu::perfect_imu(), dt),
      C_b_p_(C_b_p0) {
  if (!std::isfinite(t0)) throw std::invalid_argument("aided navigation: the start time must be finite");
  const int n = kf_.layout().size();
  comp_ = LayoutVec::Zero(n);
  dx_epoch_ = LayoutVec::Zero(n);
  hist_.fill({s0.q_n_p, C_b_p0});
  v_prev_ = v_last_ = s0.v_n;
  const double ws2 = earth::normal_gravity(s0.pos.lat, s0.pos.h) / earth::kA;
  const double w0 = opt_.damping_options.period > 0.0 ? 2.0 * M_PI / opt_.damping_options.period : std::sqrt(ws2);
  k1_ = 2.0 * opt_.damping_options.damping_ratio * w0;
  k2_ = w0 * w0 / ws2 - 1.0;
  if (opt_.record_for_smoother) {
    // Epoch 0: the initial state, no transition into it.
    pending_prior_.assign(packed_size(n) + static_cast<std::size_t>(kNav * n), 0.0);
    record_epoch();
  }
}

Mat3 AidedNavigator::C_n_b() const { return nav::body_attitude(sd_.state().q_n_p, C_b_p_); }

bool AidedNavigator::push(const Vec3& dtheta, const Vec3& dv, const Mat3& C_b_p) {
  Vec3 th = dtheta, v = dv;
  compensator_.apply(&th, &v);
  pending_dtheta_ += th;
  pending_dv_ += v;  // in p: to n at the update's middle attitude below
  C_b_p_ = C_b_p;
  if (!sd_.push(th, v)) return false;
  const nav::NavState& s = sd_.state();
  const double T = sd_.update_interval();
  // The middle of the update's attitude (first order: the normalised mean of its ends).
  const Quat& q_before = hist_[0].q;
  Quat q = s.q_n_p;
  if (q.coeffs().dot(q_before.coeffs()) < 0.0) q.coeffs() = -q.coeffs();
  {
    // Rotated by the sum c = (u, w) of the two quaternions without normalising it: c·v·c* =
    // (w² − |u|²)·v + 2(u·v)·u + 2w·u×v = |c|²·R·v, so one division and no square root (the
    // normalisation's sqrt and division stalled this function; bench/aided_bench).
    const Eigen::Vector4d c = q_before.coeffs() + q.coeffs();  // (x, y, z, w)
    const Vec3 u = c.head<3>();
    const double w = c(3);
    const Vec3& x = pending_dv_;
    sum_dv_n_ += ((w * w - u.squaredNorm()) * x + (2.0 * u.dot(x)) * u + (2.0 * w) * u.cross(x)) / c.squaredNorm();
  }
  // The window's mean attitude: the normalised sum of the updates' quaternions (one sign).
  if (window_updates_ > 0 && q.coeffs().dot(sum_q_) < 0.0) q.coeffs() = -q.coeffs();
  sum_q_ += q.coeffs();
  sum_dtheta_ += pending_dtheta_;
  sum_v_ += s.v_n;
  pending_dtheta_.setZero();
  pending_dv_.setZero();
  ++window_updates_;
  window_ += T;
  if (window_ >= opt_.interval - 0.5 * T) {
    if (opt_.damping && v_ref_) {
      // The damping over the window (its loops are minutes long: applied once per window).
      nav::NavState d = s;
      const Vec3 e = d.v_n - *v_ref_;
      const double R = earth::kA + d.pos.h;
      d.v_n.x() -= k1_ * e.x() * window_;
      d.v_n.y() -= k1_ * e.y() * window_;
      const Vec3 dphi(-k2_ * e.y() / R * window_, k2_ * e.x() / R * window_, 0.0);
      d.q_n_p = (rv2q(-dphi) * d.q_n_p).normalized();
      sd_.set_state(d);
    }
    predict_to_now();
  }
  ++updates_seen_;
  v_prev_ = v_last_;
  v_last_ = sd_.state().v_n;
  hist_[2] = hist_[1];
  hist_[1] = hist_[0];
  hist_[0] = {sd_.state().q_n_p, C_b_p};
  return true;
}

void AidedNavigator::predict_to_now() {
  if (window_updates_ == 0) return;
  const nav::NavState& s = sd_.state();
  filter::LinearizationPoint p;
  p.C_n_p = Quat(sum_q_).normalized().toRotationMatrix();
  p.w_ip_p = sum_dtheta_ / window_;
  p.f_ip_p = p.C_n_p.transpose() * (sum_dv_n_ / window_);
  p.v_n = sum_v_ / window_updates_;
  p.lat = s.pos.lat;
  p.h = s.pos.h;
  set_gravity_gradient(&p);
  if (!opt_.vertical_gravity_gradient) p.dgU_dh = 0.0;
  if (opt_.filter) kf_.predict(p, window_);
  sum_q_.setZero();
  sum_dtheta_.setZero();
  sum_dv_n_.setZero();
  sum_v_.setZero();
  window_updates_ = 0;
  window_ = 0.0;
  dx_epoch_.setZero();
  if (opt_.record_for_smoother && opt_.filter) {
    const int n = kf_.layout().size();
    pack(kf_.P(), pending_prior_.begin());
    const AidedFilter::NavRows& Phi = kf_.transition_rows();
    auto it = pending_prior_.begin() + static_cast<std::ptrdiff_t>(packed_size(n));
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < kNav; ++r) *it++ = Phi(r, c);
    record_epoch();
  }
}

void AidedNavigator::record_epoch() {
  const int n = kf_.layout().size();
  const std::size_t pk = packed_size(n);
  Record rec;
  rec.t = time();
  rec.state = sd_.state();
  rec.data.resize(static_cast<std::size_t>(n) + 2 * pk + static_cast<std::size_t>(kNav * n) + static_cast<std::size_t>(n));
  auto it = rec.data.begin();
  for (int i = 0; i < n; ++i) *it++ = comp_(i);
  pack(kf_.P(), it);
  it += static_cast<std::ptrdiff_t>(pk);
  std::copy(pending_prior_.begin(), pending_prior_.end(), it);
  it += static_cast<std::ptrdiff_t>(pending_prior_.size());
  for (int i = 0; i < n; ++i) *it++ = dx_epoch_(i);
  records_.push_back(std::move(rec));
}

std::size_t AidedNavigator::bytes_per_epoch() const {
  const int n = kf_.layout().size();
  return sizeof(Record) + sizeof(double) * (2 * static_cast<std::size_t>(n) + 2 * packed_size(n) +
                                            static_cast<std::size_t>(kNav * n));
}

imu::ImuErrorModel error_model_of(const SensorEstimate& e) {
  imu::ImuErrorModel m = imu::perfect_imu();
  m.mask = imu::kGyroBias | imu::kGyroScaleFactor | imu::kGyroMisalignment | imu::kAccelBias | imu::kAccelScaleFactor |
           imu::kAccelMisalignment;
  m.gyro.bias = e.gyro_bias;
  m.gyro.E = e.gyro_matrix;
  m.accel.bias = e.accel_bias;
  m.accel.K = e.accel_matrix;
  return m;
}

void AidedNavigator::rebuild_compensator() { compensator_ = imu::Compensator(error_model_of(sensors()), dt_); }

SensorEstimate AidedNavigator::estimate_of(const LayoutVec& c) const {
  const AidedLayout& L = kf_.layout();
  const filter::StateLayout& B = L.base();
  SensorEstimate e;
  e.gyro_bias = c.segment<3>(B.gyro_bias());
  e.accel_bias = c.segment<3>(B.accel_bias());
  for (int col = 0; col < 3; ++col)
    for (int r = 0; r < 3; ++r) {
      if (const int i = B.gyro_matrix_index(r, col); i >= 0) e.gyro_matrix(r, col) = c(i);
      if (const int i = B.accel_matrix_index(r, col); i >= 0) e.accel_matrix(r, col) = c(i);
    }
  if (const int v = L.velocity_log(); v >= 0) {
    e.velocity_log_scale = c(v);
    e.velocity_log_misalignment = c.segment<3>(v + 1);
  }
  return e;
}

SensorEstimate AidedNavigator::sensors() const { return estimate_of(comp_); }

namespace {
// The covariance of φ, δv and the position in ENU metres from P's navigation block (δL, δλ in
// radians at the state's latitude).
Mat<9, 9> navigation_covariance(const LayoutMat& P, const nav::NavState& s) {
  Mat<9, 9> J = Mat<9, 9>::Identity();
  J(6, 6) = 0.0;
  J(7, 7) = 0.0;
  J(6, 7) = (earth::prime_vertical_radius(s.pos.lat) + s.pos.h) * std::cos(s.pos.lat);  // E from δλ
  J(7, 6) = earth::meridian_radius(s.pos.lat) + s.pos.h;                              // N from δL
  const Mat<9, 9> Pn = P.topLeftCorner(kNav, kNav);
  return J * Pn * J.transpose();
}
Vec<9> sigma_of(const LayoutMat& P, const nav::NavState& s) {
  return navigation_covariance(P, s).diagonal().cwiseMax(0.0).cwiseSqrt();
}
}  // namespace

Vec<9> AidedNavigator::sigma() const { return sigma_of(kf_.P(), sd_.state()); }

Mat<9, 9> AidedNavigator::covariance() const { return navigation_covariance(kf_.P(), sd_.state()); }

void AidedNavigator::feedback() {
  const LayoutVec x = kf_.x();
  sd_.set_state(corrected(sd_.state(), x.head(kNav)));
  const int n = kf_.layout().size();
  comp_.tail(n - kNav) += x.tail(n - kNav);
  dx_epoch_ += x;
  kf_.clear_state();
  if (!x.tail(n - kNav).isZero(0.0)) rebuild_compensator();
  if (opt_.record_for_smoother) {
    // The open epoch now holds the state after this update.
    Record& r = records_.back();
    r.state = sd_.state();
    auto it = r.data.begin();
    for (int i = 0; i < n; ++i) *it++ = comp_(i);
    pack(kf_.P(), it);
    auto dx = r.data.end() - n;
    for (int i = 0; i < n; ++i) *dx++ = dx_epoch_(i);
  }
}

AidedUpdateStats AidedNavigator::apply(const AidedMeasurement& m) {
  if (!opt_.filter) return {};
  predict_to_now();
  const AidedUpdateStats st = kf_.update(m, opt_.gate);
  if (st.rejected) {
    ++rejected_;
    return st;
  }
  ++updates_;
  feedback();
  return st;
}

AidedUpdateStats AidedNavigator::gnss(const GnssObservation& g) {
  const double age = time() - g.t;  // the fix is this old [s]
  const Mat3 C = C_n_b();
  const Vec3 lever_n = C * g.lever_arm_b;
  // d/dt (C_n_b·l) now: the differences over the last two updates are the rates T/2 and 3T/2
  // ago, extrapolated linearly to now (a ship's roll accelerates a mast by ~0.01 rad/s², so the
  // rate T/2 ago would be ~1 mm/s off at 12 m). It needs two updates: a fix before them
  // gives its position only (with a lever arm).
  const bool lever_rate_known = g.lever_arm_b.isZero(0.0) || updates_seen_ >= 2;
  const double T = sd_.update_interval();
  Vec3 lever_v = Vec3::Zero();
  if (lever_rate_known && !g.lever_arm_b.isZero(0.0)) {
    Mat3 C3[3];
    for (int i = 0; i < 3; ++i) C3[i] = nav::body_attitude(hist_[static_cast<size_t>(i)].q, hist_[static_cast<size_t>(i)].C_b_p);
    lever_v = (1.5 * (C3[0] - C3[1]) - 0.5 * (C3[1] - C3[2])) * g.lever_arm_b / T;
  }
  const nav::NavState& s = sd_.state();
  // The INS's antenna at the fix's time against the fix, in ENU metres.
  const Vec3 accel = (v_last_ - v_prev_) / T;  // over the last update
  const Vec3 dpos =
      nav::position_error_enu(s.pos, g.position) + lever_n - (s.v_n + lever_v) * age + 0.5 * accel * age * age;
  if (!g.v_n || !lever_rate_known)
    return apply(gnss_position(kf_.layout(), s.pos.lat, s.pos.h, lever_n, dpos, g.position_sigma));
  // The velocity at the fix's time: less the last update's acceleration times the age. Both
  // in one update of six rows (one feedback).
  const Vec3 dv = s.v_n - accel * age + lever_v - *g.v_n;
  return apply(gnss_position_velocity(kf_.layout(), s.pos.lat, s.pos.h, lever_n, dpos, g.position_sigma, lever_v, dv,
                                      g.velocity_sigma));
}

Vec3 AidedNavigator::corrected_log(const Vec3& v_b) const {
  const SensorEstimate e = sensors();
  // ṽ_b = (1 + δk)·(I − [δμ×])·v_b, so v_b = (I + [δμ×])·ṽ_b/(1 + δk) to first order.
  return (v_b + e.velocity_log_misalignment.cross(v_b)) / (1.0 + e.velocity_log_scale);
}

Vec3 AidedNavigator::velocity_log_in_n(const Vec3& v_b) const { return C_n_b() * corrected_log(v_b); }

AidedUpdateStats AidedNavigator::velocity_log(double t, const Vec3& v_b, double sigma) {
  (void)t;  // the log's velocity changes slowly: no time alignment beyond the nearest update
  const nav::NavState& s = sd_.state();
  const Mat3 C = C_n_b();
  const Vec3 vb_hat = corrected_log(v_b);
  const Vec3 residual = C.transpose() * s.v_n - vb_hat;
  return apply(aid::velocity_log(kf_.layout(), C, s.v_n, vb_hat, residual, sigma));
}

AidedUpdateStats AidedNavigator::zero_velocity(double sigma) {
  return apply(aid::zero_velocity(kf_.layout(), sd_.state().v_n, sigma));
}

AidedUpdateStats AidedNavigator::vertical_reference(double h_ref, double sigma_h, double sigma_vu) {
  const nav::NavState& s = sd_.state();
  return apply(aid::vertical_reference(kf_.layout(), s.pos.h - h_ref, s.v_n.z(), sigma_h, sigma_vu));
}

std::vector<SmoothedEpoch> AidedNavigator::smooth() const {
  if (records_.empty()) throw std::logic_error("aided navigation: nothing was recorded for the smoother");
  const int n = kf_.layout().size();
  const std::size_t pk = packed_size(n);
  std::vector<SmoothedEpoch> out(records_.size());
  auto fill = [&](std::size_t k, const LayoutVec& e, const LayoutMat& Ps) {
    const Record& r = records_[k];
    LayoutVec comp(n);
    for (int i = 0; i < n; ++i) comp(i) = r.data[static_cast<std::size_t>(i)];
    SmoothedEpoch& o = out[k];
    o.t = r.t;
    o.state = corrected(r.state, e.head(kNav));
    // Sensor states are true − compensated: the smoothed error adds to the compensation.
    LayoutVec c = comp;
    c.tail(n - kNav) += e.tail(n - kNav);
    o.sensors = estimate_of(c);
    o.sigma = sigma_of(Ps, o.state);
  };
  const std::size_t K = records_.size() - 1;
  LayoutVec e = LayoutVec::Zero(n);
  LayoutMat Ps = unpack(records_[K].data.begin() + n, n);
  fill(K, e, Ps);
  for (std::size_t k = K; k-- > 0;) {
    const Record& next = records_[k + 1];
    const LayoutMat Pk = unpack(records_[k].data.begin() + n, n);
    const LayoutMat Pprior = unpack(next.data.begin() + n + static_cast<std::ptrdiff_t>(pk), n);
    LayoutMat Phi = LayoutMat::Identity(n, n);
    auto it = next.data.begin() + n + static_cast<std::ptrdiff_t>(2 * pk);
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < kNav; ++r) Phi(r, c) = *it++;
    LayoutVec dx(n);
    for (int i = 0; i < n; ++i) dx(i) = *it++;
    // C = P⁺_k·Φᵀ·(P⁻_{k+1})⁻¹, so Cᵀ = (P⁻)⁻¹·Φ·P⁺_k.
    const Eigen::LDLT<LayoutMat> ldlt(Pprior);
    LayoutMat PhiP = Pk;  // Φ is the identity outside its navigation rows
    PhiP.topRows(kNav) = Phi.topRows(kNav) * Pk;
    const LayoutMat Ct = ldlt.solve(PhiP);
    // The smoothed error relative to the prior nominal of k+1 is e + δx (δx: the feedback at k+1).
    const LayoutVec e_prior = e + dx;
    e = Ct.transpose() * e_prior;
    Ps = Pk + Ct.transpose() * (Ps - Pprior) * Ct;
    Ps = 0.5 * (Ps + Ps.transpose()).eval();
    fill(k, e, Ps);
  }
  return out;
}

}  // namespace rinskit::aid
