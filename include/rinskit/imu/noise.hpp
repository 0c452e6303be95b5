#pragma once
/// @file
/// Seeded random numbers that reproduce bit for bit on any machine: std::mt19937_64 (whose
/// output the C++ standard fixes) with rinskit's own transforms, never the standard library's
/// distributions (std::normal_distribution differs between libraries).
#include <array>
#include <bit>
#include <cstdint>

namespace rinskit::imu {

/// splitmix64 (Steele, Lea, Flood 2014): derives independent 64-bit seeds from one seed.
std::uint64_t splitmix64(std::uint64_t x);

/// MT19937-64 (Matsumoto & Nishimura 2000): the very sequence of std::mt19937_64 (tests check
/// it bit for bit), with a branch-free twist. libstdc++'s twist branches on a random bit per
/// word; on this project's machines that costs 7.6 ns per draw instead of 2.3 ns.
class Mt19937_64 {
 public:
  explicit Mt19937_64(std::uint64_t seed);
  std::uint64_t operator()() {
    if (i_ >= kN) twist();
    std::uint64_t x = mt_[i_++];
    x ^= (x >> 29) & 0x5555555555555555ull;
    x ^= (x << 17) & 0x71D67FFFEDA60000ull;
    x ^= (x << 37) & 0xFFF7EEE000000000ull;
    return x ^ (x >> 43);
  }

 private:
  static constexpr int kN = 312;
  void twist();
  std::array<std::uint64_t, kN> mt_;
  int i_ = kN;
};

/// A uniform and standard-normal source on Mt19937_64. The normal transform is a 256-layer ziggurat
/// (Marsaglia & Tsang 2000, J. Stat. Softw. 5(8)) with Marsaglia's exact tail, driven by one
/// 64-bit draw per attempt (8 bits layer, 1 bit sign, 53 bits abscissa).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed), table_(&table()) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Standard normal N(0, 1).
  double normal() {
    for (;;) {
      const std::uint64_t bits = engine_();
      const unsigned layer = static_cast<unsigned>(bits & 0xFFu);
      const std::uint64_t sign = (bits & 0x100u) << 55;  // bit 63, set without a branch
      const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
      const double x = u * table_->x[layer];
      if (x < table_->x[layer + 1]) return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ sign);
      if (const double r = slow_path(layer, x); r >= 0.0)
        return std::bit_cast<double>(std::bit_cast<std::uint64_t>(r) ^ sign);
    }
  }
  Mt19937_64& engine() { return engine_; }

  /// Ziggurat layer boundaries x[0..256] and densities f(x) = exp(−x²/2) at them.
  struct Table {
    std::array<double, 257> x{};
    std::array<double, 257> f{};
  };
  static const Table& table();

 private:
  // Tail (layer 0) or wedge test; returns the accepted |x|, or −1 to retry.
  double slow_path(unsigned layer, double x);
  Mt19937_64 engine_;
  const Table* table_;
};

}  // namespace rinskit::imu
