#pragma once
/// @file
/// Allan-type deviations of the six IMU channels (three gyro rates, three specific forces),
/// computed in one pass with memory independent of the record's length.
///
/// Definitions (NIST SP1065, Riley 2008), on the cumulated increments θ_n = Σ_{k≤n} Δθ_k
/// (θ_0 = 0, N + 1 points for N samples), τ = m·τ₀:
///  - overlapping Allan variance (SP1065 eq. 11):
///      σ²(τ) = Σ_{k=0}^{N−2m} (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2τ²(N − 2m + 1));
///  - modified Allan variance (SP1065 eq. 14): the same second differences averaged over m
///    consecutive k before squaring, divided by 2m²τ²(N − 3m + 2);
///  - overlapping Hadamard variance (SP1065 eq. 18): third differences
///      (θ_{k+3m} − 3θ_{k+2m} + 3θ_{k+m} − θ_k)² / (6τ²(N − 3m + 1)).
/// Rates: gyro rate = Δθ/τ₀ [rad/s], specific force = Δv/τ₀ [m/s²]. Deviations are in those
/// SI units.
///
/// Streaming: the mean increment of the first 1024 samples is removed and θ cumulated in long
/// double. For m ≤ AllanOptions::exact_max_m every overlapping difference is summed (stride 1)
/// from a ring of the last cumulated values (2^17 entries by default, 2^18 for Hadamard). For
/// larger m the sums run on the cumulated values kept every s samples (s a power of two, m a
/// multiple of s, m/s ≤ decimated_points): the estimator is then the same variance of the phase
/// series decimated by s (τ₀' = s·τ₀, m' = m/s), one cluster start in s, and the confidence uses
/// that series' degrees of freedom. Memory: the exact ring plus one ring of 2^12 (2^13) entries
/// per octave of the record above exact_max_m, 48 bytes an entry; the modified deviation adds
/// m (or m/s) second differences per cluster time. About 8 MB for a day at 1 kHz.
///
/// Confidence: a two-sided χ² interval, σ²·ν/χ²_{1−p/2}(ν) ≤ σ² ≤ σ²·ν/χ²_{p/2}(ν) (SP1065
/// eq. 45), with the equivalent degrees of freedom ν of SP1065 Table 5 (the closed forms of
/// Howe, Allan & Barnes 1981 for the overlapping Allan variance). ν depends on the noise type:
/// result() takes the least ν of white, flicker and random-walk FM (conservative, the noise
/// being unknown); noise/noise_fit.hpp then sets, at each τ, the type of the term that dominates
/// the fitted model (quantization white PM, ARW white FM, bias instability flicker FM, RRW and
/// rate ramp random-walk FM) and fits again with those weights. (A local slope of the data was
/// tried first: at the last τ, where few clusters remain, its scatter called white noise white
/// PM and gave intervals 100 times too narrow.)
/// The modified and Hadamard deviations take the conservative ν of the non-overlapped estimate
/// (K − 2 for K = ⌊N/m⌋ non-overlapping clusters), since SP1065 gives no closed form for their
/// overlapped EDF (Greenhall & Riley 2004 compute it numerically).
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rinskit/imu/sample.hpp"

namespace rinskit::noise {

enum class AllanKind { kOverlapping, kModified, kHadamard };
/// "overlapping", "modified", "hadamard".
const char* kind_name(AllanKind k);
/// @return false if `name` is none of kind_name's.
bool parse_kind(const std::string& name, AllanKind* out);

/// Channels in order: gyro x, y, z [rad/s], accel x, y, z [m/s²].
inline constexpr int kChannels = 6;
/// "gyro_x", ..., "accel_z".
const char* channel_name(int c);

/// How to compute the deviations. Defaults are the command's.
struct AllanOptions {
  AllanKind kind = AllanKind::kOverlapping;
  /// Cluster times per decade: m = round(10^(k/points_per_decade)), duplicates dropped.
  int points_per_decade = 10;
  /// The largest τ as a fraction of the record's length (0.1: a tenth).
  double max_tau_fraction = 0.1;
  /// m up to this uses every overlapping cluster (exact). 2^16 − 1: the ring of 2m + 1
  /// cumulated values then fills 2^17 entries (6.3 MB for six channels).
  std::int64_t exact_max_m = (1 << 16) - 1;
  /// Above exact_max_m, m/s ≤ this (the decimated series' cluster length in points).
  std::int64_t decimated_points = 2047;
  /// Two-sided probability of the confidence interval (0.683 = ±1σ).
  double confidence = 0.683;
  /// Fewest τ values a record must give.
  int min_taus = 5;
  /// @return false and the reason in *why if an option is out of range.
  bool is_valid(std::string* why) const;
};

/// The deviations at each τ. Channel arrays are indexed [channel][τ index].
struct AllanResult {
  AllanKind kind = AllanKind::kOverlapping;
  double dt = 0.0;                 ///< τ₀ [s]
  std::int64_t samples = 0;        ///< N
  std::vector<std::int64_t> m;     ///< cluster lengths (τ = m·dt)
  std::vector<std::int64_t> stride;  ///< 1 for exact, s for decimated
  std::vector<double> tau;         ///< [s]
  std::vector<std::int64_t> terms; ///< number of differences summed at each τ
  std::array<std::vector<double>, kChannels> dev;   ///< SI (rad/s or m/s²)
  std::array<std::vector<double>, kChannels> low;   ///< confidence interval bounds, SI
  std::array<std::vector<double>, kChannels> high;
  std::array<std::vector<double>, kChannels> edf;   ///< equivalent degrees of freedom ν
  /// Power-law noise type each ν was computed for (2 white PM ... −2 random-walk FM), or
  /// kAlphaUnknown: the least ν of white, flicker and random-walk FM (conservative).
  std::array<std::vector<int>, kChannels> alpha;
  std::array<double, kChannels> mean{};             ///< mean rate / specific force, SI
  std::array<bool, kChannels> constant{};           ///< every deviation is exactly zero
  double confidence = 0.683;
  std::size_t memory_bytes = 0;  ///< the accumulator's buffers at the end
  /// Samples of each record pooled into this result (pool_results); empty: one record of
  /// `samples`. ν at a τ is the sum of the ν of the records long enough for it.
  std::vector<std::int64_t> segments;
  double max_tau_fraction = 0.1;  ///< the options' (which records reach a τ)
};

/// Thrown for a record the deviations cannot be computed from (too short, NaN). The pipeline
/// adds the file's name.
class AllanError : public std::runtime_error {
 public:
  AllanError(std::int64_t sample, const std::string& message)
      : std::runtime_error(message), sample_(sample) {}
  /// The sample at fault (1-based), 0 for the record as a whole.
  std::int64_t sample() const { return sample_; }

 private:
  std::int64_t sample_;
};

/// The noise type is not known: the conservative choice (see AllanResult::alpha).
inline constexpr int kAlphaUnknown = 100;

/// Recompute one channel's ν and interval for the given noise types, one per τ (the noise fit
/// does, from the term that dominates its model at each τ).
/// @throws std::invalid_argument if alpha has not one entry per τ.
void set_noise_types(AllanResult& r, int channel, const std::vector<int>& alpha);

/// The deviations of several records of one IMU pooled, as if their differences were summed
/// together: at each τ, σ² = Σ σ²_i·n_i / Σ n_i over the records that reach it (n_i their
/// numbers of differences). For the rest intervals of a turning record: each has its own mean
/// (the orientation changes), none of the turns enters. All must share kind, dt and options.
/// The interval uses the summed ν (independent records) with the conservative noise type.
/// @throws std::invalid_argument if the list is empty or the results disagree in kind or dt.
AllanResult pool_results(const std::vector<AllanResult>& parts);

/// Streaming accumulator: add() each sample's six increments, then result().
class AllanAccumulator {
 public:
  /// @throws std::invalid_argument if the options are invalid or dt ≤ 0.
  AllanAccumulator(double dt, const AllanOptions& options);
  ~AllanAccumulator();
  AllanAccumulator(const AllanAccumulator&) = delete;
  AllanAccumulator& operator=(const AllanAccumulator&) = delete;

  /// Increments of one sample: Δθ x, y, z [rad], Δv x, y, z [m/s].
  /// @throws AllanError on a non-finite value.
  void add(const std::array<double, kChannels>& increments);
  std::int64_t samples() const;
  /// The deviations of what was added.
  /// @throws AllanError if the record gives fewer than min_taus cluster times.
  AllanResult result() const;

 private:
  struct Impl;
  Impl* impl_;
};

/// The deviations of a whole stream of samples; dt from the caller (the log's header).
/// @throws AllanError as AllanAccumulator.
AllanResult allan_deviation(imu::SampleSource& source, double dt, const AllanOptions& options);

/// The τ grid's cluster lengths m ≤ m_max (before rounding to the decimation stride).
std::vector<std::int64_t> cluster_lengths(int points_per_decade, std::int64_t m_max);

/// Equivalent degrees of freedom of the overlapping Allan variance, SP1065 Table 5, for N phase
/// points, cluster length m and power-law exponent α (2 white PM, 1 flicker PM, 0 white FM,
/// −1 flicker FM, −2 random-walk FM).
double oadev_edf(double n_phase, double m, int alpha);

/// Quantile of the χ² distribution with ν degrees of freedom (ν > 0, 0 < p < 1), from the
/// regularized incomplete gamma function, to 1e-10 relative.
double chi2_quantile(double p, double nu);

}  // namespace rinskit::noise
