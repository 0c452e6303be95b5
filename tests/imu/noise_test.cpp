#include "rinskit/imu/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace rinskit::imu {
namespace {

// Statistical bounds: 5 standard errors, so a correct generator fails with p < 1e-6.
constexpr double kSigmas = 5.0;

TEST(Rng, EngineIsTheStandardMt19937_64) {
  // C++ [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  Rng r(5489u);
  std::uint64_t v = 0;
  for (int i = 0; i < 10000; ++i) v = r.engine()();
  EXPECT_EQ(v, 9981545732273789042ull);
  // And bit for bit the standard engine's sequence for other seeds, across several twists.
  for (std::uint64_t seed : {0ull, 1ull, 42ull, 0xFFFFFFFFFFFFFFFFull}) {
    Mt19937_64 mine(seed);
    std::mt19937_64 std_engine(seed);
    for (int i = 0; i < 2000; ++i) ASSERT_EQ(mine(), std_engine()) << "seed " << seed << " draw " << i;
  }
}

TEST(Rng, ZigguratTableIsMonotoneAndCloses) {
  const Rng::Table& t = Rng::table();
  EXPECT_GT(t.x[0], t.x[1]);  // the base strip is wider than the tail start
  for (int i = 1; i < 256; ++i) EXPECT_GT(t.x[i], t.x[i + 1]) << i;
  // The top layer must end near the mode: a wrong r or v breaks the recursion earlier.
  EXPECT_GT(t.x[255], 0.0);
  EXPECT_LT(t.x[255], 0.3);
  EXPECT_EQ(t.x[256], 0.0);
}

TEST(Rng, NormalMomentsAndTails) {
  Rng r(42);
  const int n = 2'000'000;
  double s1 = 0, s2 = 0, s4 = 0;
  int beyond1 = 0, beyond_tail = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s1 += x;
    s2 += x * x;
    s4 += x * x * x * x;
    beyond1 += std::abs(x) > 1.0;
    beyond_tail += std::abs(x) > 3.6541528853610088;
  }
  const double mean = s1 / n, var = s2 / n - mean * mean, kurt = s4 / n;
  EXPECT_NEAR(mean, 0.0, kSigmas / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, kSigmas * std::sqrt(2.0 / n));
  EXPECT_NEAR(kurt, 3.0, kSigmas * std::sqrt(96.0 / n));  // Var(x⁴) = 105 − 9 = 96
  const double p1 = 0.31731050786291410;                   // P(|x| > 1)
  EXPECT_NEAR(beyond1 / double(n), p1, kSigmas * std::sqrt(p1 * (1 - p1) / n));
  const double pt = 2.580324876539013e-4;  // P(|x| > r) = erfc(r/√2)
  EXPECT_NEAR(beyond_tail / double(n), pt, kSigmas * std::sqrt(pt / n));
}

TEST(Rng, SameSeedSameDrawsOtherSeedOtherDraws) {
  Rng a(7), b(7), c(8);
  int same_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    same_c += x == c.normal();
  }
  EXPECT_EQ(same_c, 0);
}

TEST(Rng, UniformInUnitInterval) {
  Rng r(3);
  double s = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u;
  }
  EXPECT_NEAR(s / n, 0.5, kSigmas * std::sqrt(1.0 / 12.0 / n));
}

TEST(Splitmix, DistinctAndDeterministic) {
  EXPECT_EQ(splitmix64(1), splitmix64(1));
  EXPECT_NE(splitmix64(1), splitmix64(2));
  // Reference value of splitmix64 from state 0 (first output of Vigna's splitmix64.c).
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
}

}  // namespace
}  // namespace rinskit::imu
