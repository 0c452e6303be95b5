#include "rinskit/noise/allan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "synthetic.hpp"

namespace rinskit::noise {
namespace {

using test::Injected;
using test::Synthetic;

// ---- An independent implementation: the definitions on rates, as direct sums over every
// cluster (SP1065 eqs. 8, 14 and 18 on frequency data), in long double. `stride` keeps one
// cluster start in `stride` (the decimated estimator's definition).
std::vector<long double> cluster_means(const std::vector<double>& y, std::int64_t m) {
  std::vector<long double> out;
  for (std::size_t k = 0; k + static_cast<std::size_t>(m) <= y.size(); ++k) {
    long double s = 0;
    for (std::int64_t i = 0; i < m; ++i) s += y[k + static_cast<std::size_t>(i)];
    out.push_back(s / m);
  }
  return out;
}

double reference(const std::vector<double>& y, std::int64_t m, AllanKind kind, std::int64_t stride = 1) {
  const std::vector<long double> a = cluster_means(y, m);
  long double sum = 0;
  std::int64_t n = 0;
  if (kind == AllanKind::kOverlapping) {
    for (std::int64_t k = 0; k + m < static_cast<std::int64_t>(a.size()); k += stride) {
      const long double d = a[k + m] - a[k];
      sum += d * d / 2;
      ++n;
    }
  } else if (kind == AllanKind::kHadamard) {
    for (std::int64_t k = 0; k + 2 * m < static_cast<std::int64_t>(a.size()); k += stride) {
      const long double d = a[k + 2 * m] - 2 * a[k + m] + a[k];
      sum += d * d / 6;
      ++n;
    }
  } else {
    // Mod σ² = Σ_j [Σ_{i=j}^{j+m−1} (ȳ_{i+m} − ȳ_i)]² / (2m²(M − 3m + 2)). With a stride s the
    // inner sum keeps every s-th difference (m/s of them) and j steps by s.
    const std::int64_t mp = m / stride;
    for (std::int64_t j = 0; j + (mp - 1) * stride + m < static_cast<std::int64_t>(a.size()); j += stride) {
      long double s = 0;
      for (std::int64_t t = 0; t < mp; ++t) s += a[j + t * stride + m] - a[j + t * stride];
      sum += s * s / (2.0L * mp * mp);
      ++n;
    }
  }
  return std::sqrt(static_cast<double>(sum / n));
}

// A short record: white noise, a random walk and a large constant on each channel.
std::vector<std::array<double, kChannels>> short_record(std::int64_t n, double dt, std::uint64_t seed) {
  const Injected g{1e-4, 1e-6, 0.0, 7e-5};
  const Injected a{3e-4, 2e-6, 0.0, 9.8};
  Synthetic s(test::all_channels(g, a), dt, seed);
  std::vector<std::array<double, kChannels>> out;
  for (std::int64_t k = 0; k < n; ++k) out.push_back(s.next());
  return out;
}

void expect_matches_reference(AllanKind kind, const AllanOptions& base, std::int64_t n) {
  const double dt = 0.01;
  const auto rec = short_record(n, dt, 42);
  AllanOptions o = base;
  o.kind = kind;
  AllanAccumulator acc(dt, o);
  for (const auto& x : rec) acc.add(x);
  const AllanResult r = acc.result();
  ASSERT_GE(r.tau.size(), 5u);
  for (int ch = 0; ch < kChannels; ++ch) {
    std::vector<double> y;
    for (const auto& x : rec) y.push_back(x[ch] / dt);
    for (std::size_t i = 0; i < r.tau.size(); ++i) {
      const double want = reference(y, r.m[i], kind, r.stride[i]);
      EXPECT_NEAR(r.dev[ch][i], want, 1e-12 * want)
          << kind_name(kind) << " " << channel_name(ch) << " m = " << r.m[i] << " stride " << r.stride[i];
      EXPECT_DOUBLE_EQ(r.tau[i], static_cast<double>(r.m[i]) * dt);
    }
  }
}

TEST(AllanDeviation, OverlappingMatchesDirectSumOverAllClusters) {
  expect_matches_reference(AllanKind::kOverlapping, AllanOptions{}, 3000);
}
TEST(AllanDeviation, ModifiedMatchesDirectSum) { expect_matches_reference(AllanKind::kModified, AllanOptions{}, 2000); }
TEST(AllanDeviation, HadamardMatchesDirectSum) { expect_matches_reference(AllanKind::kHadamard, AllanOptions{}, 3000); }

// Short records take the exact path (stride 1) for every τ.
TEST(AllanDeviation, ShortRecordUsesEveryCluster) {
  const auto rec = short_record(3000, 0.01, 1);
  AllanAccumulator acc(0.01, AllanOptions{});
  for (const auto& x : rec) acc.add(x);
  const AllanResult r = acc.result();
  for (std::size_t i = 0; i < r.tau.size(); ++i) {
    EXPECT_EQ(r.stride[i], 1);
    EXPECT_EQ(r.terms[i], 3000 - 2 * r.m[i] + 1);
  }
  EXPECT_LE(r.m.back(), 300);  // a tenth of the record
  EXPECT_EQ(r.m.front(), 1);
}

// Above exact_max_m the estimator keeps one cluster start in s; against the definition with
// that stride. Small caps make a short record cross several stride levels.
TEST(AllanDeviation, DecimatedPathMatchesStridedDirectSum) {
  AllanOptions o;
  o.exact_max_m = 8;
  o.decimated_points = 4;
  for (AllanKind k : {AllanKind::kOverlapping, AllanKind::kHadamard, AllanKind::kModified})
    expect_matches_reference(k, o, 4000);
  AllanAccumulator acc(0.01, o);
  for (const auto& x : short_record(4000, 0.01, 3)) acc.add(x);
  const AllanResult r = acc.result();
  int strides = 0;
  for (std::size_t i = 0; i < r.m.size(); ++i) {
    EXPECT_EQ(r.m[i] % r.stride[i], 0);
    if (r.stride[i] > 1) {
      EXPECT_LE(r.m[i] / r.stride[i], 4);
    }
    if (i > 0 && r.stride[i] != r.stride[i - 1]) ++strides;
  }
  EXPECT_GE(strides, 3);
}

// Two records pooled: at each τ, the mean of all their squared differences together (against the
// direct sums of each), over the records long enough for that τ.
TEST(AllanDeviation, PooledRecordsSumTheirDifferences) {
  const double dt = 0.01;
  auto recA = short_record(3000, dt, 101);
  auto recB = short_record(1500, dt, 102);
  for (auto& x : recB) x[4] += 5e-3;  // another orientation: another mean on accel y
  std::vector<AllanResult> parts;
  for (const auto* rec : {&recA, &recB}) {
    AllanAccumulator acc(dt, AllanOptions{});
    for (const auto& x : *rec) acc.add(x);
    parts.push_back(acc.result());
  }
  const AllanResult r = pool_results(parts);
  EXPECT_EQ(r.samples, 4500);
  EXPECT_EQ(r.m, parts[0].m);  // the longer record reaches every τ
  for (int ch = 0; ch < kChannels; ++ch) {
    std::vector<double> ya, yb;
    for (const auto& x : recA) ya.push_back(x[ch] / dt);
    for (const auto& x : recB) yb.push_back(x[ch] / dt);
    for (std::size_t i = 0; i < r.tau.size(); ++i) {
      const std::int64_t m = r.m[i];
      const double na = static_cast<double>(3000 - 2 * m + 1), va = std::pow(reference(ya, m, AllanKind::kOverlapping), 2);
      double sum = va * na, n = na;
      if (m <= 150) {
        const double nb = static_cast<double>(1500 - 2 * m + 1);
        sum += std::pow(reference(yb, m, AllanKind::kOverlapping), 2) * nb;
        n += nb;
      }
      const double want = std::sqrt(sum / n);
      EXPECT_NEAR(r.dev[ch][i], want, 1e-12 * want) << channel_name(ch) << " m = " << m;
      EXPECT_EQ(r.terms[i], static_cast<std::int64_t>(n));
      // ν adds over the records that reach τ.
      EXPECT_GE(r.edf[ch][i], parts[0].edf[ch][i]);
    }
  }
  EXPECT_THROW((void)pool_results({}), std::invalid_argument);
}

// Memory does not grow with the record (beyond one ring per octave of its length).
TEST(AllanDeviation, MemoryIndependentOfLength) {
  AllanOptions o;
  o.exact_max_m = 256;
  o.decimated_points = 64;
  auto run = [&](std::int64_t n) {
    AllanAccumulator acc(0.01, o);
    Synthetic s(test::all_channels({1e-4}, {1e-4}), 0.01, 5);
    for (std::int64_t k = 0; k < n; ++k) acc.add(s.next());
    return acc.result().memory_bytes;
  };
  const std::size_t a = run(100000), b = run(1000000);
  EXPECT_LT(static_cast<double>(b), 1.3 * static_cast<double>(a)) << a << " " << b;
  EXPECT_LT(b, std::size_t{1} << 20);
}

// White rate noise of density N: σ(τ) = N/√τ (IEEE 952). A known answer on a long record.
TEST(AllanDeviation, WhiteNoiseFollowsArwLaw) {
  const double N = 2e-4, dt = 0.01;
  AllanAccumulator acc(dt, AllanOptions{});
  Synthetic s(test::all_channels({N}, {N}), dt, 11);
  for (int k = 0; k < 200000; ++k) acc.add(s.next());
  const AllanResult r = acc.result();
  for (std::size_t i = 0; i < r.tau.size(); ++i) {
    const double want = N / std::sqrt(r.tau[i]);
    for (int ch = 0; ch < kChannels; ++ch) {
      // Within 4 of the interval's half-widths (1σ each side).
      const double half = r.high[ch][i] - r.dev[ch][i];
      EXPECT_NEAR(r.dev[ch][i], want, 4.0 * half + 1e-3 * want) << "tau " << r.tau[i];
      EXPECT_LT(r.low[ch][i], r.dev[ch][i]);
      EXPECT_GT(r.high[ch][i], r.dev[ch][i]);
    }
  }
}

// The 68.3% interval covers the true deviation in about 68% of independent records.
TEST(AllanDeviation, ConfidenceIntervalCoverage) {
  const double N = 1e-3, dt = 0.1;
  int covered = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    AllanAccumulator acc(dt, AllanOptions{});
    Synthetic s(test::all_channels({N}, {N}), dt, 1000 + seed);
    for (int k = 0; k < 2000; ++k) acc.add(s.next());
    AllanResult r = acc.result();
    // The noise is known: white FM. (Otherwise result() takes the conservative ν.)
    for (int ch = 0; ch < kChannels; ++ch) set_noise_types(r, ch, std::vector<int>(r.tau.size(), 0));
    for (std::size_t i = 0; i < r.tau.size(); i += 4)
      for (int ch = 0; ch < kChannels; ++ch) {
        const double want = N / std::sqrt(r.tau[i]);
        covered += (r.low[ch][i] <= want && want <= r.high[ch][i]) ? 1 : 0;
        ++total;
      }
  }
  const double share = static_cast<double>(covered) / total;
  EXPECT_NEAR(share, 0.683, 0.06) << covered << " of " << total;
}

// Without a noise type the interval is the conservative one: at least as wide as white FM's.
TEST(AllanDeviation, UnknownNoiseTypeGivesTheWiderInterval) {
  AllanAccumulator acc(0.1, AllanOptions{});
  Synthetic s(test::all_channels({1e-3}, {1e-3}), 0.1, 77);
  for (int k = 0; k < 5000; ++k) acc.add(s.next());
  AllanResult r = acc.result();
  const AllanResult conservative = r;
  set_noise_types(r, 0, std::vector<int>(r.tau.size(), 0));
  for (std::size_t i = 0; i < r.tau.size(); ++i) {
    EXPECT_LE(conservative.edf[0][i], r.edf[0][i] * (1 + 1e-12));
    EXPECT_GE(conservative.high[0][i], r.high[0][i] * (1 - 1e-12));
  }
  EXPECT_THROW(set_noise_types(r, 0, {0}), std::invalid_argument);
}

TEST(AllanDeviation, ChiSquareQuantilesMatchTables) {
  // Abramowitz & Stegun Table 26.8 / NIST e-handbook 1.3.6.7.4.
  EXPECT_NEAR(chi2_quantile(0.975, 10), 20.4832, 1e-4);
  EXPECT_NEAR(chi2_quantile(0.025, 10), 3.24697, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.95, 1), 3.84146, 1e-5);
  EXPECT_NEAR(chi2_quantile(0.05, 1), 0.00393214, 1e-8);
  EXPECT_NEAR(chi2_quantile(0.99, 100), 135.807, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.5, 2), 2.0 * std::log(2.0), 1e-10);  // exact: 2 ln 2
  EXPECT_NEAR(chi2_quantile(0.9, 1e5), 100573.0, 2.0);
}

TEST(AllanDeviation, EdfWhiteFmMatchesClosedForm) {
  // SP1065 Table 5, white FM, N = 1025 phase points, m = 1: [3·1024/2 − 2·1023/1025]·4/9.
  EXPECT_NEAR(oadev_edf(1025, 1, 0), (1536.0 - 2.0 * 1023.0 / 1025.0) * 4.0 / 9.0, 1e-9);
  // Random-walk FM at a large m has few degrees of freedom; white PM has many.
  EXPECT_LT(oadev_edf(10001, 1000, -2), 15.0);
  EXPECT_GT(oadev_edf(10001, 1000, 2), 4000.0);
}

TEST(AllanDeviation, GridIsLogSpacedWholeClusters) {
  const auto g = cluster_lengths(10, 100);
  EXPECT_THAT(g, ::testing::ElementsAre(1, 2, 3, 4, 5, 6, 8, 10, 13, 16, 20, 25, 32, 40, 50, 63, 79, 100));
}

// ---- Bad input.
TEST(AllanDeviation, TooShortRecordIsAnError) {
  AllanAccumulator acc(0.01, AllanOptions{});
  for (const auto& x : short_record(30, 0.01, 2)) acc.add(x);
  try {
    (void)acc.result();
    FAIL();
  } catch (const AllanError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("too short: 30 samples"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("50 samples"));
  }
}

TEST(AllanDeviation, ConstantRecordHasZeroDeviation) {
  AllanAccumulator acc(0.01, AllanOptions{});
  for (int k = 0; k < 5000; ++k) acc.add({1e-7, 1e-7, 1e-7, 0.098, 0.0, 0.0});
  const AllanResult r = acc.result();
  for (int ch = 0; ch < kChannels; ++ch) {
    EXPECT_TRUE(r.constant[ch]);
    for (double d : r.dev[ch]) EXPECT_EQ(d, 0.0);
    for (double d : r.high[ch]) EXPECT_EQ(d, 0.0);
  }
}

TEST(AllanDeviation, NanIsAnErrorNamingTheSample) {
  AllanAccumulator acc(0.01, AllanOptions{});
  for (int k = 0; k < 10; ++k) acc.add({0, 0, 0, 0, 0, 0});
  try {
    acc.add({0, 0, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0});
    FAIL();
  } catch (const AllanError& e) {
    EXPECT_EQ(e.sample(), 11);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("sample 11: the accel_y increment is not a finite number"));
  }
}

TEST(AllanDeviation, OptionsValidated) {
  AllanOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.points_per_decade = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("points per decade"));
  EXPECT_THROW(AllanAccumulator(0.01, o), std::invalid_argument);
  EXPECT_THROW(AllanAccumulator(0.0, AllanOptions{}), std::invalid_argument);
  AllanKind k;
  EXPECT_TRUE(parse_kind("hadamard", &k));
  EXPECT_EQ(k, AllanKind::kHadamard);
  EXPECT_FALSE(parse_kind("total", &k));
}

}  // namespace
}  // namespace rinskit::noise
