#pragma once
// Synthetic IMU increments with known noise, for the Allan-deviation tests. Every draw is seeded
// (imu::Rng). Gyro and accelerometer channels get the same kind of noise, with their own levels.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "rinskit/imu/noise.hpp"
#include "rinskit/noise/allan.hpp"

namespace rinskit::noise::test {

/// The noise put on every channel, SI: N [unit/√s] white rate noise, K [unit/s/√s] random walk
/// of the rate, q [angle or velocity] a read-out quantum, mean [unit] a constant rate.
struct Injected {
  double arw = 0.0;
  double rrw = 0.0;
  double quantum = 0.0;
  double mean = 0.0;
  double ramp = 0.0;  ///< R [unit/s]: the rate grows as R·t
};

/// A stream of increments: Δ_k = (mean + b_k)·dt + N·√dt·z_k + e_k − e_{k−1}, with b a random
/// walk of step K·√dt and e_k the read-out's quantization error, uniform over one quantum and
/// independent from sample to sample (IEEE Std 952's quantization model: the error a dithered
/// pulse counter leaves). Its Allan deviation is √3·Q/τ with Q = q/√12.
class Synthetic {
 public:
  Synthetic(std::array<Injected, kChannels> inj, double dt, std::uint64_t seed) : inj_(inj), dt_(dt), rng_(seed) {}
  std::array<double, kChannels> next() {
    std::array<double, kChannels> out{};
    for (int c = 0; c < kChannels; ++c) {
      const Injected& j = inj_[c];
      // The ramp's exact increment over ((k−1)dt, k·dt]: R·dt²·(k − 1/2).
      double d = j.mean * dt_ + j.ramp * dt_ * dt_ * (static_cast<double>(k_) + 0.5);
      if (j.arw > 0.0) d += j.arw * std::sqrt(dt_) * rng_.normal();
      if (j.rrw > 0.0) {
        d += bias_[c] * dt_;
        bias_[c] += j.rrw * std::sqrt(dt_) * rng_.normal();
      }
      if (j.quantum > 0.0) {
        const double e = (rng_.uniform() - 0.5) * j.quantum;
        d += e - err_[c];
        err_[c] = e;
      }
      out[c] = d;
    }
    ++k_;
    return out;
  }

 private:
  std::array<Injected, kChannels> inj_;
  double dt_;
  imu::Rng rng_;
  std::array<double, kChannels> bias_{}, err_{};
  std::int64_t k_ = 0;
};

inline std::array<Injected, kChannels> all_channels(const Injected& g, const Injected& a) {
  return {g, g, g, a, a, a};
}

}  // namespace rinskit::noise::test
