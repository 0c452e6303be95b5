#include "rinskit/rotation/turntable_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::rotation {
namespace {
using units::deg;

TEST(Profile, TrapezoidAndTriangle) {
  const TrapezoidProfile p = make_profile(90 * deg, 10 * deg, 10 * deg);
  EXPECT_NEAR(p.t_accel, 1.0, 1e-15);
  EXPECT_NEAR(p.t_cruise, 8.0, 1e-14);
  EXPECT_NEAR(sample(p, p.duration()).angle, 90 * deg, 1e-15);
  EXPECT_NEAR(sample(p, 0.5).angle, 0.5 * 10 * deg * 0.25, 1e-16);
  const TrapezoidProfile tri = make_profile(-1 * deg, 10 * deg, 10 * deg);
  EXPECT_NEAR(tri.peak_rate, std::sqrt(10.0) * deg, 1e-15);
  EXPECT_NEAR(tri.t_cruise, 0.0, 0.0);
  EXPECT_NEAR(sample(tri, tri.duration()).angle, -1 * deg, 1e-16);
  EXPECT_NEAR(sample(tri, tri.t_accel).rate, -std::sqrt(10.0) * deg, 1e-15);
}

TEST(TurntableMotion, Fan48ReproducesTable2NavigationColumn) {
  const TurntableMotion m(io::load_scheme("fan48"));
  ASSERT_EQ(m.steps().size(), 48u);
  // Table 2, navigation-frame column (row 10 corrected), one entry per sequence 1-12, 25-36.
  const char* nav[] = {"+E", "-N", "-N", "-E", "+N", "+N", "+E", "+N", "+N", "-E", "-N", "-N"};
  const char* nav2[] = {"-N", "-N", "+E", "+N", "+N", "-E", "+N", "+N", "+E", "-N", "-N", "-E"};
  auto name = [](const ResolvedStep& r) {
    const Vec3 a = r.axis_b * (r.step.angle > 0 ? 1.0 : -1.0);
    for (int j = 0; j < 3; ++j)
      if (std::abs(std::abs(a(j)) - 1.0) < 1e-12) return std::string(a(j) > 0 ? "+" : "-") + "ENU"[j];
    return std::string("?");
  };
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(name(m.steps()[i]), nav[i]) << "sequence " << i + 1;
    EXPECT_EQ(name(m.steps()[24 + i]), nav2[i]) << "sequence " << 25 + i;
  }
  // Sequences 1-12 return to A (the start), and so do 1-24, 25-36 and the whole period.
  EXPECT_MAT_NEAR(m.steps()[11].C_b_p_end, Mat3::Identity(), 1e-12);
  EXPECT_MAT_NEAR(m.steps()[23].C_b_p_end, Mat3::Identity(), 1e-12);
  EXPECT_MAT_NEAR(m.steps()[35].C_b_p_end, Mat3::Identity(), 1e-12);
  EXPECT_MAT_NEAR(m.steps()[47].C_b_p_end, Mat3::Identity(), 1e-12);
  EXPECT_NEAR(m.net_inner(), 0.0, 1e-12);
  EXPECT_NEAR(m.net_outer(), 0.0, 1e-12);
  EXPECT_NEAR(m.period(), 48 * 20.0, 1e-9);
}

TEST(TurntableMotion, BuiltinsResolveAndClose) {
  for (const auto& n : io::builtin_scheme_names()) {
    const TurntableMotion m(io::load_scheme(n));
    if (m.steps().empty()) continue;
    EXPECT_LT(orthonormality_error(m.at(123.4).C_b_p), 1e-13) << n;
  }
  const TurntableMotion y(io::load_scheme("yuan16"));
  EXPECT_MAT_NEAR(y.steps().back().C_b_p_end, Mat3::Identity(), 1e-12);
}

TEST(TurntableMotion, StateMatchesGimbalFormulaAndFiniteDifferences) {
  const TurntableMotion m(io::load_scheme("fan48"));
  const double h = 1e-5;
  for (double t : {0.3, 0.99, 5.0, 9.5, 21.7, 45.2, 300.1, 959.0, 1000.5, 2e5 + 0.4}) {
    const TurntableState s = m.at(t);
    EXPECT_MAT_NEAR(s.C_b_p, m.C_b_p(s.inner, s.outer), 1e-12) << "t=" << t;
    // ω_bp^p from the central difference of C_b_p: [ω×] ≈ Cᵀ·(C(t+h) − C(t−h))/2h.
    // Divide by the step actually taken: t ± h rounds at large t.
    const double tp = t + h, tm = t - h, hh = tp - tm;
    const Mat3 dC = (m.at(tp).C_b_p - m.at(tm).C_b_p) / hh;
    const Mat3 W = s.C_b_p.transpose() * dC;
    const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_MAT_NEAR(w_fd, s.w_bp_p, 1e-8) << "t=" << t;
    const Vec3 dw_fd = (m.at(tp).w_bp_p - m.at(tm).w_bp_p) / hh;
    EXPECT_MAT_NEAR(dw_fd, s.dw_bp_p, 1e-6) << "t=" << t;
    const double di = (m.at(tp).inner - m.at(tm).inner) / hh;
    EXPECT_NEAR(di, s.inner_rate, 1e-8);
  }
}

TEST(TurntableMotion, AxisAlongNoGimbalIsRejected) {
  Scheme s = io::load_scheme("fan48");
  s.steps[0].axis = AxisSpec{AxisKind::kImu, 2, +1};  // IMU z is Up: neither x nor North
  try {
    TurntableMotion m(s);
    FAIL();
  } catch (const SchemeError& e) {
    EXPECT_EQ(e.step(), 0);
    EXPECT_EQ(e.field(), "axis");
  }
}

TEST(TurntableMotion, AttitudeFromAxes) {
  Mat3 C;
  ASSERT_TRUE(attitude_from_axes("U,E,N", &C));
  EXPECT_MAT_NEAR(C * Vec3::UnitX(), Vec3::UnitZ(), 0.0);
  ASSERT_TRUE(attitude_from_axes("N,E,D", &C));
  EXPECT_MAT_NEAR(C * Vec3::UnitZ(), -Vec3::UnitZ(), 0.0);
  EXPECT_FALSE(attitude_from_axes("E,E,U", &C));
  EXPECT_FALSE(attitude_from_axes("E,N,D", &C));  // left-handed
  EXPECT_EQ(describe_attitude(Mat3::Identity()), "x:E y:N z:U");
}

TEST(TurntableMotion, StartAfterRestsThenRunsTheSchemeShifted) {
  Scheme s = io::load_scheme("fan48");
  const TurntableMotion plain(s);
  s.start_after = 123.0;
  const TurntableMotion late(s);
  EXPECT_DOUBLE_EQ(late.start_after(), 123.0);
  EXPECT_DOUBLE_EQ(late.period(), plain.period());
  for (double t : {-5.0, 0.0, 60.0, 122.999}) {
    const TurntableState st = late.at(t);
    EXPECT_EQ(st.step, -1) << t;
    EXPECT_EQ(st.phase, Phase::kDwelling);
    EXPECT_EQ(st.inner, 0.0);
    EXPECT_EQ(st.outer, 0.0);
    EXPECT_MAT_NEAR(st.C_b_p, s.turntable.C_b_p0, 0.0);
    EXPECT_EQ(st.w_bp_p.norm(), 0.0);
  }
  for (double t : {0.0, 0.5, 4.0, 333.3, 1500.0}) {
    const TurntableState a = late.at(t + 123.0), b = plain.at(t);
    EXPECT_EQ(a.step, b.step) << t;
    EXPECT_NEAR(a.inner, b.inner, 1e-12) << t;
    EXPECT_NEAR(a.outer, b.outer, 1e-12) << t;
    EXPECT_MAT_NEAR(a.w_bp_p, b.w_bp_p, 1e-12);
  }
  s.start_after = -1.0;
  EXPECT_THROW(validate(s), SchemeError);
}

TEST(TurntableMotion, TimesOutsideTheTimeLineThrow) {
  // NaN or a huge t converted an out-of-range double to an integer period count (undefined).
  const TurntableMotion m(io::load_scheme("fan48"));
  for (double t : {-1e300, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 1e300})
    EXPECT_THROW(m.at(t), std::invalid_argument) << t;
  EXPECT_NO_THROW(m.at(0.0));
  EXPECT_NO_THROW(m.at(30.0 * 86400.0));
}

TEST(Profile, NonPositiveOrNonFiniteTimingThrows) {
  // A zero rate or acceleration divided by zero and gave an infinite or NaN duration.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_profile(90 * deg, 0.0, 10 * deg), std::invalid_argument);
  EXPECT_THROW(make_profile(90 * deg, 10 * deg, 0.0), std::invalid_argument);
  EXPECT_THROW(make_profile(90 * deg, -10 * deg, 10 * deg), std::invalid_argument);
  EXPECT_THROW(make_profile(nan, 10 * deg, 10 * deg), std::invalid_argument);
  EXPECT_THROW(make_profile(90 * deg, std::numeric_limits<double>::infinity(), 10 * deg), std::invalid_argument);
}

}  // namespace
}  // namespace rinskit::rotation
