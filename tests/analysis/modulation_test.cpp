#include "rinskit/analysis/modulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "rinskit/analysis/modulation_symbolic.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "support/eigen_matchers.hpp"

namespace rinskit::analysis {
namespace {
using rotation::TurntableMotion;
using units::deg;
using units::pi;

// Closed forms of multiples of 90° carry only the rounding of sin/cos and of the attitude
// products: a few ulps of coefficients of order π.
constexpr double kExact = 1e-12;
// Composite Simpson with 400 intervals per phase on the exact kinematics: its error is
// h⁴·max|f''''|/180 ≈ (0.025 s)⁴·(0.17 rad/s)⁴/180 relative, far below this.
constexpr double kQuadrature = 1e-9;

// The 3×9 map as the vector multiplying e (one row of Δφ).
Vec9 row(const Mat3x9& M, int r) { return M.row(r).transpose(); }

// 9 coefficients from (element index, value) pairs.
Vec9 coeffs(std::initializer_list<std::pair<int, double>> terms) {
  Vec9 v = Vec9::Zero();
  for (const auto& [k, c] : terms) v(k) += c;
  return v;
}
constexpr int E11 = 0, E12 = 1, E13 = 2, E21 = 3, E22 = 4, E23 = 5, E31 = 6, E32 = 7, E33 = 8;

TEST(Modulation, ElementNamesAndVector) {
  EXPECT_EQ(e_name(0), "E11");
  EXPECT_EQ(e_name(5), "E23");
  EXPECT_EQ(e_name(8), "E33");
  Mat3 E;
  E << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const Vec9 e = e_vector(E);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(e(k), k + 1.0);
}

TEST(Modulation, AngleIntegralIsTheIntegralOfRodrigues) {
  // ∫_0^α R dθ by Simpson on R itself, for an oblique axis and an angle beyond π.
  const Vec3 u = Vec3(0.3, -0.5, 0.8).normalized();
  const double alpha = 4.1;
  const int n = 2000;
  Mat3 sum = Mat3::Zero();
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * rotation_matrix(u, alpha * i / n);
  }
  sum *= alpha / n / 3.0;
  EXPECT_MAT_NEAR(rotation_angle_integral(u, alpha), sum, kQuadrature);
}

TEST(Modulation, ProfileMomentsKnownAnswers) {
  for (const auto& p : {rotation::make_profile(-90 * deg, 10 * deg, 10 * deg),    // trapezoid
                        rotation::make_profile(180 * deg, 10 * deg, 0.5 * deg)}) {  // triangle
    const double T = p.duration();
    const ProfileMoments m = profile_moments(p);
    EXPECT_DOUBLE_EQ(m.time, T);
    // θ(T − t) = α − θ(t): the mean angle is α/2, and cos/sin moments follow by symmetry:
    // ∫cos θ = ∫cos(α − θ), so ∫(cos θ − cos(α−θ)) = 0, i.e. (1 − cos α)∫cos θ = sin α ∫sin θ.
    EXPECT_NEAR(m.theta, p.angle * T / 2, 1e-13 * T);
    EXPECT_NEAR((1 - std::cos(p.angle)) * m.cos_theta, std::sin(p.angle) * m.sin_theta, 1e-13 * T);
    // The first ramp alone: θ = ±a t²/2, so ∫θ dt = ±a t³/6.
    const double ta = p.t_accel;
    const double sgn = p.angle < 0 ? -1.0 : 1.0;
    EXPECT_NEAR(profile_moments(p, ta).theta, sgn * p.acceleration * ta * ta * ta / 6, 1e-14 * T);
    // Cruise at ω from θ1 to θ2: ∫cos θ dt = (sin θ2 − sin θ1)/ω.
    if (p.t_cruise > 0) {
      const double th1 = rotation::sample(p, ta).angle, th2 = rotation::sample(p, ta + p.t_cruise).angle;
      const double w = sgn * p.peak_rate;
      const ProfileMoments a = profile_moments(p, ta), b = profile_moments(p, ta + p.t_cruise);
      EXPECT_NEAR(b.cos_theta - a.cos_theta, (std::sin(th2) - std::sin(th1)) / w, 1e-14 * T);
      EXPECT_NEAR(b.sin_theta - a.sin_theta, (std::cos(th1) - std::cos(th2)) / w, 1e-14 * T);
    }
  }
}

TEST(Modulation, Eq8HalfTurnsAboutImuAxes) {
  // Eq. (8): 180° about x, y, z from C_n_p = I; for −180° only the π term changes sign.
  const Mat3 I = Mat3::Identity();
  for (double s : {+1.0, -1.0}) {
    const Mat3x9 x = delta_phi_map(I, Vec3::UnitX(), s * pi);
    EXPECT_MAT_NEAR(row(x, 0), coeffs({{E11, s * pi}}), kExact);
    EXPECT_MAT_NEAR(row(x, 1), coeffs({{E31, -2}}), kExact);
    EXPECT_MAT_NEAR(row(x, 2), coeffs({{E21, 2}}), kExact);
    const Mat3x9 y = delta_phi_map(I, Vec3::UnitY(), s * pi);
    EXPECT_MAT_NEAR(row(y, 0), coeffs({{E32, 2}}), kExact);
    EXPECT_MAT_NEAR(row(y, 1), coeffs({{E22, s * pi}}), kExact);
    EXPECT_MAT_NEAR(row(y, 2), coeffs({{E12, -2}}), kExact);
    const Mat3x9 z = delta_phi_map(I, Vec3::UnitZ(), s * pi);
    EXPECT_MAT_NEAR(row(z, 0), coeffs({{E23, -2}}), kExact);
    EXPECT_MAT_NEAR(row(z, 1), coeffs({{E13, 2}}), kExact);
    EXPECT_MAT_NEAR(row(z, 2), coeffs({{E33, s * pi}}), kExact);
  }
}

// Table 2's form of an axis and angle: the axis letter without sign and the signed angle.
std::string table2(const Vec3& axis, double angle, const char* names) {
  for (int j = 0; j < 3; ++j)
    if (std::abs(std::abs(axis(j)) - 1.0) < 1e-12) {
      const double a = (axis(j) > 0 ? 1.0 : -1.0) * angle / deg;
      std::string out = a > 0 ? "+" : "";
      out += std::to_string(static_cast<int>(std::lround(a)));
      out += names[j];
      return out;
    }
  return "oblique";
}

TEST(Modulation, Fan48ReproducesTable2BothColumns) {
  const TurntableMotion m(io::load_scheme("fan48"));
  const auto seq = analyze_sequences(m);
  ASSERT_EQ(seq.size(), 48u);
  // Table 2 per sequence (a "±180°" row is two sequences of ±90°); row 10's navigation
  // column corrected to −90°E (NOTES.md).
  const char* nav[24] = {"+90E", "-90N", "-90N", "-90E", "+90N", "+90N", "+90E", "+90N", "+90N", "-90E", "-90N", "-90N",
                         "-90N", "-90N", "+90E", "+90N", "+90N", "-90E", "+90N", "+90N", "+90E", "-90N", "-90N", "-90E"};
  const char* imu[24] = {"+90X", "+90Z", "+90Z", "+90X", "-90Y", "-90Y", "+90X", "+90Z", "+90Z", "+90X", "-90Y", "-90Y",
                         "-90Y", "-90Y", "-90X", "+90Z", "+90Z", "-90X", "-90Y", "-90Y", "-90X", "+90Z", "+90Z", "-90X"};
  for (int i = 0; i < 12; ++i) {
    for (int half : {0, 1}) {
      const int k = i + 24 * half;  // sequences 1-12 and 25-36
      EXPECT_EQ(table2(seq[k].axis_n, seq[k].angle, "ENU"), nav[i + 12 * half]) << "sequence " << k + 1;
      EXPECT_EQ(table2(seq[k].axis_p, seq[k].angle, "XYZ"), imu[i + 12 * half]) << "sequence " << k + 1;
      // The inverse paths (13-24, 37-48): sequence 12+j retraces 13−j with the opposite angle.
      const int inv = 24 * half + 23 - i;
      EXPECT_MAT_NEAR(Vec3(seq[inv].axis_n * seq[inv].angle), Vec3(-seq[k].axis_n * seq[k].angle), kExact);
      EXPECT_MAT_NEAR(seq[inv].C_n_p_start, seq[k].C_n_p_end, kExact);
    }
  }
}

TEST(Modulation, Fan48Eq9HalfPeriodsSumToZero) {
  const auto r = analyze_modulation(io::load_scheme("fan48"));
  EXPECT_MAT_NEAR(r.delta_phi_half_period, Mat3x9::Zero(), kExact);
  EXPECT_MAT_NEAR(r.delta_phi_second_half_period, Mat3x9::Zero(), kExact);
  EXPECT_MAT_NEAR(r.delta_phi_period, Mat3x9::Zero(), kExact);
  // The terms of eq. (9) that the extraction kept legible: row 1 and rows 2,3 of Table 2.
  const auto& s = r.sequences;
  EXPECT_MAT_NEAR(row(s[0].delta_phi, 0), coeffs({{E11, pi / 2}}), kExact);
  EXPECT_MAT_NEAR(row(s[0].delta_phi, 1), coeffs({{E21, 1}, {E31, -1}}), kExact);
  EXPECT_MAT_NEAR(row(s[0].delta_phi, 2), coeffs({{E21, 1}, {E31, 1}}), kExact);
  const Mat3x9 rows23 = s[1].delta_phi + s[2].delta_phi;
  EXPECT_MAT_NEAR(row(rows23, 0), coeffs({{E23, -2}}), kExact);
  EXPECT_MAT_NEAR(row(rows23, 1), coeffs({{E33, -pi}}), kExact);
  EXPECT_MAT_NEAR(row(rows23, 2), coeffs({{E13, 2}}), kExact);
  EXPECT_EQ(symbolic_combination(row(s[0].delta_phi, 0)), "pi/2*E11");
  EXPECT_EQ(symbolic_combination(row(s[0].delta_phi, 1)), "E21-E31");
  EXPECT_EQ(symbolic_combination(row(rows23, 0)), "-2*E23");
  EXPECT_EQ(symbolic_combination(row(rows23, 1)), "-pi*E33");
  // Principle 2.2.1: ∫C dt over the period vanishes, in its dwell and rotation parts alike.
  EXPECT_MAT_NEAR(r.drift_integral_dwell, Mat3::Zero(), 1e-12 * r.period);
  EXPECT_MAT_NEAR(r.drift_integral_rotation, Mat3::Zero(), 1e-12 * r.period);
}

TEST(Modulation, Yuan16ReproducesTable3LeftColumn) {
  const auto r = analyze_modulation(io::load_scheme("yuan16"));
  ASSERT_EQ(r.sawtooth_east.size(), 16u);
  // Table 3, 16-sequence column: (a·E13 + b·E31)·g·T_S.
  const double a[16] = {2, 4, 8, 12, 16, 18, 20, 20, 22, 24, 28, 32, 36, 38, 40, 40};
  const double b[16] = {0, 2, 4, 8, 10, 12, 12, 12, 12, 14, 16, 20, 22, 24, 24, 24};
  for (int k = 0; k < 16; ++k)
    EXPECT_MAT_NEAR(r.sawtooth_east[k], coeffs({{E13, a[k]}, {E31, b[k]}}), kExact) << "sequence " << k + 1;
  EXPECT_DOUBLE_EQ(r.ts, 10.0);
  EXPECT_NEAR(r.sawtooth_sequences, 16.0, kExact);
  EXPECT_MAT_NEAR(r.sawtooth_east_mean, coeffs({{E13, 2.5}, {E31, 1.5}}), kExact);
  EXPECT_EQ(symbolic_combination(r.sawtooth_east_mean), "5/2*E13+3/2*E31");
}

TEST(Modulation, Fan48Table3FileReproducesTable3RightColumn) {
  const auto r = analyze_modulation(
      io::load_scheme("fan48-table3"));
  ASSERT_EQ(r.sawtooth_east.size(), 32u);
  // The 14 printed entries of Table 3's 48-sequence column, by the step that ends the row.
  // Row "5,6" with the erratum of NOTES.md: +2πE22, not −2πE22.
  struct Entry {
    const char* rows;
    int step;
    Vec9 value;
  };
  const Entry table[] = {
      {"1", 1, coeffs({{E21, 1}, {E31, -1}})},
      {"2,3", 2, coeffs({{E21, 3}, {E31, -3}, {E33, -2 * pi}})},
      {"4", 3, coeffs({{E21, 3}, {E31, -5}, {E33, -3 * pi}})},
      {"5,6", 4, coeffs({{E21, 3}, {E31, -9}, {E33, -5 * pi}, {E22, 2 * pi}})},
      {"7", 5, coeffs({{E21, 2}, {E31, -10}, {E33, -6 * pi}, {E22, 3 * pi}})},
      {"8,9", 6, coeffs({{E31, -12}, {E33, -6 * pi}, {E22, 5 * pi}})},
      {"10", 7, coeffs({{E31, -12}, {E33, -6 * pi}, {E22, 6 * pi}})},
      {"11,12", 8, coeffs({{E31, -12}, {E33, -6 * pi}, {E22, 6 * pi}})},
      {"13,14", 9, coeffs({{E31, -12}, {E33, -6 * pi}, {E22, 8 * pi}})},
      {"41,42", 28, coeffs({{E21, 3}, {E31, -45}, {E33, -pi}, {E22, 4 * pi}})},
      {"43", 29, coeffs({{E21, 2}, {E31, -46}, {E22, 3 * pi}})},
      {"44,45", 30, coeffs({{E31, -48}, {E22, pi}})},
      {"46", 31, coeffs({{E31, -48}})},
      {"47,48", 32, coeffs({{E31, -48}})},
  };
  for (const Entry& e : table) EXPECT_MAT_NEAR(r.sawtooth_east[e.step - 1], e.value, kExact) << "row " << e.rows;
  EXPECT_NEAR(r.sawtooth_sequences, 48.0, kExact);
  EXPECT_MAT_NEAR(r.sawtooth_east_mean, coeffs({{E31, -1}}), kExact);
}

TEST(Modulation, Fan48PhysicalReadingHasTheSameFinalValueAndMean) {
  // NOTES.md: stopping T_S after every 90° changes the intermediate entries, not the end.
  const auto r = analyze_modulation(io::load_scheme("fan48"));
  ASSERT_EQ(r.sawtooth_east.size(), 48u);
  EXPECT_MAT_NEAR(r.sawtooth_east.back(), coeffs({{E31, -48}}), kExact);
  EXPECT_MAT_NEAR(r.sawtooth_east_mean, coeffs({{E31, -1}}), kExact);
  // δv_N = −g·∫φ_E: the first dwell sees φ_E = π/2·E11.
  EXPECT_MAT_NEAR(r.sawtooth_north.front(), coeffs({{E11, -pi / 2}}), kExact);
}

TEST(Modulation, TsOptionRescalesTheSawtooth) {
  // With T_S = 5 s every 10 s dwell counts twice, so each entry doubles and the count too.
  const auto r10 = analyze_modulation(io::load_scheme("yuan16"));
  ModulationOptions o;
  o.ts = 5.0;
  const auto r5 = analyze_modulation(io::load_scheme("yuan16"), o);
  EXPECT_NEAR(r5.sawtooth_sequences, 32.0, kExact);
  EXPECT_MAT_NEAR(r5.sawtooth_east.back(), 2.0 * r10.sawtooth_east.back(), kExact);
  EXPECT_MAT_NEAR(r5.sawtooth_east_mean, r10.sawtooth_east_mean, kExact);
}

// ---- closed forms against direct numerical integration of the exact kinematics -----------

// A scheme with trapezoidal and triangular profiles of several rates, on both gimbals.
rotation::Scheme mixed_scheme() {
  rotation::Scheme s = io::load_scheme("fan48");
  for (size_t k = 0; k < s.steps.size(); ++k) {
    s.steps[k].rate = (5.0 + 3.0 * static_cast<double>(k % 4)) * deg;
    s.steps[k].acceleration = (k % 3 == 0 ? 0.5 : 4.0) * deg;  // 0.5 deg/s²: triangular
    s.steps[k].dwell = 3.0 + static_cast<double>(k % 5);
  }
  return s;
}

// Random E of order 1 (the map is linear, so the scale does not matter) and bias.
Mat3 random_E(std::mt19937_64& rng) {
  Mat3 E;
  for (int i = 0; i < 9; ++i) E(i / 3, i % 3) = static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  return E;
}

// Composite Simpson of f(t) on [a, b] with n (even) intervals.
template <typename F>
auto simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  using Value = decltype(f(a));
  Value sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return Value(h / 3.0 * sum);
}

// Phase boundaries of step r in time: Simpson is 4th order only where θ is smooth.
std::vector<double> phase_times(const rotation::ResolvedStep& r) {
  return {r.t_start, r.t_start + r.profile.t_accel, r.t_start + r.profile.t_accel + r.profile.t_cruise, r.t_dwell};
}

TEST(Modulation, ClosedFormsMatchNumericalIntegrationForRandomE) {
  const TurntableMotion m(mixed_scheme());
  const auto seq = analyze_sequences(m);
  std::mt19937_64 rng(20211);
  const Mat3 E = random_E(rng);
  const Vec9 e = e_vector(E);
  constexpr int kIntervals = 400;
  for (size_t k = 0; k < seq.size(); ++k) {
    const auto& r = m.steps()[k];
    const auto pt = phase_times(r);
    Vec3 dphi = Vec3::Zero();
    Mat3 drift = Mat3::Zero();
    for (int ph = 0; ph < 3; ++ph) {
      if (pt[ph + 1] <= pt[ph]) continue;
      // Evaluate at interior points only: at() puts a boundary instant in the next phase.
      const double a = pt[ph], b = pt[ph + 1];
      const double eps = 1e-12 * (b - a);
      dphi += simpson([&](double t) -> Vec3 {
        const auto st = m.at(t);
        return st.C_b_p * E * st.w_bp_p;
      }, a + eps, b - eps, kIntervals);
      drift += simpson([&](double t) -> Mat3 { return m.at(t).C_b_p; }, a + eps, b - eps, kIntervals);
    }
    // A rotation cut in its cruise (or at its peak): the closed form at the partial angle.
    const double t_cut = 0.5 * (pt[1] + pt[2]);
    const Vec3 partial = simpson([&](double t) -> Vec3 {
      const auto st = m.at(t);
      return st.C_b_p * E * st.w_bp_p;
    }, pt[0] + 1e-12, pt[1] - 1e-12, kIntervals) + (pt[2] > pt[1] ? simpson([&](double t) -> Vec3 {
      const auto st = m.at(t);
      return st.C_b_p * E * st.w_bp_p;
    }, pt[1] + 1e-12, t_cut, kIntervals) : Vec3::Zero().eval());
    const double scale = std::abs(seq[k].angle);
    EXPECT_MAT_NEAR(delta_phi_between(m, r.t_start, t_cut) * e, partial, kQuadrature * scale) << "sequence " << k + 1;
    EXPECT_MAT_NEAR(seq[k].delta_phi * e, dphi, kQuadrature * scale) << "sequence " << k + 1;
    EXPECT_MAT_NEAR(seq[k].drift_rotation, drift, kQuadrature * (r.t_dwell - r.t_start)) << "sequence " << k + 1;
    EXPECT_MAT_NEAR(seq[k].drift_dwell, (r.t_end - r.t_dwell) * m.at(0.5 * (r.t_dwell + r.t_end)).C_b_p, kExact * r.t_end)
        << "sequence " << k + 1;
  }
}

TEST(Modulation, FiniteRateSawtoothMatchesDoubleIntegral) {
  // δv_E(t_end,k)/(g·T_S) = ∫_0^t φ_N dt / T_S with φ integrated from the kinematics.
  const TurntableMotion m(mixed_scheme());
  const auto seq = analyze_sequences(m);
  std::mt19937_64 rng(7);
  const Mat3 E = random_E(rng);
  const Vec9 e = e_vector(E);
  const double ts = 3.0;
  std::vector<Vec9> east, north, east0, north0;
  sawtooth(seq, ts, true, &east, &north);
  sawtooth(seq, ts, false, &east0, &north0);
  // φ at the start of each step, and ∫φ dt over each rotation by nested Simpson.
  Vec3 phi = Vec3::Zero();
  double ve = 0.0, vn = 0.0, ve0 = 0.0;
  for (size_t k = 0; k < 12; ++k) {
    const auto& r = m.steps()[k];
    const auto pt = phase_times(r);
    // φ(t) − φ(t_start) from the Δφ closed form at the partial angle (tested above).
    auto dphi = [&](double t) -> Vec3 { return delta_phi_between(m, r.t_start, t) * e; };
    Vec3 integral = Vec3::Zero();
    for (int ph = 0; ph < 3; ++ph)
      if (pt[ph + 1] > pt[ph]) integral += simpson(dphi, pt[ph], pt[ph + 1], 200);
    integral += phi * (r.t_dwell - r.t_start);
    phi += seq[k].delta_phi * e;
    const double dwell = r.t_end - r.t_dwell;
    ve += (integral(1) + phi(1) * dwell) / ts;
    vn += -(integral(0) + phi(0) * dwell) / ts;
    ve0 += phi(1) * dwell / ts;
    EXPECT_NEAR(east[k].dot(e), ve, kQuadrature * (1 + std::abs(ve))) << "sequence " << k + 1;
    EXPECT_NEAR(north[k].dot(e), vn, kQuadrature * (1 + std::abs(vn))) << "sequence " << k + 1;
    EXPECT_NEAR(east0[k].dot(e), ve0, kExact * (1 + std::abs(ve0))) << "sequence " << k + 1;
  }
}

TEST(Modulation, PartialHalfPeriodCutsARotationExactly) {
  // A scheme whose T/2 falls inside a rotation: the two halves still add to the period.
  rotation::Scheme s = io::load_scheme("yuan16");
  s.steps[0].dwell = 37.0;
  const TurntableMotion m(s);
  const auto r = analyze_modulation(s);
  EXPECT_MAT_NEAR(r.delta_phi_half_period + r.delta_phi_second_half_period, r.delta_phi_period, kExact);
  // T/2 lies within a rotation, so the first half is not a sum of whole steps.
  bool inside = false;
  for (const auto& st : m.steps()) inside = inside || (st.t_start < m.period() / 2 && m.period() / 2 < st.t_dwell);
  EXPECT_TRUE(inside);
}

// φ(t) from misalignment_series against Simpson on φ̇ = C(Eω + ε) from TurntableMotion::at,
// between output samples, split at every phase boundary of every step (the integrand has
// kinks there). φ is of order 1e-4 rad; 1e-12 is 1e-8 relative.
void expect_series_matches_numeric(const TurntableMotion& m, const MisalignmentOptions& o, int periods) {
  const auto series = misalignment_series(m, o);
  ASSERT_EQ(series.size(), static_cast<size_t>(std::floor(o.duration / o.interval)) + 1);
  std::vector<double> cuts;
  for (int p = 0; p < periods; ++p)
    for (const auto& r : m.steps())
      for (double t : phase_times(r)) cuts.push_back(t + p * m.period());
  auto rate = [&](double t) -> Vec3 {
    const auto st = m.at(t);
    return st.C_b_p * (o.E * st.w_bp_p + o.bias_p);
  };
  Vec3 phi = Vec3::Zero();
  double t_prev = 0.0;
  size_t c = 0;
  for (size_t k = 1; k < series.size(); ++k) {
    const double t = series[k].t;
    while (c < cuts.size() && cuts[c] <= t_prev) ++c;
    double a = t_prev;
    for (; c < cuts.size() && cuts[c] < t; ++c) {
      if (cuts[c] > a) phi += simpson(rate, a + 1e-12, cuts[c] - 1e-12, 20);
      a = cuts[c];
    }
    phi += simpson(rate, a + 1e-12, t - 1e-12, 20);
    t_prev = t;
    if (k % 97 == 0 || k + 1 == series.size()) {
      EXPECT_MAT_NEAR(series[k].phi_n, phi, 1e-12) << "t = " << t;
    }
  }
}

TEST(Modulation, MisalignmentSeriesMatchesNumericalIntegration) {
  const TurntableMotion m(mixed_scheme());
  std::mt19937_64 rng(99);
  MisalignmentOptions o;
  o.E = random_E(rng) * 1e-5;
  o.bias_p = Vec3(0.3, -0.2, 0.5) * 1e-6;
  o.duration = 1.3 * m.period();  // more than one period
  o.interval = 0.5;
  expect_series_matches_numeric(m, o, 2);
  // Over whole periods, φ is the period's Δφ map times e plus the drift integral times ε.
  const auto rep = analyze_modulation(m.scheme());
  const Vec3 per_period = rep.delta_phi_period * e_vector(o.E) + rep.drift_integral * o.bias_p;
  MisalignmentOptions o2 = o;
  o2.duration = 2.0 * m.period();
  o2.interval = m.period() / 100.0;
  const auto two = misalignment_series(m, o2);
  ASSERT_EQ(two.size(), 201u);
  EXPECT_MAT_NEAR(two[100].phi_n, per_period, 1e-14);
  EXPECT_MAT_NEAR(two[200].phi_n, Vec3(2.0 * per_period), 1e-14);
}

TEST(Modulation, MisalignmentSeriesOfASchemeThatDoesNotClose) {
  // +90° on the inner gimbal then +90° on the outer: each period starts at a new attitude,
  // and the outer step's axis in p changes from period to period.
  rotation::Scheme s = io::load_scheme("fan48");
  s.steps.resize(2);
  s.steps[1].axis = {rotation::AxisKind::kOuter, 0, +1};
  const TurntableMotion m(s);
  ASSERT_NE(m.net_inner(), 0.0);
  ASSERT_NE(m.net_outer(), 0.0);
  // The kinematics this relies on, in a later period during the outer step: ω_bp^p from the
  // central difference of C_b_p, [ω×] ≈ Cᵀ·(C(t+h) − C(t−h))/2h.
  for (double t : {3 * m.period() + m.steps()[1].t_start + 4.3, 2 * m.period() + 2.2}) {
    const double h = 1e-5;
    const auto st = m.at(t);
    const Mat3 W = st.C_b_p.transpose() * (m.at(t + h).C_b_p - m.at(t - h).C_b_p) / (2 * h);
    EXPECT_MAT_NEAR(Vec3(W(2, 1), W(0, 2), W(1, 0)), st.w_bp_p, 1e-8) << "t = " << t;
  }
  std::mt19937_64 rng(5);
  MisalignmentOptions o;
  o.E = random_E(rng) * 1e-5;
  o.bias_p = Vec3(-0.4, 0.1, 0.2) * 1e-6;
  o.duration = 5.5 * m.period();
  o.interval = 0.7;
  expect_series_matches_numeric(m, o, 6);
  const auto r = analyze_modulation(s);
  EXPECT_FALSE(r.closes);
  EXPECT_FALSE(r.principles[0].holds);
}

TEST(Modulation, NoRotationSchemeDriftsLinearly) {
  const TurntableMotion m(io::load_scheme("none"));
  MisalignmentOptions o;
  o.bias_p = Vec3(1e-6, 2e-6, 3e-6);
  o.E.setConstant(1e-5);
  o.duration = 10.0;
  o.interval = 1.0;
  const auto s = misalignment_series(m, o);
  ASSERT_EQ(s.size(), 11u);
  EXPECT_MAT_NEAR(s.back().phi_n, Vec3(10 * o.bias_p), 1e-18);
  const auto r = analyze_modulation(m.scheme());
  EXPECT_TRUE(r.sequences.empty());
  EXPECT_TRUE(r.sawtooth_east.empty());
}

}  // namespace
}  // namespace rinskit::analysis
