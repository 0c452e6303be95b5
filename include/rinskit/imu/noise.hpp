#pragma once
/// @file
/// Seeded random numbers that reproduce bit for bit on any machine: std::mt19937_64 (whose
/// output the C++ standard fixes) with rinskit's own transforms, never the standard library's
/// distributions (std::normal_distribution differs between libraries).
#include <array>
#include <bit>
#include <cstdint>
#include <type_traits>

namespace rinskit::imu {

/// splitmix64 (Steele, Lea, Flood 2014): derives independent 64-bit seeds from one seed.
std::uint64_t splitmix64(std::uint64_t x);

/// MT19937-64's state of kMtWords words: seeding and the twist (the next kMtWords words), one
/// code for Mt19937_64 and for the lanes of NormalBank.
inline constexpr int kMtWords = 312;
void mt19937_64_seed(std::uint64_t* mt, std::uint64_t seed);
void mt19937_64_twist(std::uint64_t* mt);
/// The output of a state word.
inline std::uint64_t mt19937_64_temper(std::uint64_t x) {
  x ^= (x >> 29) & 0x5555555555555555ull;
  x ^= (x << 17) & 0x71D67FFFEDA60000ull;
  x ^= (x << 37) & 0xFFF7EEE000000000ull;
  return x ^ (x >> 43);
}

/// MT19937-64 (Matsumoto & Nishimura 2000): the very sequence of std::mt19937_64 (tests check
/// it bit for bit), with a branch-free twist. libstdc++'s twist branches on a random bit per
/// word; on this project's machines that costs 7.6 ns per draw instead of 2.3 ns.
class Mt19937_64 {
 public:
  explicit Mt19937_64(std::uint64_t seed) { mt19937_64_seed(mt_.data(), seed); }
  std::uint64_t operator()() {
    if (i_ >= kMtWords) {
      mt19937_64_twist(mt_.data());
      i_ = 0;
    }
    return mt19937_64_temper(mt_[i_++]);
  }

 private:
  std::array<std::uint64_t, kMtWords> mt_;
  int i_ = kMtWords;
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
    const std::uint64_t bits = engine_();
    double x;
    if (first_test(bits, *table_, &x)) return x;
    return after_first_test(bits);
  }
  Mt19937_64& engine() { return engine_; }

  /// Ziggurat layer boundaries x[0..256] and densities f(x) = exp(−x²/2) at them.
  struct Table {
    std::array<double, 257> x{};
    std::array<double, 257> f{};
  };
  static const Table& table();

  /// The first test of an attempt on draw `bits` (98.8 % pass it): true and the signed normal
  /// in *x if it passes.
  static bool first_test(std::uint64_t bits, const Table& t, double* x) {
    const unsigned layer = static_cast<unsigned>(bits & 0xFFu);
    const std::uint64_t sign = (bits & 0x100u) << 55;  // bit 63, set without a branch
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
    const double a = u * t.x[layer];
    *x = std::bit_cast<double>(std::bit_cast<std::uint64_t>(a) ^ sign);
    return a < t.x[layer + 1];
  }
  /// The normal of an attempt on draw `bits` that failed the first test: the wedge or tail
  /// test on the next draws of `next` (a 64-bit draw per call), and new attempts until one is
  /// accepted, as Rng::normal() does on its own engine (NormalBank's lanes call it with theirs).
  template <class Next>
  static double after_first_test(std::uint64_t bits, Next&& next, const Table& t);

 private:
  double after_first_test(std::uint64_t bits);
  Mt19937_64 engine_;
  const Table* table_;
};

namespace detail {
// Tail (layer 0) or wedge test of an attempt at |x| in `layer`, on uniforms of next(); returns
// the accepted |x|, or −1 to retry.
double ziggurat_slow_path(unsigned layer, double x, double (*uniform)(void*), void* source, const Rng::Table& t);
}  // namespace detail

template <class Next>
double Rng::after_first_test(std::uint64_t bits, Next&& next, const Table& t) {
  auto uniform = [](void* source) {
    return static_cast<double>((*static_cast<std::remove_reference_t<Next>*>(source))() >> 11) * 0x1.0p-53;
  };
  for (;;) {
    const unsigned layer = static_cast<unsigned>(bits & 0xFFu);
    const std::uint64_t sign = (bits & 0x100u) << 55;
    const double x = static_cast<double>(bits >> 11) * 0x1.0p-53 * t.x[layer];
    if (const double r = detail::ziggurat_slow_path(layer, x, uniform, &next, t); r >= 0.0)
      return std::bit_cast<double>(std::bit_cast<std::uint64_t>(r) ^ sign);
    bits = next();
    double y;
    if (first_test(bits, t, &y)) return y;
  }
}

}  // namespace rinskit::imu
