#include "rinskit/nav/strapdown.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "rinskit/earth/wgs84.hpp"
#include "strapdown_bank_api.hpp"

namespace rinskit::nav {
namespace {

using bank_detail::kFourthOrderOnePlusPrevious;
using bank_detail::kNormTolerance;
using bank_detail::kOnePlusPrevious;
using bank_detail::Pair;

template <int N>
constexpr const Pair* pairs() {
  return bank_detail::pairs_of(N);
}
template <int N>
constexpr int pair_count() {
  return bank_detail::pair_count(N);
}

// a × b written out (Eigen's SSE2 cross product costs more shuffles than it saves).
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}

template <int N>
inline Vec3 coning_n(const Vec3* dth) {
  Vec3 c = Vec3::Zero();
  for (int p = 0; p < pair_count<N>(); ++p) {
    const Pair& q = pairs<N>()[p];
    c += q.k * cross(dth[q.i], dth[q.j]);
  }
  return c;
}
template <int N>
inline Vec3 sculling_n(const Vec3* dth, const Vec3* dv) {
  Vec3 c = Vec3::Zero();
  for (int p = 0; p < pair_count<N>(); ++p) {
    const Pair& q = pairs<N>()[p];
    c += q.k * (cross(dth[q.i], dv[q.j]) + cross(dv[q.i], dth[q.j]));
  }
  return c;
}

// q(rv) − 1, without the cancellation of cos(θ/2) − 1. With x = (θ/2)², the series
// cos y − 1 = −x/2!·(1 − x/(3·4)·(1 − x/(5·6))) and sin y/y = 1 − x/3!·(1 − x/(4·5)·(1 − x/(6·7)))
// omit terms below x⁴/8! ≈ 1e-23 for θ < 0.01 rad; below θ = 1e-5 two terms leave < 1e-32.
inline Quat rv2q_minus_one(const Vec3& rv) {
  const double t2 = rv.squaredNorm();
  double cm1 = 0.0;  // cos(θ/2) − 1
  double s = 0.0;    // sin(θ/2)/θ
  if (t2 < 1e-10) {
    const double x = 0.25 * t2;
    cm1 = -0.5 * x * (1.0 - x * (1.0 / 12.0));
    s = 0.5 - x * (1.0 / 12.0);
  } else if (t2 < 1e-4) {
    const double x = 0.25 * t2;
    cm1 = -0.5 * x * (1.0 - x * (1.0 / 12.0) * (1.0 - x * (1.0 / 30.0)));
    s = 0.5 * (1.0 - x * (1.0 / 6.0) * (1.0 - x * (1.0 / 20.0) * (1.0 - x * (1.0 / 42.0))));
  } else {
    const double th = std::sqrt(t2);
    const double s4 = std::sin(0.25 * th);
    cm1 = -2.0 * s4 * s4;
    s = std::sin(0.5 * th) / th;
  }
  return Quat(cm1, s * rv.x(), s * rv.y(), s * rv.z());
}

// v rotated by the unit quaternion q: q·v·q* = v + w·t + u×t with t = 2u×v = (2u)×v (two cross
// products); u2 = 2u is formed once by the caller for the two rotations of an update (exact).
inline Vec3 rotate(const Quat& q, const Vec3& u2, const Vec3& v) {
  const Vec3 t = cross(u2, v);
  return v + q.w() * t + cross(q.vec(), t);
}

// The DCM of the unit quaternion q (math/conventions.hpp: v_n = C·v_p for q = q_n_p), with the
// products formed once: 9 multiplications and 15 additions.
inline Mat3 dcm(const Quat& q) {
  const double x2 = q.x() + q.x(), y2 = q.y() + q.y(), z2 = q.z() + q.z();
  const double xx = q.x() * x2, yy = q.y() * y2, zz = q.z() * z2;
  const double xy = q.x() * y2, xz = q.x() * z2, yz = q.y() * z2;
  const double wx = q.w() * x2, wy = q.w() * y2, wz = q.w() * z2;
  Mat3 C;
  C << 1.0 - (yy + zz), xy - wz, xz + wy,  //
      xy + wz, 1.0 - (xx + zz), yz - wx,    //
      xz - wy, yz + wx, 1.0 - (xx + yy);
  return C;
}

// Hamilton product a ⊗ b written out.
inline Quat qmul(const Quat& a, const Quat& b) {
  return Quat(a.w() * b.w() - a.x() * b.x() - a.y() * b.y() - a.z() * b.z(),
              a.w() * b.x() + a.x() * b.w() + a.y() * b.z() - a.z() * b.y(),
              a.w() * b.y() - a.x() * b.z() + a.y() * b.w() + a.z() * b.x(),
              a.w() * b.z() + a.x() * b.y() - a.y() * b.x() + a.z() * b.w());
}

// a + b component by component, in scalars: Eigen's packet add would load the scalars just
// stored by qmul() as one 16-byte load, which the CPU cannot forward from two 8-byte stores
// (a store-forwarding stall of about 10 cycles each, measured with perf).
inline Quat qadd(const Quat& a, const Quat& b) {
  return Quat(a.w() + b.w(), a.x() + b.x(), a.y() + b.y(), a.z() + b.z());
}

// Kahan's compensated sum: sum + c carries the total to twice double precision, so that position
// increments far below the ulp of the latitude (1e-16 rad ≈ 0.7 nm) are not rounded away.
inline void compensated_add(double& sum, double& c, double x) {
  const double y = x - c;
  const double t = sum + y;
  c = (t - sum) - y;
  sum = t;
}

}  // namespace

bool StrapdownOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (samples_per_update < 1 || samples_per_update > 4) return fail("samples_per_update must be 1 to 4");
  if (!(vertical_period > 0.0) || !std::isfinite(vertical_period)) return fail("vertical_period must be > 0 s and finite");
  if (!(vertical_damping > 0.0) || !std::isfinite(vertical_damping)) return fail("vertical_damping must be > 0 and finite");
  if (!(earth_refresh_angle >= 0.0) || !(earth_refresh_height >= 0.0))
    return fail("earth refresh thresholds must be >= 0");
  if (!std::isfinite(gravity_offset) || std::abs(gravity_offset) > 0.1) return fail("gravity_offset must be within ±0.1 m/s^2");
  if (std::isinf(reference_height)) return fail("reference_height must be finite (or NaN for the initial height)");
  return true;
}

Vec3 coning_rotation_vector(const Vec3* dtheta, int n, const Vec3* prev) {
  if (n < 1 || n > 4) throw std::invalid_argument(fmt::format("coning_rotation_vector: n must be 1 to 4, got {}", n));
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < n; ++i) sum += dtheta[i];
  switch (n) {
    case 1:
      return prev ? Vec3(sum + kOnePlusPrevious * prev->cross(dtheta[0])) : sum;
    case 2:
      return sum + coning_n<2>(dtheta);
    case 3:
      return sum + coning_n<3>(dtheta);
    default:
      return sum + coning_n<4>(dtheta);
  }
}

Vec3 sculling_correction(const Vec3* dtheta, const Vec3* dv, int n, const Vec3* prev_dtheta,
                         const Vec3* prev_dv) {
  if (n < 1 || n > 4) throw std::invalid_argument(fmt::format("sculling_correction: n must be 1 to 4, got {}", n));
  switch (n) {
    case 1:
      if (!prev_dtheta || !prev_dv) return Vec3::Zero();
      return kOnePlusPrevious * (prev_dtheta->cross(dv[0]) + prev_dv->cross(dtheta[0]));
    case 2:
      return sculling_n<2>(dtheta, dv);
    case 3:
      return sculling_n<3>(dtheta, dv);
    default:
      return sculling_n<4>(dtheta, dv);
  }
}

Quat rv2q_fast(const Vec3& rv) {
  const double t2 = rv.squaredNorm();
  double c = 0.0;
  double s = 0.0;  // sin(θ/2)/θ
  if (t2 < 1e-4) {
    // x = (θ/2)²: cos y = 1 − x/2! + x²/4! − ..., sin y / y = 1 − x/3! + x²/5! − ...; the first
    // omitted terms are below 1e-27.
    const double x = 0.25 * t2;
    c = 1.0 - x / 2.0 * (1.0 - x / 12.0 * (1.0 - x / 30.0 * (1.0 - x / 56.0 * (1.0 - x / 90.0))));
    s = 0.5 * (1.0 - x / 6.0 * (1.0 - x / 20.0 * (1.0 - x / 42.0 * (1.0 - x / 72.0))));
  } else {
    const double th = std::sqrt(t2);
    c = std::cos(0.5 * th);
    s = std::sin(0.5 * th) / th;
  }
  return Quat(c, s * rv.x(), s * rv.y(), s * rv.z());
}

namespace {
// A state the navigator can integrate: finite, a non-zero quaternion, and off the poles (where
// sec L and the transport rate are infinite).
void check_state(const NavState& s, const char* what) {
  const double qn = s.q_n_p.coeffs().squaredNorm();
  if (!std::isfinite(qn) || !(qn > 0.0))
    throw std::invalid_argument(fmt::format("strapdown: the {} attitude quaternion must be finite and non-zero", what));
  if (!s.v_n.allFinite()) throw std::invalid_argument(fmt::format("strapdown: the {} velocity must be finite", what));
  if (!std::isfinite(s.pos.lat) || !std::isfinite(s.pos.lon) || !std::isfinite(s.pos.h))
    throw std::invalid_argument(fmt::format("strapdown: the {} position must be finite", what));
  if (!(std::abs(s.pos.lat) < 0.5 * M_PI))
    throw std::invalid_argument(
        fmt::format("strapdown: the {} latitude {} deg is at or beyond a pole; it must be within (-90, 90) deg", what,
                    s.pos.lat * 180.0 / M_PI));
}
}  // namespace

Strapdown::Strapdown(const NavState& initial, double dt, const StrapdownOptions& options)
    : opt_(options), dt_(dt), n_(options.samples_per_update), state_(initial) {
  // Checked in every build type: samples_per_update beyond 4 would write past the sample buffers.
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("strapdown: " + why);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument(fmt::format("strapdown: the sampling interval dt must be positive and finite, got {} s", dt));
  check_state(initial, "initial");
  T_ = n_ * dt_;
  inv_T_ = 1.0 / T_;
  state_.q_n_p.normalize();
  h_ref_ = std::isnan(opt_.reference_height) ? initial.pos.h : opt_.reference_height;
  const double w0 = 2.0 * M_PI / opt_.vertical_period;
  k1_ = 2.0 * opt_.vertical_damping * w0;
  k2_ = w0 * w0 + 2.0 * earth::normal_gravity(initial.pos.lat, h_ref_) / earth::kA;
  if (opt_.vertical == VerticalChannel::kHold) {
    state_.pos.h = h_ref_;
    state_.v_n.z() = 0.0;
  }
  refresh_earth(state_.pos.lat, state_.pos.h);
}

void Strapdown::set_state(const NavState& s) {
  check_state(s, "new");
  state_ = s;
  state_.q_n_p.normalize();
  last_dv_n_.setZero();
  last_dlat_ = 0.0;
  last_dh_ = 0.0;
  lat_c_lo_ = lon_c_lo_ = h_c_lo_ = 0.0;
}

void Strapdown::refresh_earth(double lat, double h) {
  lat_c_ = lat;
  h_c_ = h;
  const double sl = std::sin(lat), cl = std::cos(lat);
  tan_lat_ = sl / cl;
  sec_lat_ = 1.0 / cl;
  inv_rm_ = 1.0 / (earth::meridian_radius(lat) + h);
  inv_rn_ = 1.0 / (earth::prime_vertical_radius(lat) + h);
  gamma_ = earth::normal_gravity(lat, h) + opt_.gravity_offset;
  w_ie_n_ = Vec3(0.0, earth::kOmegaIe * cl, earth::kOmegaIe * sl);
  w_ie2_n_ = 2.0 * w_ie_n_;
}

void Strapdown::complete_update() {
  switch (n_) {
    case 1:
      update<1>();
      break;
    case 2:
      update<2>();
      break;
    case 3:
      update<3>();
      break;
    default:
      update<4>();
      break;
  }
  count_ = 0;
  state_.index += n_;
}

template <int n>
void Strapdown::update() {
  const double T = T_;

  // Increments of the update, coning and sculling.
  Vec3 th = dtheta_[0];
  Vec3 dv = dv_[0];
  for (int i = 1; i < n; ++i) {
    th += dtheta_[i];
    dv += dv_[i];
  }
  Vec3 coning = Vec3::Zero();
  Vec3 scul = Vec3::Zero();
  // Slope of the increments across the update (Δv_i against i): the linear change of f.
  Vec3 slope = Vec3::Zero();
  if constexpr (n == 1) {
    if (have_prev_) {
      coning = kOnePlusPrevious * cross(prev_dtheta_, dtheta_[0]);
      scul = kOnePlusPrevious * (cross(prev_dtheta_, dv_[0]) + cross(prev_dv_, dtheta_[0]));
      slope = dv_[0] - prev_dv_;
    }
  } else {
    coning = coning_n<n>(dtheta_.data());
    scul = sculling_n<n>(dtheta_.data(), dv_.data());
    if constexpr (n == 2) slope = dv_[1] - dv_[0];
    if constexpr (n == 3) slope = 0.5 * (dv_[2] - dv_[0]);
    if constexpr (n == 4) slope = 0.1 * (1.5 * (dv_[3] - dv_[0]) + 0.5 * (dv_[2] - dv_[1]));
  }
  const Vec3 phi = th + coning;
  if constexpr (n == 1) {  // only the one-plus-previous algorithm uses the previous sample
    prev_dtheta_ = dtheta_[0];
    prev_dv_ = dv_[0];
    have_prev_ = true;
  }

  // Mid-interval position and velocity, extrapolated from the previous update.
  const double lat_mid = state_.pos.lat + 0.5 * last_dlat_;
  const double h_mid = state_.pos.h + 0.5 * last_dh_;
  if (std::abs(lat_mid - lat_c_) > opt_.earth_refresh_angle ||
      std::abs(h_mid - h_c_) > opt_.earth_refresh_height)
    refresh_earth(lat_mid, h_mid);
  const Vec3 v_mid = state_.v_n + 0.5 * last_dv_n_;
  w_en_n_ = Vec3(-v_mid.y() * inv_rm_, v_mid.x() * inv_rn_, v_mid.x() * tan_lat_ * inv_rn_);
  const Vec3 w_in = w_ie_n_ + w_en_n_;
  const Vec3 zeta = w_in * T;

  // Specific-force velocity increment in n(k−1) (docs/navigation.md, "velocity update").
  const Vec3 th_x_dv = cross(th, dv);
  // th × (th × dv) = th·(th·dv) − |th|²·dv
  const double th2 = th.squaredNorm();
  Vec3 u_p = dv + 0.5 * th_x_dv + (1.0 / 6.0) * (th.dot(dv) * th - th2 * dv) + scul;
  if constexpr (n == 1) u_p -= (kFourthOrderOnePlusPrevious * th2) * th_x_dv;
  const Vec3 m_p = 0.5 * dv + (n * n / 12.0) * slope + (1.0 / 3.0) * th_x_dv;
  // C_n_p(k−1) formed once from q (cheaper than two quaternion rotations).
  const Vec3 u2 = 2.0 * state_.q_n_p.vec();
  const Vec3 u_n = rotate(state_.q_n_p, u2, u_p);
  const Vec3 m_n = rotate(state_.q_n_p, u2, m_p);
  const Vec3 dv_sf_n =
      u_n - cross(zeta, m_n) + (1.0 / 6.0) * (zeta.dot(u_n) * zeta - zeta.squaredNorm() * u_n);
  dv_sf_n_ = dv_sf_n;

  Vec3 a_n = -cross(w_ie2_n_ + w_en_n_, v_mid);
  a_n.z() -= gamma_;
  const double dh_ref = state_.pos.h - h_ref_;
  if (opt_.vertical == VerticalChannel::kDamped) a_n.z() -= k2_ * dh_ref;
  Vec3 v_new = state_.v_n + dv_sf_n + a_n * T;
  if (opt_.vertical == VerticalChannel::kHold) v_new.z() = 0.0;

  // Position by the trapezoid rule.
  const Vec3 v_avg = 0.5 * (state_.v_n + v_new);
  const double dlat = v_avg.y() * inv_rm_ * T;
  const double dlon = v_avg.x() * inv_rn_ * sec_lat_ * T;
  double dh = 0.0;
  switch (opt_.vertical) {
    case VerticalChannel::kHold:
      break;
    case VerticalChannel::kDamped:
      dh = (v_avg.z() - k1_ * dh_ref) * T;
      break;
    case VerticalChannel::kFree:
      dh = v_avg.z() * T;
      break;
  }
  last_dv_n_ = v_new - state_.v_n;
  last_dlat_ = dlat;
  last_dh_ = dh;
  state_.v_n = v_new;
  compensated_add(state_.pos.lat, lat_c_lo_, dlat);
  compensated_add(state_.pos.lon, lon_c_lo_, dlon);
  if (opt_.vertical != VerticalChannel::kHold) compensated_add(state_.pos.h, h_c_lo_, dh);

  // Attitude: q' = (1 + b) ⊗ q ⊗ (1 + a) with 1 + b = q(−ζ) (n-frame rotation) and 1 + a = q(φ)
  // (IMU rotation). The small change Δq = b⊗q + (q + b⊗q)⊗a is formed first and added once, so
  // that round-off enters only at the level of the change: on a static base, where the two
  // rotations cancel, q is then left exactly as it was instead of drifting by 1e-16 per update.
  const Quat& q = state_.q_n_p;
  const Quat b = rv2q_minus_one(-zeta);
  const Quat a = rv2q_minus_one(phi);
  const Quat bq = qmul(b, q);
  const Quat q1 = qadd(q, bq);
  const Quat dq = qadd(bq, qmul(q1, a));
  Quat qn = qadd(q, dq);
  // Renormalise (one Newton step, exact to second order) only when the norm has drifted beyond
  // round-off, so that a quaternion at rest is not disturbed by the renormalisation itself.
  const double e = (qn.x() * qn.x() + qn.z() * qn.z()) + (qn.y() * qn.y() + qn.w() * qn.w()) - 1.0;
  if (std::abs(e) > kNormTolerance) {
    const double r = 1.0 - 0.5 * e;
    qn = Quat(qn.w() * r, qn.x() * r, qn.y() * r, qn.z() * r);
  }
  state_.q_n_p = qn;
}

}  // namespace rinskit::nav
