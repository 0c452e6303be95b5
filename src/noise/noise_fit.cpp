#include "rinskit/noise/noise_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <fmt/format.h>

namespace rinskit::noise {
namespace {

// σ²(τ) per unit coefficient of each term (the value squared).
double basis(int k, double tau) {
  switch (k) {
    case kQuantization: return 3.0 / (tau * tau);
    case kRandomWalk: return 1.0 / tau;
    case kBiasInstability: return 2.0 * std::numbers::ln2 / std::numbers::pi;
    case kRateRandomWalk: return tau / 3.0;
    default: return 0.5 * tau * tau;
  }
}

}  // namespace

const char* term_key(int term, bool gyro) {
  switch (term) {
    case kQuantization: return "quantization";
    case kRandomWalk: return gyro ? "arw" : "vrw";
    case kBiasInstability: return "bias_instability";
    case kRateRandomWalk: return "rrw";
    case kRateRamp: return "rate_ramp";
  }
  return "?";
}

double term_slope(int term) { return 0.5 * (term - 2); }

double NoiseFit::model(double tau) const {
  double s = 0.0;
  for (int k = 0; k < kNoiseTerms; ++k) s += coefficient[k] * basis(k, tau);
  return std::sqrt(s);
}

NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& dev, const std::vector<double>& edf,
                   const NoiseFitOptions& o) {
  NoiseFit fit;
  const int T = static_cast<int>(tau.size());
  // Rows scaled by their χ² standard deviation: residual r_i = (σ̂²_i − model_i)·√(ν_i/2)/σ̂²_i.
  Eigen::MatrixXd A(T, kNoiseTerms);
  Eigen::VectorXd b(T);
  int used = 0;
  for (int i = 0; i < T; ++i) {
    const double v = dev[i] * dev[i];
    if (!(v > 0.0)) continue;
    const double w = std::sqrt(0.5 * edf[i]) / v;
    for (int k = 0; k < kNoiseTerms; ++k) A(used, k) = basis(k, tau[i]) * w;
    b(used) = v * w;
    ++used;
  }
  A.conservativeResize(used, Eigen::NoChange);
  b.conservativeResize(used);
  auto all_reason = [&](const std::string& why) {
    for (FittedTerm& t : fit.terms) t.reason = why;
    fit.status = why;
    return fit;
  };
  if (used < 2) return all_reason("the deviation is zero: the record is constant on this channel");
  // Column scaling: the basis spans many decades.
  Eigen::VectorXd scale(kNoiseTerms);
  for (int k = 0; k < kNoiseTerms; ++k) scale(k) = std::max(A.col(k).norm(), 1e-300);
  const Eigen::MatrixXd As = A * scale.cwiseInverse().asDiagonal();

  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_c = Eigen::VectorXd::Zero(kNoiseTerms);
  for (int mask = 1; mask < (1 << kNoiseTerms); ++mask) {
    std::vector<int> cols;
    for (int k = 0; k < kNoiseTerms; ++k)
      if (mask & (1 << k)) cols.push_back(k);
    if (static_cast<int>(cols.size()) > used) continue;
    Eigen::MatrixXd S(used, static_cast<int>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j) S.col(static_cast<int>(j)) = As.col(cols[j]);
    const Eigen::VectorXd x = S.colPivHouseholderQr().solve(b);
    if (!x.allFinite() || (x.array() <= 0.0).any()) continue;
    const double ssr = (S * x - b).squaredNorm();
    if (ssr < best) {
      best = ssr;
      best_c.setZero();
      for (std::size_t j = 0; j < cols.size(); ++j) best_c(cols[j]) = x(static_cast<int>(j)) / scale(cols[j]);
    }
  }
  for (int k = 0; k < kNoiseTerms; ++k) fit.coefficient[k] = best_c(k);
  fit.rms_residual = std::sqrt(best / used);

  const double tau_min = tau.front(), tau_max = tau.back();
  for (int k = 0; k < kNoiseTerms; ++k) {
    FittedTerm& t = fit.terms[k];
    const double c = fit.coefficient[k];
    int points = 0;
    double lo = 0.0, hi = 0.0, best_info = 0.0;
    for (int i = 0; i < T; ++i) {
      const double m2 = fit.model(tau[i]) * fit.model(tau[i]);
      if (!(m2 > 0.0) || !(dev[i] > 0.0)) continue;
      const double f = c * basis(k, tau[i]) / m2;
      if (f < o.dominance) continue;
      if (points == 0) lo = tau[i];
      hi = tau[i];
      ++points;
      best_info = std::max(best_info, f * std::sqrt(0.5 * edf[i]));
    }
    const double slope = term_slope(k);
    if (c <= 0.0 || points < o.min_points) {
      std::string where = fmt::format("no {} τ in {:.4g} to {:.4g} s where the slope {:+g} makes {:.0f}% of the variance",
                                      o.min_points, tau_min, tau_max, slope, 100.0 * o.dominance);
      if (k >= kRateRandomWalk)
        where += fmt::format(": the record's length limits τ to {:.4g} s; a longer record is needed to see it", tau_max);
      else if (k == kQuantization)
        where += ": at the shortest τ another term dominates";
      t.reason = "not identifiable: " + where;
      continue;
    }
    t.identified = true;
    t.value = std::sqrt(c);
    t.sigma = t.value / (2.0 * best_info);
    t.tau_low = lo;
    t.tau_high = hi;
  }
  return fit;
}

std::array<NoiseFit, kChannels> fit_noise(AllanResult& r, const NoiseFitOptions& options) {
  std::array<NoiseFit, kChannels> out;
  for (int ch = 0; ch < kChannels; ++ch) {
    if (r.kind != AllanKind::kOverlapping) {
      const std::string why = "the noise terms are fitted on the overlapping deviation only (--kind overlapping)";
      for (FittedTerm& t : out[ch].terms) t.reason = why;
      out[ch].status = why;
      continue;
    }
    if (r.constant[ch]) {
      const std::string why = "the deviation is zero: the record is constant on this channel";
      for (FittedTerm& t : out[ch].terms) t.reason = why;
      out[ch].status = why;
      continue;
    }
    // First with the conservative ν, then with the ν of the term that dominates each τ.
    const NoiseFit first = fit_noise(r.tau, r.dev[ch], r.edf[ch], options);
    static constexpr int kAlpha[kNoiseTerms] = {2, 0, -1, -2, -2};
    std::vector<int> alpha(r.tau.size(), kAlphaUnknown);
    for (std::size_t i = 0; i < r.tau.size(); ++i) {
      double best = 0.0;
      for (int k = 0; k < kNoiseTerms; ++k) {
        const double v = first.coefficient[k] * basis(k, r.tau[i]);
        if (v > best) {
          best = v;
          alpha[i] = kAlpha[k];
        }
      }
    }
    set_noise_types(r, ch, alpha);
    out[ch] = fit_noise(r.tau, r.dev[ch], r.edf[ch], options);
  }
  return out;
}

}  // namespace rinskit::noise
