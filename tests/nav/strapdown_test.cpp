#include "rinskit/nav/strapdown.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "exact_motion.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::nav {
namespace {

using units::arcsec;
using units::deg;

const earth::Geodetic kSite{34.0 * deg, 108.9 * deg, 380.0};

NavState start_state(const Mat3& C_n_p, const earth::Geodetic& site) {
  NavState s;
  s.q_n_p = m2q(C_n_p);
  s.pos = site;
  return s;
}

// Classic coning motion C(t) = Rx(Ωt)·Ry(α)·Rx(−Ωt) (inertial, no Earth), whose rate is
// ω(t) = Ω·(cos α − 1, −sin α sin Ωt, sin α cos Ωt) with exact increments in closed form.
struct Coning {
  double alpha = 1.0 * deg;
  double Omega = 2.0 * M_PI * 2.0;  // 2 Hz
  Mat3 C(double t) const {
    return rotation_matrix(Vec3::UnitX(), Omega * t) * rotation_matrix(Vec3::UnitY(), alpha) *
           rotation_matrix(Vec3::UnitX(), -Omega * t);
  }
  Vec3 dtheta(double t1, double t2) const {
    const double sa = std::sin(alpha);
    return Vec3((std::cos(alpha) - 1.0) * Omega * (t2 - t1),
                sa * (std::cos(Omega * t2) - std::cos(Omega * t1)),
                sa * (std::sin(Omega * t2) - std::sin(Omega * t1)));
  }
};

// Attitude error [rad] after integrating the coning motion for `seconds` with n-sample updates.
double coning_error(int n, double h, double seconds, bool compensate, double alpha = 1.0 * deg) {
  Coning c;
  c.alpha = alpha;
  Quat q = m2q(c.C(0.0));
  const long updates = std::lround(seconds / (n * h));
  std::vector<Vec3> d(n);
  Vec3 prev = Vec3::Zero();
  long k = 0;
  for (long u = 0; u < updates; ++u) {
    for (int i = 0; i < n; ++i, ++k) d[i] = c.dtheta(k * h, (k + 1) * h);
    Vec3 phi = Vec3::Zero();
    if (compensate) {
      phi = coning_rotation_vector(d.data(), n, u > 0 ? &prev : nullptr);
    } else {
      for (const Vec3& x : d) phi += x;
    }
    prev = d[n - 1];
    q = (q * rv2q(phi)).normalized();
  }
  return m2rv(q.toRotationMatrix() * c.C(k * h).transpose()).norm();
}

TEST(Coning, ParallelIncrementsGiveTheirSum) {
  const Vec3 d(1e-3, -2e-3, 0.5e-3);
  for (int n = 2; n <= 4; ++n) {
    std::vector<Vec3> v(n, d);
    EXPECT_MAT_NEAR(coning_rotation_vector(v.data(), n), n * d, 1e-18);
  }
}

TEST(Coning, ClassicConingUncompensatedDriftMatchesClosedForm) {
  // Without correction the computed attitude drifts about the cone axis x at the classic rate
  // ½α²Ω(1 − sin ΩT/ΩT) (T the update interval), i.e. 2π(1 − cos α)(1 − sin ΩT/ΩT) per cone
  // period to leading order in α.
  const Coning c;
  const double h = 0.01;
  const double period = 2.0 * M_PI / c.Omega;
  const double err = coning_error(1, h, 20 * period, false);
  const double wT = c.Omega * h;
  const double expected = 20 * 2.0 * M_PI * (1.0 - std::cos(c.alpha)) * (1.0 - std::sin(wT) / wT);
  // Leading order in α: the relative error of the formula is O(α²) ≈ 3e-4.
  EXPECT_NEAR(err, expected, 1e-3 * expected);
}

TEST(Coning, TwoSampleResidualDriftMatchesIgnagniClosedForm) {
  // Residual drift of the 2-sample algorithm under classic coning, to leading order in α and
  // ΩT (Ignagni, J. Guidance 13(2), 1990): ε = α²Ω(ΩT)⁴/960, T = 2h. The formula's own relative
  // error is O((ΩT)²) ≈ 2% here.
  const Coning c;
  const double alpha = 0.1 * deg;
  const double seconds = 5.0;
  const double h = 0.005;
  constexpr double kLeadingOrderTol = 0.05;
  const double wT = c.Omega * 2 * h;
  const double closed = alpha * alpha * c.Omega * std::pow(wT, 4) / 960.0 * seconds;
  EXPECT_NEAR(coning_error(2, h, seconds, true, alpha), closed, kLeadingOrderTol * closed);
  // Every algorithm removes all but 1% of the uncompensated drift (one-plus-previous: 0.2%, two
  // samples: 0.02%). The 3- and 4-sample coefficients are those exact for polynomial rates, not
  // the ones tuned to pure coning (docs/navigation.md).
  for (int n = 1; n <= 4; ++n) {
    EXPECT_LT(coning_error(n, h, seconds, true, alpha), 1e-2 * coning_error(n, h, seconds, false, alpha))
        << n;
  }
}

TEST(Coning, ExactForPolynomialRates) {
  // ω(t) = a + b·t + c·t² + d·t³: the n-sample correction must equal the coning integral
  // ½∫θ×ω dt (θ = ∫ω) exactly for polynomials of degree n−1 (the design rule of the
  // coefficients), here computed by 5-point Gauss–Legendre, exact for this degree-7 integrand.
  const Vec3 a(0.3, -0.2, 0.1), b(2.0, 1.0, -3.0), cc(-20.0, 15.0, 8.0), d(300.0, -200.0, 100.0);
  const double T = 0.02;
  for (int n = 2; n <= 4; ++n) {
    const Vec3 dd = n >= 4 ? d : Vec3::Zero();
    const Vec3 c3 = n >= 3 ? cc : Vec3::Zero();
    auto th = [&](double t) -> Vec3 {
      return a * t + b * t * t / 2.0 + c3 * t * t * t / 3.0 + dd * std::pow(t, 4) / 4.0;
    };
    auto w = [&](double t) -> Vec3 { return a + b * t + c3 * t * t + dd * t * t * t; };
    const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                         0.9061798459386640};
    const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                          0.2369268850561891};
    Vec3 exact = Vec3::Zero();
    for (int j = 0; j < 5; ++j) {
      const double t = 0.5 * T * (1.0 + x[j]);
      exact += 0.5 * T * wg[j] * 0.5 * th(t).cross(w(t));
    }
    std::vector<Vec3> d_i(n);
    Vec3 sum = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      d_i[i] = th((i + 1) * T / n) - th(i * T / n);
      sum += d_i[i];
    }
    const Vec3 coning = coning_rotation_vector(d_i.data(), n) - sum;
    // Round-off only: the correction is recovered by subtracting ΣΔθ (|θ| ≈ 6e-3 rad), so a few
    // ulps of |θ|.
    const double kRoundOff = 8.0 * 2.220446049250313e-16 * sum.norm();
    EXPECT_MAT_NEAR(coning, exact, kRoundOff) << "n = " << n;
    EXPECT_GT(exact.norm(), 1e-8);  // the correction is not trivially zero
  }
}

TEST(Sculling, TurningImuUnderFixedSpecificForceKnownAnswer) {
  // An IMU turning at constant ω while the specific force F is fixed in the axes of the update's
  // start (a static base on a turntable): f^p(t) = R(ωt)ᵀ·F, and the exact answer is T·F.
  // The increments Δv_i = ∫R(−ωt)F dt are exact (Rodrigues integral, as in exact_motion.hpp).
  const Vec3 w(0.12, -0.08, 0.1);  // ≈ 10°/s
  const Vec3 F(0.5, -1.0, 9.8);
  const double T = 0.02;
  for (int n = 1; n <= 4; ++n) {
    const double h = T / n;
    test::RotatingMotion m;
    m.axis_p = w.normalized();
    m.rate = w.norm();
    m.dt = h;
    std::vector<Vec3> dth(n), dv(n);
    for (int i = 0; i < n; ++i) {
      dth[i] = w * h;
      dv[i] = m.integral_R(i) * F;
    }
    const Vec3 prev_th = w * h, prev_dv = m.integral_R(-1) * F;  // the sample before t = 0
    Vec3 th = Vec3::Zero(), v = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      th += dth[i];
      v += dv[i];
    }
    const Vec3 scul = sculling_correction(dth.data(), dv.data(), n, &prev_th, &prev_dv);
    const Vec3 rot = v + 0.5 * th.cross(v) + th.cross(th.cross(v)) / 6.0;
    const Vec3 exact = T * F;
    // Rotation + sculling are exact to third order: the residual is the fourth-order term
    // c_n·|ωT|²·(ωT × F)T (docs/navigation.md) with c = 1/24, 0, 0, 0, plus
    // fifth order |ω|⁴T⁵|F|/120 < 1e-11 m/s.
    const double c[5] = {0.0, 1.0 / 24.0, 0.0, 0.0, 0.0};
    const Vec3 fourth = c[n] * th.squaredNorm() * th.cross(v);
    constexpr double kFifthOrderTol = 1e-11;
    EXPECT_MAT_NEAR(rot + scul, exact + fourth, kFifthOrderTol) << "n = " << n;
    // Without sculling the error is third order, |ω|²T³|F|/12 ≈ 2e-7 m/s.
    EXPECT_GT((rot - exact).norm(), 1e-8) << "sculling must matter here, n = " << n;
  }
}

TEST(Rv2qFast, MatchesExactMapAcrossTheSeriesBoundary) {
  for (double a : {0.0, 1e-12, 1e-6, 1e-3, 0.0099, 0.0101, 0.3, 3.0}) {
    const Vec3 rv = a * Vec3(0.48, -0.6, 0.64);
    EXPECT_QUAT_NEAR(rv2q_fast(rv), rv2q(rv), 2e-16) << a;
  }
}

TEST(Strapdown, StaticBaseOneUpdateKeepsRestAndCoriolisKnownAnswer) {
  const Mat3 C_n_p = a2m(Vec3(1.0 * deg, -2.0 * deg, 30.0 * deg));
  test::StaticMotion m{kSite, C_n_p, 0.01};
  StrapdownOptions opt;
  opt.vertical = VerticalChannel::kFree;
  Strapdown sd(start_state(C_n_p, kSite), m.dt, opt);
  EXPECT_FALSE(sd.push(m.dtheta(), m.dv()));
  EXPECT_TRUE(sd.push(m.dtheta(), m.dv()));
  EXPECT_EQ(sd.state().index, 2);
  // At rest, specific force balances gravity: velocity and position stay put (round-off).
  EXPECT_MAT_NEAR(sd.state().v_n, Vec3::Zero(), 1e-15);
  EXPECT_NEAR(sd.state().pos.lat, kSite.lat, 1e-18);
  EXPECT_NEAR(sd.state().pos.h, kSite.h, 1e-15);
  EXPECT_NEAR(sd.gravity(), earth::normal_gravity(kSite.lat, kSite.h), 1e-12);
  EXPECT_MAT_NEAR(sd.f_n(), Vec3(0.0, 0.0, sd.gravity()), 1e-13);

  // Moving east at 10 m/s with the specific force of rest: the velocity changes by
  // −(2ω_ie + ω_en) × v · T exactly (the mid-interval velocity is the initial one on update 1).
  NavState s = start_state(C_n_p, kSite);
  s.v_n = Vec3(10.0, 0.0, 0.0);
  Strapdown sd2(s, m.dt, opt);
  sd2.push(m.dtheta(), m.dv());
  sd2.push(m.dtheta(), m.dv());
  const Vec3 w_en = earth::w_en_n(kSite, s.v_n);
  const Vec3 w_ie = earth::w_ie_n(kSite.lat);
  const Vec3 expected_dv = -(2.0 * w_ie + w_en).cross(s.v_n) * 0.02;
  // Besides Coriolis, the n-frame turns by ζ = ω_in·T over the update while Δθ only carries the
  // Earth rate, so the transport part rotates the resolved specific force by −½ω_en·T × g_up·T.
  const Vec3 n_rot = -0.5 * (w_en * 0.02).cross(Vec3(0.0, 0.0, sd2.gravity() * 0.02));
  EXPECT_MAT_NEAR(sd2.state().v_n - s.v_n, expected_dv + n_rot, 1e-12);
  const double rn = earth::prime_vertical_radius(kSite.lat) + kSite.h;
  const double dlon = 0.5 * (10.0 + sd2.state().v_n.x()) * 0.02 / (rn * std::cos(kSite.lat));
  EXPECT_NEAR(sd2.state().pos.lon - kSite.lon, dlon, 1e-15);
}

struct RoundTrip {
  double max_horizontal_m = 0.0;
  double max_att_arcsec = 0.0;
  double max_speed = 0.0;
};

RoundTrip run_static(const Mat3& C_n_p, double seconds, int n, VerticalChannel vc) {
  test::StaticMotion m{kSite, C_n_p, 0.01};
  StrapdownOptions opt;
  opt.samples_per_update = n;
  opt.vertical = vc;
  Strapdown sd(start_state(C_n_p, kSite), m.dt, opt);
  const Vec3 dth = m.dtheta(), dv = m.dv();
  const long samples = std::lround(seconds / m.dt);
  RoundTrip r;
  for (long k = 0; k < samples; ++k) {
    if (!sd.push(dth, dv) || k % 1000 != 999) continue;
    const NavState& s = sd.state();
    r.max_horizontal_m = std::max(r.max_horizontal_m, position_error_enu(s.pos, kSite).head<2>().norm());
    r.max_att_arcsec =
        std::max(r.max_att_arcsec, misalignment(s.q_n_p.toRotationMatrix(), C_n_p).norm() / arcsec);
    r.max_speed = std::max(r.max_speed, s.v_n.head<2>().norm());
  }
  return r;
}

// Perfect-IMU round trips, shortened from the 3-day figures of docs/navigation.md. On a static
// base the exact increments make every update cancel to round-off, so the bounds are 1/100 of
// the 3-day targets (1 cm, 1e-4″) and still far above the round-off floor.
constexpr double kStaticPositionTol = 1e-4;  // m over 2 h
constexpr double kStaticAttitudeTol = 1e-6;  // arcsec over 2 h

TEST(StrapdownRoundTrip, StaticBaseTwoHours) {
  for (int n = 1; n <= 4; ++n) {
    const Mat3 C = a2m(Vec3(3.0 * deg, -5.0 * deg, -123.0 * deg));
    const RoundTrip r = run_static(C, 7200.0, n, VerticalChannel::kHold);
    EXPECT_LT(r.max_horizontal_m, kStaticPositionTol) << n;
    EXPECT_LT(r.max_att_arcsec, kStaticAttitudeTol) << n;
  }
}

TEST(StrapdownRoundTrip, StaticBaseDampedVerticalStaysAtRest) {
  const RoundTrip r = run_static(a2m(Vec3(0.0, 0.0, 0.7)), 3600.0, 2, VerticalChannel::kDamped);
  EXPECT_LT(r.max_horizontal_m, kStaticPositionTol);
  EXPECT_LT(r.max_att_arcsec, kStaticAttitudeTol);
}

RoundTrip run_rotating(const Vec3& axis_p, double rate, double seconds, int n, double* max_dh = nullptr,
                       VerticalChannel vc = VerticalChannel::kHold) {
  test::RotatingMotion m{kSite, a2m(Vec3(2.0 * deg, 1.0 * deg, 40.0 * deg)), axis_p, rate, 0.01};
  StrapdownOptions opt;
  opt.samples_per_update = n;
  opt.vertical = vc;
  Strapdown sd(start_state(m.C_n_p0, kSite), m.dt, opt);
  const long samples = std::lround(seconds / m.dt);
  RoundTrip r;
  Vec3 dth, dv;
  for (long k = 0; k < samples; ++k) {
    m.increments(k, dth, dv);
    if (!sd.push(dth, dv) || k % 500 != 499) continue;
    const NavState& s = sd.state();
    r.max_horizontal_m = std::max(r.max_horizontal_m, position_error_enu(s.pos, kSite).head<2>().norm());
    r.max_att_arcsec =
        std::max(r.max_att_arcsec, misalignment(s.q_n_p.toRotationMatrix(), m.C_n_p(k)).norm() / arcsec);
    r.max_speed = std::max(r.max_speed, s.v_n.head<2>().norm());
    if (max_dh) *max_dh = std::max(*max_dh, std::abs(s.pos.h - kSite.h));
  }
  return r;
}

// Rotation at 10°/s: the 3-day targets are 5 cm and 1e-3″; over 1 h the errors must stay 1/10
// of them (they grow at most linearly in time).
constexpr double kRotatingPositionTol = 5e-3;  // m over 1 h
constexpr double kRotatingAttitudeTol = 1e-4;  // arcsec over 1 h

TEST(StrapdownRoundTrip, RotatingAboutEachAxisOneHour) {
  const double rate = 10.0 * deg;
  for (const Vec3& axis :
       {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()), Vec3(Vec3(1.0, -2.0, 2.0) / 3.0)}) {
    const RoundTrip r = run_rotating(axis, rate, 3600.0, 2);
    EXPECT_LT(r.max_horizontal_m, kRotatingPositionTol) << axis.transpose();
    EXPECT_LT(r.max_att_arcsec, kRotatingAttitudeTol) << axis.transpose();
  }
}

TEST(StrapdownRoundTrip, RotatingWithOneToFourSamplesPerUpdate) {
  for (int n = 1; n <= 4; ++n) {
    const RoundTrip r = run_rotating(Vec3(0.0, 0.6, 0.8), -10.0 * deg, 1800.0, n);
    EXPECT_LT(r.max_horizontal_m, kRotatingPositionTol) << n;
    EXPECT_LT(r.max_att_arcsec, kRotatingAttitudeTol) << n;
  }
}

TEST(StrapdownRoundTrip, RotatingFreeVerticalChannelHasNoThirdOrderBias) {
  // Rotation about a horizontal axis: without the ⅙Δθ×(Δθ×Δv) term the vertical specific force
  // would be biased by T²ω²g/6 ≈ 2e-5 m/s², i.e. 1.4 m of height in 6 min. With it, the height
  // error stays at the level of the free channel's amplification of round-off.
  double max_dh = 0.0;
  run_rotating(Vec3::UnitX(), 10.0 * deg, 360.0, 2, &max_dh, VerticalChannel::kFree);
  EXPECT_LT(max_dh, 1e-3);
}

TEST(StrapdownRoundTrip, SwayingBaseOneHour) {
  // A moored ship: pitch 5° over 10 s, roll 3° over 8 s, yaw 2° over 12 s. The sway's coning and
  // sculling are real; the errors must still stay at the round-trip level of the rotating tests.
  test::SwayingMotion m;
  m.site = kSite;
  m.att0 = Vec3(1.0 * deg, -1.0 * deg, 30.0 * deg);
  m.amplitude = Vec3(5.0 * deg, 3.0 * deg, 2.0 * deg);
  for (int n : {1, 2, 3, 4}) {
    StrapdownOptions opt;
    opt.samples_per_update = n;
    Strapdown sd(start_state(m.C_n_p_at(0.0), kSite), m.dt, opt);
    double max_pos = 0.0, max_att = 0.0;
    Vec3 dth, dv;
    for (long k = 0; k < 360000; ++k) {
      m.increments(k, dth, dv);
      if (!sd.push(dth, dv) || k % 500 != 499) continue;
      max_pos = std::max(max_pos, position_error_enu(sd.state().pos, kSite).head<2>().norm());
      max_att =
          std::max(max_att, misalignment(sd.state().q_n_p.toRotationMatrix(), m.C_n_p(k)).norm() / arcsec);
    }
    EXPECT_LT(max_pos, kRotatingPositionTol) << n;
    EXPECT_LT(max_att, kRotatingAttitudeTol) << n;
    std::printf("sway n=%d: %.3e m, %.3e arcsec\n", n, max_pos, max_att);
  }
}

TEST(StrapdownOptions, Validation) {
  StrapdownOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.samples_per_update = 5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("samples_per_update"), std::string::npos);
}

// Preconditions are checked in every build type (an assert vanishes in Release): before these
// checks, samples_per_update = 5 wrote past the 4-sample buffers, and dt = 0 or a state at a
// pole gave NaN without a word.
namespace preconditions {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(StrapdownPreconditions, SamplesPerUpdateOutsideOneToFourThrows) {
  for (int n : {-1, 0, 5, 100}) {
    StrapdownOptions opt;
    opt.samples_per_update = n;
    EXPECT_THROW(Strapdown(start_state(Mat3::Identity(), kSite), 0.01, opt), std::invalid_argument) << n;
  }
  try {
    StrapdownOptions opt;
    opt.samples_per_update = 5;
    Strapdown sd(start_state(Mat3::Identity(), kSite), 0.01, opt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("samples_per_update must be 1 to 4"), std::string::npos) << e.what();
  }
}

TEST(StrapdownPreconditions, BadSamplingIntervalThrows) {
  for (double dt : {0.0, -0.01, kNaN, kInf})
    EXPECT_THROW(Strapdown(start_state(Mat3::Identity(), kSite), dt), std::invalid_argument) << dt;
}

TEST(StrapdownPreconditions, BadOptionValuesThrow) {
  StrapdownOptions a;
  a.vertical_period = kInf;
  StrapdownOptions b;
  b.vertical_damping = kNaN;
  StrapdownOptions c;
  c.reference_height = kInf;
  StrapdownOptions d;
  d.earth_refresh_angle = -1.0;
  for (const StrapdownOptions& o : {a, b, c, d})
    EXPECT_THROW(Strapdown(start_state(Mat3::Identity(), kSite), 0.01, o), std::invalid_argument);
  StrapdownOptions nan_height;  // NaN is the documented "initial height"
  EXPECT_NO_THROW(Strapdown(start_state(Mat3::Identity(), kSite), 0.01, nan_height));
}

TEST(StrapdownPreconditions, BadStatesThrowInTheConstructorAndInSetState) {
  std::vector<NavState> bad;
  NavState s = start_state(Mat3::Identity(), kSite);
  s.q_n_p = Quat(0.0, 0.0, 0.0, 0.0);
  bad.push_back(s);
  s = start_state(Mat3::Identity(), kSite);
  s.q_n_p.w() = kNaN;
  bad.push_back(s);
  s = start_state(Mat3::Identity(), kSite);
  s.v_n.x() = kInf;
  bad.push_back(s);
  s = start_state(Mat3::Identity(), kSite);
  s.pos.h = kNaN;
  bad.push_back(s);
  for (double lat : {90.0 * deg, -90.0 * deg, 95.0 * deg}) {
    s = start_state(Mat3::Identity(), kSite);
    s.pos.lat = lat;
    bad.push_back(s);
  }
  Strapdown sd(start_state(Mat3::Identity(), kSite), 0.01);
  for (const NavState& b : bad) {
    EXPECT_THROW(Strapdown(b, 0.01), std::invalid_argument);
    EXPECT_THROW(sd.set_state(b), std::invalid_argument);
  }
  // The navigator is untouched by a rejected state.
  EXPECT_EQ(sd.state().pos.lat, kSite.lat);
}

TEST(StrapdownPreconditions, ConingAndScullingTakeOneToFourSamples) {
  const Vec3 d[4] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3::UnitX()};
  for (int n : {0, 5}) {
    EXPECT_THROW(coning_rotation_vector(d, n), std::invalid_argument) << n;
    EXPECT_THROW(sculling_correction(d, d, n), std::invalid_argument) << n;
  }
  EXPECT_NO_THROW(coning_rotation_vector(d, 4));
}
}  // namespace preconditions

// ---- Independent answers on a moving base and for the vertical loop. ----

// A vehicle moving east at constant ground speed v along the parallel of latitude L at height h,
// with a fixed attitude C_n_p in the local level frame. Its equations of motion give everything in
// closed form: the n frame turns at ω_in = ω_ie + ω_en with ω_en = (0, v/(R_N+h), v·tanL/(R_N+h)),
// so the IMU senses the constant rate ω_ip^p = C_p_n·ω_in; v̇ = 0 needs the constant specific force
// f^n = (2ω_ie + ω_en)×v + (0, 0, γ); both are constant in p, so Δθ = ω·dt and Δv = f·dt exactly.
// The truth at t: latitude L, height h, velocity v, attitude C_n_p, longitude λ0 + v·t/((R_N+h)·cosL).
struct EastwardMotion {
  earth::Geodetic start;
  double speed = 0.0;  // [m/s]
  Mat3 C_n_p = Mat3::Identity();
  double dt = 0.01;

  double rn() const { return earth::prime_vertical_radius(start.lat) + start.h; }
  Vec3 v_n() const { return Vec3(speed, 0.0, 0.0); }
  Vec3 w_en() const { return Vec3(0.0, speed / rn(), speed * std::tan(start.lat) / rn()); }
  Vec3 dtheta() const { return C_n_p.transpose() * (earth::w_ie_n(start.lat) + w_en()) * dt; }
  Vec3 dv() const {
    const Vec3 f_n = (2.0 * earth::w_ie_n(start.lat) + w_en()).cross(v_n()) +
                     Vec3(0.0, 0.0, earth::normal_gravity(start.lat, start.h));
    return C_n_p.transpose() * f_n * dt;
  }
  NavState truth(std::int64_t samples) const {
    NavState s;
    s.index = samples;
    s.q_n_p = m2q(C_n_p);
    s.v_n = v_n();
    s.pos = start;
    s.pos.lon += speed * static_cast<double>(samples) * dt / (rn() * std::cos(start.lat));
    return s;
  }
};

struct MovingErrors {
  double pos_m = 0.0, vel_mps = 0.0, att_arcsec = 0.0;
};

// Errors of a navigator against EastwardMotion's closed form, checked every 10 s, from sample
// `from` to `to`.
MovingErrors run_eastward(Strapdown& sd, const EastwardMotion& m, std::int64_t from, std::int64_t to) {
  MovingErrors e;
  const Vec3 dth = m.dtheta(), dv = m.dv();
  for (std::int64_t k = from; k < to; ++k) {
    if (!sd.push(dth, dv) || (k + 1) % 1000 != 0) continue;
    const NavState t = m.truth(k + 1);
    const NavState& s = sd.state();
    EXPECT_EQ(s.index, t.index);
    e.pos_m = std::max(e.pos_m, position_error_enu(s.pos, t.pos).norm());
    e.vel_mps = std::max(e.vel_mps, (s.v_n - t.v_n).norm());
    e.att_arcsec = std::max(e.att_arcsec, misalignment(s.q_n_p.toRotationMatrix(), m.C_n_p).norm() / arcsec);
  }
  return e;
}

// Over 2 h at 20 m/s (144 km) the increments are exact and constant, so the only error is
// round-off (measured: 3e-9 m, 7e-13 m/s, 6e-12″); the bounds leave a factor of 100 or more
// above it. A wrong transport rate, Coriolis term or position update would exceed them by many
// orders of magnitude: ω_en alone turns the frame by v·t/R ≈ 1.3° over the run.
constexpr double kMovingPositionTol = 1e-6;   // [m]
constexpr double kMovingVelocityTol = 1e-10;  // [m/s]
constexpr double kMovingAttitudeTol = 1e-9;   // [arcsec]

TEST(StrapdownMovingBase, ConstantVelocityAlongAParallelMatchesTheClosedForm) {
  for (int n = 1; n <= 4; ++n) {
    for (const double lat : {34.0 * deg, -60.0 * deg}) {
      EastwardMotion m{earth::Geodetic{lat, 108.9 * deg, 380.0}, 20.0, a2m(Vec3(2.0 * deg, -1.0 * deg, 75.0 * deg))};
      StrapdownOptions opt;
      opt.samples_per_update = n;
      opt.vertical = VerticalChannel::kDamped;
      Strapdown sd(m.truth(0), m.dt, opt);
      const MovingErrors e = run_eastward(sd, m, 0, 720000);
      EXPECT_LT(e.pos_m, kMovingPositionTol) << n << " " << lat;
      EXPECT_LT(e.vel_mps, kMovingVelocityTol) << n << " " << lat;
      EXPECT_LT(e.att_arcsec, kMovingAttitudeTol) << n << " " << lat;
      // The longitude really moved: 144 km along the parallel.
      EXPECT_NEAR(position_error_enu(sd.state().pos, m.start).x(), 20.0 * 7200.0, 1.0);
      std::printf("eastward n=%d lat=%.0f: %.3e m, %.3e m/s, %.3e arcsec\n", n, lat / deg, e.pos_m, e.vel_mps,
                  e.att_arcsec);
    }
  }
}

TEST(StrapdownSetState, ContinuesFromTheNewStateAsTheClosedFormDoes) {
  // A navigator started at a wrong place and speed (it knows nothing of the motion) is given the
  // true state after 100 s; from there it must follow the closed form as a navigator started
  // right would, with no memory of the wrong state (extrapolation, Earth terms, compensation).
  const EastwardMotion m{earth::Geodetic{45.0 * deg, 10.0 * deg, 100.0}, 15.0,
                         a2m(Vec3(-3.0 * deg, 2.0 * deg, -120.0 * deg))};
  for (int n : {1, 2, 4}) {
    StrapdownOptions opt;
    opt.samples_per_update = n;
    NavState wrong = m.truth(0);
    wrong.pos = earth::Geodetic{-20.0 * deg, 0.0, 5000.0};
    wrong.v_n = Vec3(-3.0, 40.0, 0.0);
    wrong.q_n_p = m2q(a2m(Vec3(10.0 * deg, 0.0, 0.0)));
    Strapdown sd(wrong, m.dt, opt);
    run_eastward(sd, m, 0, 10000);  // errors of the wrong start are large; not checked
    ASSERT_EQ(sd.pending(), 0);
    sd.set_state(m.truth(10000));
    EXPECT_EQ(sd.state().index, 10000);
    const MovingErrors e = run_eastward(sd, m, 10000, 370000);  // one hour more
    EXPECT_LT(e.pos_m, kMovingPositionTol) << n;
    EXPECT_LT(e.vel_mps, kMovingVelocityTol) << n;
    EXPECT_LT(e.att_arcsec, kMovingAttitudeTol) << n;
  }
}

TEST(StrapdownSetState, KeepsThePendingSamplesOfTheCurrentUpdate) {
  // With 4 samples per update and 3 pushed, set_state(truth at the last completed update) keeps
  // the 3: the next push completes the update, which must then be the truth 4 samples later.
  const EastwardMotion m{earth::Geodetic{30.0 * deg, 0.0, 0.0}, 10.0, a2m(Vec3(0.0, 0.0, 30.0 * deg))};
  StrapdownOptions opt;
  opt.samples_per_update = 4;
  NavState off = m.truth(0);
  off.v_n.y() = 0.5;
  Strapdown sd(off, m.dt, opt);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(sd.push(m.dtheta(), m.dv()));
  sd.set_state(m.truth(0));
  EXPECT_EQ(sd.pending(), 3);
  EXPECT_TRUE(sd.push(m.dtheta(), m.dv()));
  const NavState t = m.truth(4);
  EXPECT_EQ(sd.state().index, 4);
  EXPECT_LT(position_error_enu(sd.state().pos, t.pos).norm(), 1e-9);
  EXPECT_MAT_NEAR(sd.state().v_n, t.v_n, 1e-12);
  EXPECT_LT(misalignment(sd.state().q_n_p.toRotationMatrix(), m.C_n_p).norm(), 1e-15);
}

// The damped vertical loop, δḧ + 2ζω0·δḣ + ω0²·δh = 0 (docs/navigation.md), from a height error
// δh0 on a static perfect IMU. At t = 0 the vertical velocity is right (0), so δḣ(0) = −k1·δh0
// = −2ζω0·δh0, and the solution is δh(t) = δh0·e^(−ζω0t)·(cos ωd·t − (ζω0/ωd)·sin ωd·t), with
// ωd = ω0·√(1 − ζ²). The gravity is refreshed every update (earth_refresh_height = 0), so the
// only departures are the gravity gradient's difference from 2γ/R (a relative 1e-4 of ω0²) and
// the discrete update (ω0·T = 2e-4).
struct VerticalRun {
  std::vector<double> t, dh;
};

VerticalRun run_vertical(double period, double damping, double dh0, double seconds) {
  test::StaticMotion m{kSite, a2m(Vec3(1.0 * deg, 2.0 * deg, 40.0 * deg)), 0.01};
  StrapdownOptions opt;
  opt.vertical = VerticalChannel::kDamped;
  opt.vertical_period = period;
  opt.vertical_damping = damping;
  opt.reference_height = kSite.h;
  opt.earth_refresh_height = 0.0;
  NavState s = start_state(m.C_n_p, kSite);
  s.pos.h += dh0;
  Strapdown sd(s, m.dt, opt);
  VerticalRun r;
  r.t.push_back(0.0);
  r.dh.push_back(dh0);
  const Vec3 dth = m.dtheta(), dv = m.dv();
  for (long k = 0; k < std::lround(seconds / m.dt); ++k) {
    if (!sd.push(dth, dv)) continue;
    r.t.push_back(static_cast<double>(sd.state().index) * m.dt);
    r.dh.push_back(sd.state().pos.h - kSite.h);
  }
  return r;
}

TEST(StrapdownVerticalChannel, DampedLoopFollowsTheSecondOrderSolution) {
  for (const auto& [period, zeta] : {std::pair{600.0, 1.0 / std::sqrt(2.0)}, std::pair{300.0, 0.3}}) {
    const double dh0 = 100.0, w0 = 2.0 * M_PI / period, wd = w0 * std::sqrt(1.0 - zeta * zeta);
    const VerticalRun r = run_vertical(period, zeta, dh0, 3.0 * period);
    double worst = 0.0;
    for (size_t i = 0; i < r.t.size(); i += 50) {
      const double t = r.t[i];
      const double expect = dh0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) - zeta * w0 / wd * std::sin(wd * t));
      worst = std::max(worst, std::abs(r.dh[i] - expect));
    }
    EXPECT_LT(worst, 1e-3 * dh0) << period << " s, zeta " << zeta;
    std::printf("vertical loop %.0f s, zeta %.3f: worst %.3e m of %.0f m\n", period, zeta, worst, dh0);
  }
}

TEST(StrapdownVerticalChannel, PeriodAndDampingMeasuredFromTheOscillation) {
  // A lightly damped loop, measured as an experimenter would: the damped period from the
  // spacing of the zero crossings, the damping ratio from the logarithmic decrement of the
  // extremes, both compared with what the options ask for.
  const double period = 600.0, zeta = 0.1;
  const VerticalRun r = run_vertical(period, zeta, 100.0, 4.0 * period);
  std::vector<double> zeros, peaks;
  for (size_t i = 1; i + 1 < r.t.size(); ++i) {
    if ((r.dh[i] > 0.0) != (r.dh[i + 1] > 0.0))  // linear interpolation of the crossing
      zeros.push_back(r.t[i] + (r.t[i + 1] - r.t[i]) * r.dh[i] / (r.dh[i] - r.dh[i + 1]));
    if (std::abs(r.dh[i]) >= std::abs(r.dh[i - 1]) && std::abs(r.dh[i]) > std::abs(r.dh[i + 1]))
      peaks.push_back(std::abs(r.dh[i]));
  }
  ASSERT_GE(zeros.size(), 6u);
  ASSERT_GE(peaks.size(), 5u);
  const double measured_period = 2.0 * (zeros.back() - zeros.front()) / static_cast<double>(zeros.size() - 1);
  const double expected_period = period / std::sqrt(1.0 - zeta * zeta);
  // Measured: 3.6e-5 relative, the gravity gradient's departure from 2γ/R. Without the 2γ/R in
  // k2 the period would be 1.4% off.
  EXPECT_NEAR(measured_period / expected_period, 1.0, 3e-4);
  // Successive extremes (half a period apart) shrink by exp(−ζπ/√(1 − ζ²)).
  const double delta = std::log(peaks.front() / peaks.back()) / static_cast<double>(peaks.size() - 1);
  const double measured_zeta = delta / std::sqrt(M_PI * M_PI + delta * delta);
  EXPECT_NEAR(measured_zeta, zeta, 1e-4);
  std::printf("vertical loop: period %.4f s (expected %.4f), damping %.6f (expected %.6f)\n", measured_period,
              expected_period, measured_zeta, zeta);
}

}  // namespace
}  // namespace rinskit::nav
