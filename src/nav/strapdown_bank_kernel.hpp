#pragma once
// The strapdown update of nav::Strapdown (src/nav/strapdown.cpp, update<n>) for W seeds at once,
// one seed per SIMD lane (xsimd batches of the architecture A). Private to src/nav: each
// src/nav/strapdown_bank_<arch>.cpp instantiates it, compiled for that architecture, and the
// bank (strapdown_bank.cpp) picks the widest the machine runs.
//
// Bit for bit the scalar update: every lane does the scalar code's operations in its order
// (Eigen's dot products are (a0·b0 + a1·b1) + a2·b2, elementwise expressions left to right),
// only +, −, × and comparisons, which IEEE 754 rounds the same in a lane as in a scalar register;
// the kernels are compiled with -ffp-contract=off so that no multiply and add fuse. Where the
// scalar code branches per seed, the lanes take both sides and select (the rotation vector's
// series, the quaternion's renormalisation), or a lane that needs it leaves the lanes for the
// scalar code (sin/cos of a rotation beyond 0.01 rad, the Earth terms' refresh).
//
// No Eigen and no other inline code here: this header is compiled with wider vectors than the
// rest of the library, and an inline function shared with it could be linked in that form.
#include <xsimd/xsimd.hpp>

#include <cmath>
#include <cstddef>
#include <memory>

#include "strapdown_bank_api.hpp"

namespace rinskit::nav::bank_detail {

template <class A>
class Kernel final : public KernelBase {
  using B = xsimd::batch<double, A>;
  using M = xsimd::batch_bool<double, A>;
  static constexpr std::size_t W = B::size;

  struct V3 {
    B x, y, z;
  };
  static V3 add(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  static V3 sub(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  static V3 mul(double k, const V3& a) { return {k * a.x, k * a.y, k * a.z}; }
  static V3 mul(const B& k, const V3& a) { return {k * a.x, k * a.y, k * a.z}; }
  static V3 mul(const V3& a, double k) { return {a.x * k, a.y * k, a.z * k}; }
  static V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  }
  static B dot(const V3& a, const V3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
  struct Q {
    B w, x, y, z;
  };
  static Q qmul(const Q& a, const Q& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
  }
  static Q qadd(const Q& a, const Q& b) { return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z}; }
  // v + w·t + u×t with t = u2×v (strapdown.cpp's rotate).
  static V3 rotate(const Q& q, const V3& u2, const V3& v) {
    const V3 t = cross(u2, v);
    const V3 u = {q.x, q.y, q.z};
    return add(add(v, mul(q.w, t)), cross(u, t));
  }
  static void compensated_add(B& sum, B& c, const B& x) {
    const B y = x - c;
    const B t = sum + y;
    c = (t - sum) - y;
    sum = t;
  }

  B load(const double* p) const { return B::load_unaligned(p); }
  V3 load3(const double* const* p, std::size_t o) const { return {load(p[0] + o), load(p[1] + o), load(p[2] + o)}; }
  static void store(double* p, const B& b) { b.store_unaligned(p); }
  static void store3(double* const* p, std::size_t o, const V3& v) {
    store(p[0] + o, v.x);
    store(p[1] + o, v.y);
    store(p[2] + o, v.z);
  }

  // q(rv) − 1 (strapdown.cpp's rv2q_minus_one): the two series in the lanes, sin/cos per lane
  // beyond them.
  Q rv2q_minus_one(const V3& rv) const {
    const B t2 = dot(rv, rv);
    const B x = 0.25 * t2;
    const B cm1_tiny = -0.5 * x * (1.0 - x * (1.0 / 12.0));
    const B s_tiny = 0.5 - x * (1.0 / 12.0);
    const B cm1_small = -0.5 * x * (1.0 - x * (1.0 / 12.0) * (1.0 - x * (1.0 / 30.0)));
    const B s_small = 0.5 * (1.0 - x * (1.0 / 6.0) * (1.0 - x * (1.0 / 20.0) * (1.0 - x * (1.0 / 42.0))));
    const M tiny = t2 < B(1e-10);
    B cm1 = xsimd::select(tiny, cm1_tiny, cm1_small);
    B s = xsimd::select(tiny, s_tiny, s_small);
    const M large = t2 >= B(1e-4);
    if (xsimd::any(large)) {
      alignas(64) double t2a[W], ca[W], sa[W];
      t2.store_aligned(t2a);
      cm1.store_aligned(ca);
      s.store_aligned(sa);
      for (std::size_t l = 0; l < W; ++l)
        if (t2a[l] >= 1e-4) {
          const double th = std::sqrt(t2a[l]);
          const double s4 = std::sin(0.25 * th);
          ca[l] = -2.0 * s4 * s4;
          sa[l] = std::sin(0.5 * th) / th;
        }
      cm1 = B::load_aligned(ca);
      s = B::load_aligned(sa);
    }
    return {cm1, s * rv.x, s * rv.y, s * rv.z};
  }

 public:
  explicit Kernel(BankState* st) : KernelBase(st) {}
  std::size_t lanes() const override { return W; }

  void update() override {
    BankState& S = *st_;
    switch (S.n) {
      case 1:
        for (std::size_t o = 0; o < S.padded; o += W) update_group<1>(o);
        S.have_prev = true;
        break;
      case 2:
        for (std::size_t o = 0; o < S.padded; o += W) update_group<2>(o);
        break;
      case 3:
        for (std::size_t o = 0; o < S.padded; o += W) update_group<3>(o);
        break;
      default:
        for (std::size_t o = 0; o < S.padded; o += W) update_group<4>(o);
        break;
    }
  }

 private:
  template <int n>
  void update_group(std::size_t o) {
    BankState& S = *st_;
    const double T = S.T;
    V3 dth[4], dvs[4];
    for (int i = 0; i < n; ++i) {
      dth[i] = load3(S.dtheta[i], o);
      dvs[i] = load3(S.dv[i], o);
    }
    V3 th = dth[0];
    V3 dv = dvs[0];
    for (int i = 1; i < n; ++i) {
      th = add(th, dth[i]);
      dv = add(dv, dvs[i]);
    }
    const B zero(0.0);
    V3 coning = {zero, zero, zero};
    V3 scul = coning;
    V3 slope = coning;
    if constexpr (n == 1) {
      const V3 pth = load3(S.prev_dtheta, o), pdv = load3(S.prev_dv, o);
      if (S.have_prev) {
        coning = mul(kOnePlusPrevious, cross(pth, dth[0]));
        scul = mul(kOnePlusPrevious, add(cross(pth, dvs[0]), cross(pdv, dth[0])));
        slope = sub(dvs[0], pdv);
      }
      store3(S.prev_dtheta, o, dth[0]);
      store3(S.prev_dv, o, dvs[0]);
    } else {
      const Pair* pairs = pairs_of(n);
      for (int p = 0; p < pair_count(n); ++p) {
        const Pair& q = pairs[p];
        coning = add(coning, mul(q.k, cross(dth[q.i], dth[q.j])));
        scul = add(scul, mul(q.k, add(cross(dth[q.i], dvs[q.j]), cross(dvs[q.i], dth[q.j]))));
      }
      if constexpr (n == 2) slope = sub(dvs[1], dvs[0]);
      if constexpr (n == 3) slope = mul(0.5, sub(dvs[2], dvs[0]));
      if constexpr (n == 4) slope = mul(0.1, add(mul(1.5, sub(dvs[3], dvs[0])), mul(0.5, sub(dvs[2], dvs[1]))));
    }
    const V3 phi = add(th, coning);

    // Mid-interval position and velocity; the Earth terms refreshed where a lane moved.
    const B lat = load(S.lat + o), h = load(S.h + o);
    const B last_dlat = load(S.last_dlat + o), last_dh = load(S.last_dh + o);
    const B lat_mid = lat + 0.5 * last_dlat;
    const B h_mid = h + 0.5 * last_dh;
    const M stale = (xsimd::abs(lat_mid - load(S.lat_c + o)) > B(S.earth_refresh_angle)) ||
                    (xsimd::abs(h_mid - load(S.h_c + o)) > B(S.earth_refresh_height));
    if (xsimd::any(stale)) {
      alignas(64) double la[W], ha[W];
      bool sa[W];
      lat_mid.store_aligned(la);
      h_mid.store_aligned(ha);
      stale.store_unaligned(sa);
      for (std::size_t l = 0; l < W; ++l)
        if (sa[l]) S.refresh(S.context, o + l, la[l], ha[l]);
    }
    const B inv_rm = load(S.inv_rm + o), inv_rn = load(S.inv_rn + o), tan_lat = load(S.tan_lat + o);
    const V3 v = load3(S.v, o);
    const V3 v_mid = add(v, mul(0.5, load3(S.last_dv_n, o)));
    const V3 w_en = {-v_mid.y * inv_rm, v_mid.x * inv_rn, v_mid.x * tan_lat * inv_rn};
    store3(S.w_en_n, o, w_en);
    const V3 w_ie = load3(S.w_ie_n, o);
    const V3 w_in = add(w_ie, w_en);
    const V3 zeta = mul(w_in, T);

    const V3 th_x_dv = cross(th, dv);
    const B th2 = dot(th, th);
    V3 u_p = add(add(add(dv, mul(0.5, th_x_dv)), mul(1.0 / 6.0, sub(mul(dot(th, dv), th), mul(th2, dv)))), scul);
    if constexpr (n == 1) u_p = sub(u_p, mul(kFourthOrderOnePlusPrevious * th2, th_x_dv));
    const V3 m_p = add(add(mul(0.5, dv), mul(n * n / 12.0, slope)), mul(1.0 / 3.0, th_x_dv));
    const Q q = {load(S.qw + o), load(S.qx + o), load(S.qy + o), load(S.qz + o)};
    const V3 u2 = mul(2.0, V3{q.x, q.y, q.z});
    const V3 u_n = rotate(q, u2, u_p);
    const V3 m_n = rotate(q, u2, m_p);
    const V3 dv_sf_n =
        add(sub(u_n, cross(zeta, m_n)), mul(1.0 / 6.0, sub(mul(dot(zeta, u_n), zeta), mul(dot(zeta, zeta), u_n))));
    store3(S.dv_sf_n, o, dv_sf_n);

    const V3 c = cross(add(load3(S.w_ie2_n, o), w_en), v_mid);
    V3 a_n = {-c.x, -c.y, -c.z};
    a_n.z = a_n.z - load(S.gamma + o);
    const B dh_ref = h - load(S.h_ref + o);
    if (S.vertical == kDamped) a_n.z = a_n.z - load(S.k2 + o) * dh_ref;
    V3 v_new = add(add(v, dv_sf_n), mul(a_n, T));
    if (S.vertical == kHold) v_new.z = zero;

    const V3 v_avg = mul(0.5, add(v, v_new));
    const B dlat = v_avg.y * inv_rm * T;
    const B dlon = v_avg.x * inv_rn * load(S.sec_lat + o) * T;
    B dh = zero;
    if (S.vertical == kDamped) dh = (v_avg.z - load(S.k1 + o) * dh_ref) * T;
    if (S.vertical == kFree) dh = v_avg.z * T;
    store3(S.last_dv_n, o, sub(v_new, v));
    store(S.last_dlat + o, dlat);
    store(S.last_dh + o, dh);
    store3(S.v, o, v_new);
    B lat_s = lat, lat_lo = load(S.lat_lo + o);
    compensated_add(lat_s, lat_lo, dlat);
    store(S.lat + o, lat_s);
    store(S.lat_lo + o, lat_lo);
    B lon_s = load(S.lon + o), lon_lo = load(S.lon_lo + o);
    compensated_add(lon_s, lon_lo, dlon);
    store(S.lon + o, lon_s);
    store(S.lon_lo + o, lon_lo);
    if (S.vertical != kHold) {
      B h_s = h, h_lo = load(S.h_lo + o);
      compensated_add(h_s, h_lo, dh);
      store(S.h + o, h_s);
      store(S.h_lo + o, h_lo);
    }

    // Attitude: Δq = b⊗q + (q + b⊗q)⊗a, added once (strapdown.cpp).
    const Q b = rv2q_minus_one(V3{-zeta.x, -zeta.y, -zeta.z});
    const Q a = rv2q_minus_one(phi);
    const Q bq = qmul(b, q);
    const Q q1 = qadd(q, bq);
    const Q dq = qadd(bq, qmul(q1, a));
    Q qn = qadd(q, dq);
    const B e = (qn.x * qn.x + qn.z * qn.z) + (qn.y * qn.y + qn.w * qn.w) - 1.0;
    const M renorm = xsimd::abs(e) > B(kNormTolerance);
    const B r = 1.0 - 0.5 * e;
    store(S.qw + o, xsimd::select(renorm, qn.w * r, qn.w));
    store(S.qx + o, xsimd::select(renorm, qn.x * r, qn.x));
    store(S.qy + o, xsimd::select(renorm, qn.y * r, qn.y));
    store(S.qz + o, xsimd::select(renorm, qn.z * r, qn.z));
  }
};

}  // namespace rinskit::nav::bank_detail
