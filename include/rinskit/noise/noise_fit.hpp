#pragma once
/// @file
/// The IEEE Std 952 / 647 noise terms fitted to an overlapping Allan deviation.
///
/// Model (σ² of the rate, SI): σ²(τ) = 3Q²/τ² + N²/τ + (0.664·B)² + K²τ/3 + R²τ²/2, with
///   Q quantization [rad, m/s] (slope −1), N angle / velocity random walk [rad/√s, (m/s)/√s]
///   (−1/2), B bias instability [rad/s, m/s²] (flat, 0.664 = √(2 ln 2/π)), K rate random walk
///   [rad/s/√s, (m/s²)/√s] (+1/2), R rate ramp [rad/s², m/s³] (+1).
/// Fit: weighted non-negative least squares of the five coefficients on σ², each point weighted
/// by its χ² variance, var(σ̂²) = 2σ⁴/ν (ν its EDF); the non-negative solution is found by
/// trying every subset of terms (2⁵ − 1) and keeping the feasible one of least weighted residual.
/// A term is identified where it makes at least `dominance` of the fitted σ² at `min_points` τ
/// or more: that is the τ range reported. Its 1σ uncertainty is the best single point's,
/// value/(2f·√(ν/2)) at the τ of largest f·√ν (f the term's share of σ² there): the points of a
/// dense grid are strongly correlated, so they are not counted as independent.
#include <array>
#include <string>
#include <vector>

#include "rinskit/noise/allan.hpp"

namespace rinskit::noise {

enum NoiseTermId { kQuantization = 0, kRandomWalk = 1, kBiasInstability = 2, kRateRandomWalk = 3, kRateRamp = 4 };
inline constexpr int kNoiseTerms = 5;
/// "quantization", "arw"/"vrw" (gyro/accel), "bias_instability", "rrw", "rate_ramp".
const char* term_key(int term, bool gyro);
/// log-log slope of each term's deviation: −1, −1/2, 0, +1/2, +1.
double term_slope(int term);

/// One fitted term, SI (units in the file comment above).
struct FittedTerm {
  bool identified = false;
  double value = 0.0;
  double sigma = 0.0;     ///< 1σ
  double tau_low = 0.0;   ///< τ range where it dominates [s]
  double tau_high = 0.0;
  std::string reason;     ///< why it is not identified
};

struct NoiseFitOptions {
  double dominance = 0.5;  ///< share of σ² a term must have to be read there
  int min_points = 2;      ///< τ values it must dominate
};

/// The five terms of one channel.
struct NoiseFit {
  std::array<FittedTerm, kNoiseTerms> terms;
  /// The fitted coefficient of each term in σ² (value² even where the term is not identified).
  std::array<double, kNoiseTerms> coefficient{};
  /// Fitted model deviation at τ [SI].
  double model(double tau) const;
  std::string status;  ///< empty, or why nothing was fitted (constant channel, other estimator)
  /// RMS over τ of the weighted residual (σ̂² − model)/(σ̂²·√(2/ν)): about 1 or less when the five
  /// terms explain the deviation; far above (say 5) when something else does (vibration,
  /// motion, a periodic error), and the terms are then not the sensor's noise alone.
  double rms_residual = 0.0;
};

/// An RMS weighted residual above this: the five terms do not explain the deviation, and the
/// terms read are upper bounds of the sensor's noise (`rinskit allan` warns, the study says so).
inline constexpr double kPoorFitResidual = 5.0;

/// Fit one channel's deviation (tau [s], dev [SI], edf ν).
NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& dev, const std::vector<double>& edf,
                   const NoiseFitOptions& options = {});

/// Fit every channel of an overlapping result; other kinds come back with every term unidentified.
/// Fits twice: with r's conservative ν, then, after setting at each τ the noise type of the term
/// that dominates the first fit (set_noise_types: r's ν and intervals change), with those ν.
std::array<NoiseFit, kChannels> fit_noise(AllanResult& r, const NoiseFitOptions& options = {});

}  // namespace rinskit::noise
