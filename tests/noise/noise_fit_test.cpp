#include "rinskit/noise/noise_fit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "rinskit/imu/noise.hpp"
#include "synthetic.hpp"

namespace rinskit::noise {
namespace {

using test::Injected;
using test::Synthetic;

std::array<NoiseFit, kChannels> fit_record(const Injected& g, const Injected& a, double dt, std::int64_t n,
                                           std::uint64_t seed) {
  AllanAccumulator acc(dt, AllanOptions{});
  Synthetic s(test::all_channels(g, a), dt, seed);
  for (std::int64_t k = 0; k < n; ++k) acc.add(s.next());
  AllanResult r = acc.result();
  return fit_noise(r);
}

void expect_term(const NoiseFit& f, int term, double want, double rel, const char* what) {
  const FittedTerm& t = f.terms[term];
  ASSERT_TRUE(t.identified) << what << ": " << t.reason;
  EXPECT_NEAR(t.value, want, rel * want) << what;
  EXPECT_GT(t.sigma, 0.0) << what;
  EXPECT_LE(t.tau_low, t.tau_high) << what;
}

// White rate noise alone: 2·10⁵ samples at 100 Hz (2000 s). Gyro 0.002 deg/√h, accel 5 ug/√Hz.
TEST(AllanNoiseFit, WhiteRateNoiseGivesArw) {
  const double Ng = 0.002 * (3.141592653589793 / 180.0) / 60.0, Na = 5e-6 * 9.80665;
  const auto fit = fit_record({Ng}, {Na}, 0.01, 200000, 21);
  for (int ch = 0; ch < kChannels; ++ch) {
    expect_term(fit[ch], kRandomWalk, ch < 3 ? Ng : Na, 0.05, channel_name(ch));
    // The τ range it was read from reaches across the record.
    EXPECT_LE(fit[ch].terms[kRandomWalk].tau_low, 0.011);
    EXPECT_GE(fit[ch].terms[kRandomWalk].tau_high, 100.0);
    // The model explains the deviation.
    EXPECT_LT(fit[ch].rms_residual, 3.0) << channel_name(ch);
    // No random walk shows in 2000 s of white noise: nothing dominates the ARW.
    EXPECT_FALSE(fit[ch].terms[kRateRamp].identified);
  }
}

// A rate random walk alone: K = 1e-5 (unit/s)/√s, 2·10⁵ samples at 100 Hz.
TEST(AllanNoiseFit, RateRandomWalkGivesRrw) {
  const double K = 1e-5;
  const auto fit = fit_record({0.0, K}, {0.0, 3.0 * K}, 0.01, 200000, 22);
  for (int ch = 0; ch < kChannels; ++ch) expect_term(fit[ch], kRateRandomWalk, ch < 3 ? K : 3.0 * K, 0.10, channel_name(ch));
}

// A read-out quantizer alone (error uniform over one quantum q, independent per sample):
// Q = q/√12. 10⁵ samples at 100 Hz.
TEST(AllanNoiseFit, QuantizerGivesQuantization) {
  const double q = 1e-6;
  const auto fit = fit_record({0.0, 0.0, q}, {0.0, 0.0, 4.0 * q}, 0.01, 100000, 23);
  for (int ch = 0; ch < kChannels; ++ch)
    expect_term(fit[ch], kQuantization, (ch < 3 ? q : 4.0 * q) / std::sqrt(12.0), 0.05, channel_name(ch));
}

// All three: quantization dominates below 1 s, ARW from 1 s to 20 s, RRW above. 10⁶ samples at
// 10 Hz (28 h): long enough that RRW dominates by 90% at τ = 60 s, where ν ≈ 1600.
TEST(AllanNoiseFit, SumOfTermsSeparates) {
  const double N = 1e-4;
  const double q = 2.0 * N * std::sqrt(1.0);      // √3Q/τ = N/√τ at τ = 1 s
  const double K = std::sqrt(3.0) * N / 20.0;     // N/√τ = K√(τ/3) at τ = 20 s
  const Injected g{N, K, q};
  const Injected a{2.0 * N, 2.0 * K, 2.0 * q};
  const auto fit = fit_record(g, a, 0.1, 1000000, 24);
  for (int ch = 0; ch < kChannels; ++ch) {
    const double s = ch < 3 ? 1.0 : 2.0;
    expect_term(fit[ch], kQuantization, s * q / std::sqrt(12.0), 0.05, channel_name(ch));
    expect_term(fit[ch], kRandomWalk, s * N, 0.05, channel_name(ch));
    expect_term(fit[ch], kRateRandomWalk, s * K, 0.10, channel_name(ch));
    EXPECT_LT(fit[ch].rms_residual, 3.0) << channel_name(ch);
    // The ranges are in the injected order.
    EXPECT_LT(fit[ch].terms[kQuantization].tau_high, fit[ch].terms[kRandomWalk].tau_high);
    EXPECT_LT(fit[ch].terms[kRandomWalk].tau_high, fit[ch].terms[kRateRandomWalk].tau_high);
  }
}

// A rate ramp R on white noise: σ = Rτ/√2 dominates the long τ. 10⁵ samples at 10 Hz.
TEST(AllanNoiseFit, RateRampGivesRamp) {
  const double N = 1e-4, R = 1e-6;
  Injected g{N};
  g.ramp = R;
  const auto fit = fit_record(g, g, 0.1, 100000, 28);
  for (int ch = 0; ch < kChannels; ++ch) {
    expect_term(fit[ch], kRateRamp, R, 0.05, channel_name(ch));
    expect_term(fit[ch], kRandomWalk, N, 0.05, channel_name(ch));
  }
}

// Flicker rate noise, approximated by nine Gauss–Markov biases of equal σ with correlation times
// spaced by half a decade (1 s to 10⁴ s), plus white noise: the deviation is flat over about
// 3 s to 3·10³ s at the level the GM processes' exact Allan variance gives, A; the fitted bias
// instability is A/0.664 within 10%. 10⁶ samples at 10 Hz (28 h).
double gm_avar(double sigma, double T, double tau) {
  // First-order Gauss–Markov rate of variance σ² and correlation time T (continuous time):
  // σ²_A(τ) = (2σ²T²/τ²)·(τ/T − 3/2 + 2e^{−τ/T} − e^{−2τ/T}/2).
  const double x = tau / T;
  return 2.0 * sigma * sigma / (x * x) * (x - 1.5 + 2.0 * std::exp(-x) - 0.5 * std::exp(-2.0 * x));
}

TEST(AllanNoiseFit, FlickerGivesBiasInstability) {
  const double dt = 0.1, sigma = 1e-5, N = 1e-5;
  std::vector<double> T;
  for (int j = 0; j <= 8; ++j) T.push_back(std::pow(10.0, 0.5 * j));
  imu::Rng rng(29);
  std::vector<std::array<double, kChannels>> b(T.size(), std::array<double, kChannels>{});
  AllanAccumulator acc(dt, AllanOptions{});
  for (int k = 0; k < 1000000; ++k) {
    std::array<double, kChannels> x{};
    for (int c = 0; c < kChannels; ++c) {
      double rate = N / std::sqrt(dt) * rng.normal();
      for (std::size_t i = 0; i < T.size(); ++i) {
        const double a = std::exp(-dt / T[i]);
        b[i][c] = a * b[i][c] + sigma * std::sqrt(1.0 - a * a) * rng.normal();
        rate += b[i][c];
      }
      x[c] = rate * dt;
    }
    acc.add(x);
  }
  AllanResult r = acc.result();
  const auto fit = fit_noise(r);
  // The level of the flat part: the GM sum's deviation averaged (in log) over 10 s to 10³ s.
  double log_sum = 0.0;
  int n = 0;
  for (double tau = 10.0; tau <= 1000.0; tau *= std::pow(10.0, 0.1), ++n) {
    double v = 0.0;
    for (double t : T) v += gm_avar(sigma, t, tau);
    log_sum += 0.5 * std::log(v);
  }
  const double A = std::exp(log_sum / n);
  for (int ch = 0; ch < kChannels; ++ch) {
    expect_term(fit[ch], kBiasInstability, A / 0.664, 0.10, channel_name(ch));
    EXPECT_LE(fit[ch].terms[kBiasInstability].tau_low, 10.0) << channel_name(ch);
    EXPECT_GE(fit[ch].terms[kBiasInstability].tau_high, 1000.0) << channel_name(ch);
  }
}

// The fit's algebra on an exact model curve with all five terms (and the bias instability, which
// has no synthetic record here): each coefficient comes back, each range where its slope rules.
TEST(AllanNoiseFit, ExactModelCurveIsRecovered) {
  NoiseFit truth;
  // Q², N², B², K², R²: Q rules below 0.3 s, N to 230 s, B to 1.3e6 s, K to 6.7e8 s, then R.
  truth.coefficient = {1e-11, 1e-10, 1e-12, 1e-18, 1e-27};
  std::vector<double> tau, dev, edf;
  for (double t = 0.01; t < 1e11; t *= std::pow(10.0, 0.1)) {
    tau.push_back(t);
    dev.push_back(truth.model(t));
    edf.push_back(100.0);
  }
  const NoiseFit f = fit_noise(tau, dev, edf);
  for (int k = 0; k < kNoiseTerms; ++k) {
    ASSERT_TRUE(f.terms[k].identified) << term_key(k, true) << ": " << f.terms[k].reason;
    EXPECT_NEAR(f.terms[k].value, std::sqrt(truth.coefficient[k]), 1e-6 * std::sqrt(truth.coefficient[k]))
        << term_key(k, true);
    if (k > 0) {
      EXPECT_LT(f.terms[k - 1].tau_high, f.terms[k].tau_low) << term_key(k, true);
    }
  }
  EXPECT_LT(f.rms_residual, 1e-6);
}

// A short record of white noise cannot show a rate random walk: null with the reason.
TEST(AllanNoiseFit, UnreachableTermSaysWhy) {
  const auto fit = fit_record({1e-4}, {1e-4}, 0.01, 5000, 25);
  const FittedTerm& t = fit[0].terms[kRateRandomWalk];
  EXPECT_FALSE(t.identified);
  EXPECT_THAT(t.reason, ::testing::HasSubstr("not identifiable"));
  EXPECT_THAT(t.reason, ::testing::HasSubstr("a longer record is needed"));
}

TEST(AllanNoiseFit, ConstantChannelIsNotFitted) {
  AllanAccumulator acc(0.01, AllanOptions{});
  Synthetic s(test::all_channels({1e-4}, {1e-4}), 0.01, 26);
  for (int k = 0; k < 5000; ++k) {
    auto x = s.next();
    x[2] = 3e-7;  // gyro z constant
    acc.add(x);
  }
  AllanResult r = acc.result();
  const auto fit = fit_noise(r);
  EXPECT_THAT(fit[2].status, ::testing::HasSubstr("constant"));
  for (const FittedTerm& t : fit[2].terms) EXPECT_FALSE(t.identified);
  EXPECT_TRUE(fit[0].terms[kRandomWalk].identified);
}

TEST(AllanNoiseFit, OtherKindsAreNotFitted) {
  AllanOptions o;
  o.kind = AllanKind::kHadamard;
  AllanAccumulator acc(0.01, o);
  Synthetic s(test::all_channels({1e-4}, {1e-4}), 0.01, 27);
  for (int k = 0; k < 5000; ++k) acc.add(s.next());
  AllanResult r = acc.result();
  const auto fit = fit_noise(r);
  EXPECT_THAT(fit[0].status, ::testing::HasSubstr("overlapping"));
}

// The model's slopes and reading points (IEEE 952 Table: σ(1) = N, σ(3) = K, σ(√3) = Q, σ(√2) = R).
TEST(AllanNoiseFit, ModelReadingPoints) {
  NoiseFit f;
  f.coefficient = {0, 4.0, 0, 0, 0};
  EXPECT_NEAR(f.model(1.0), 2.0, 1e-15);
  f.coefficient = {0, 0, 0, 9.0, 0};
  EXPECT_NEAR(f.model(3.0), 3.0, 1e-15);
  f.coefficient = {4.0, 0, 0, 0, 0};
  EXPECT_NEAR(f.model(std::sqrt(3.0)), 2.0, 1e-15);
  f.coefficient = {0, 0, 0, 0, 4.0};
  EXPECT_NEAR(f.model(std::sqrt(2.0)), 2.0, 1e-15);
  f.coefficient = {0, 0, 1.0, 0, 0};
  EXPECT_NEAR(f.model(123.0), 0.664, 1e-3);
}

}  // namespace
}  // namespace rinskit::noise
