#include "rinskit/imu/noise.hpp"

#include <cmath>

namespace rinskit::imu {
namespace {
// 256-layer ziggurat for f(x) = exp(−x²/2): the start of the tail r and the common area v of
// every layer (Marsaglia & Tsang 2000, section 2).
constexpr double kTailStart = 3.6541528853610088;
constexpr double kLayerArea = 4.92867323399e-3;

Rng::Table make_table() {
  Rng::Table t;
  auto f = [](double x) { return std::exp(-0.5 * x * x); };
  t.x[0] = kLayerArea / f(kTailStart);  // layer 0 is the base strip plus the tail
  t.x[1] = kTailStart;
  for (int i = 1; i < 256; ++i) {
    const double arg = f(t.x[i]) + kLayerArea / t.x[i];
    t.x[i + 1] = arg >= 1.0 ? 0.0 : std::sqrt(-2.0 * std::log(arg));
  }
  t.x[256] = 0.0;
  for (int i = 0; i <= 256; ++i) t.f[i] = f(t.x[i]);
  return t;
}
}  // namespace

void mt19937_64_seed(std::uint64_t* mt, std::uint64_t seed) {
  mt[0] = seed;
  for (int k = 1; k < kMtWords; ++k) mt[k] = 6364136223846793005ull * (mt[k - 1] ^ (mt[k - 1] >> 62)) + k;
}

void mt19937_64_twist(std::uint64_t* mt) {
  constexpr int kN = kMtWords, kM = 156;
  constexpr std::uint64_t kA = 0xB5026F5AA96619E9ull, kUpper = 0xFFFFFFFF80000000ull, kLower = 0x7FFFFFFFull;
  // (0 − bit) & A selects A without a branch on the random low bit.
  auto mix = [&](std::uint64_t hi, std::uint64_t lo, std::uint64_t far) {
    const std::uint64_t x = (hi & kUpper) | (lo & kLower);
    return far ^ (x >> 1) ^ ((0 - (x & 1u)) & kA);
  };
  int k = 0;
  for (; k < kN - kM; ++k) mt[k] = mix(mt[k], mt[k + 1], mt[k + kM]);
  for (; k < kN - 1; ++k) mt[k] = mix(mt[k], mt[k + 1], mt[k + kM - kN]);
  mt[kN - 1] = mix(mt[kN - 1], mt[0], mt[kM - 1]);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

const Rng::Table& Rng::table() {
  static const Table t = make_table();
  return t;
}

double Rng::after_first_test(std::uint64_t bits) { return after_first_test(bits, engine_, *table_); }

double detail::ziggurat_slow_path(unsigned layer, double x, double (*uniform)(void*), void* source,
                                  const Rng::Table& t) {
  if (layer == 0) {
    // Marsaglia's tail beyond r: x = −ln(U1)/r, accept if −2 ln(U2) > x².
    for (;;) {
      const double a = -std::log(1.0 - uniform(source)) / kTailStart;
      const double b = -std::log(1.0 - uniform(source));
      if (2.0 * b > a * a) return kTailStart + a;
    }
  }
  const double y = t.f[layer] + uniform(source) * (t.f[layer + 1] - t.f[layer]);
  if (y < std::exp(-0.5 * x * x)) return x;
  return -1.0;
}

}  // namespace rinskit::imu
