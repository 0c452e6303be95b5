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

Mt19937_64::Mt19937_64(std::uint64_t seed) {
  mt_[0] = seed;
  for (int k = 1; k < kN; ++k) mt_[k] = 6364136223846793005ull * (mt_[k - 1] ^ (mt_[k - 1] >> 62)) + k;
}

void Mt19937_64::twist() {
  constexpr int kM = 156;
  constexpr std::uint64_t kA = 0xB5026F5AA96619E9ull, kUpper = 0xFFFFFFFF80000000ull, kLower = 0x7FFFFFFFull;
  // (0 − bit) & A selects A without a branch on the random low bit.
  auto mix = [&](std::uint64_t hi, std::uint64_t lo, std::uint64_t far) {
    const std::uint64_t x = (hi & kUpper) | (lo & kLower);
    return far ^ (x >> 1) ^ ((0 - (x & 1u)) & kA);
  };
  int k = 0;
  for (; k < kN - kM; ++k) mt_[k] = mix(mt_[k], mt_[k + 1], mt_[k + kM]);
  for (; k < kN - 1; ++k) mt_[k] = mix(mt_[k], mt_[k + 1], mt_[k + kM - kN]);
  mt_[kN - 1] = mix(mt_[kN - 1], mt_[0], mt_[kM - 1]);
  i_ = 0;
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

double Rng::slow_path(unsigned layer, double x) {
  if (layer == 0) {
    // Marsaglia's tail beyond r: x = −ln(U1)/r, accept if −2 ln(U2) > x².
    for (;;) {
      const double a = -std::log(1.0 - uniform()) / kTailStart;
      const double b = -std::log(1.0 - uniform());
      if (2.0 * b > a * a) return kTailStart + a;
    }
  }
  const double y = table_->f[layer] + uniform() * (table_->f[layer + 1] - table_->f[layer]);
  if (y < std::exp(-0.5 * x * x)) return x;
  return -1.0;
}

}  // namespace rinskit::imu
