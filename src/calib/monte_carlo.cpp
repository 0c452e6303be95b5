#include "rinskit/calib/monte_carlo.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace rinskit::calib {
namespace {

// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - 0.02425) return -normal_quantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// The regularized lower incomplete gamma function P(a, x): its series below x = a + 1, the
// continued fraction of Q = 1 − P above (modified Lentz), both to double precision.
double gamma_p(double a, double x) {
  if (x <= 0) return 0.0;
  const double log_front = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-17 * std::abs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_front);
  }
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int n = 1; n < 1000; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    d = std::abs(d) < tiny ? tiny : d;
    c = b + an / c;
    c = std::abs(c) < tiny ? tiny : c;
    d = 1 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1) < 1e-16) break;
  }
  return 1.0 - std::exp(log_front) * h;
}

}  // namespace

double chi_squared_quantile(double k, double p) {
  // Wilson–Hilferty as the start (clamped positive: it fails for small k), then Newton on the
  // exact CDF P(k/2, x/2) with its density; bisection keeps every step inside the bracket.
  const double z = normal_quantile(p);
  const double c = 2.0 / (9.0 * k);
  double x = std::max(k * std::pow(std::max(1.0 - c + z * std::sqrt(c), 0.0), 3), 1e-8 * k);
  double lo = 0.0, hi = std::max(10.0 * k, 100.0);
  while (gamma_p(0.5 * k, 0.5 * hi) < p) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const double F = gamma_p(0.5 * k, 0.5 * x) - p;
    if (F < 0) lo = x; else hi = x;
    const double log_pdf = (0.5 * k - 1) * std::log(x) - 0.5 * x - 0.5 * k * std::log(2.0) - std::lgamma(0.5 * k);
    double next = x - F / std::exp(log_pdf);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - x) <= 1e-13 * x) return next;
    x = next;
  }
  return x;
}

RecordOpener simulated_record(const SimulatedRecordSpec& spec) {
  // One scenario shared by every stream (it is immutable); each opening simulates afresh.
  const auto scenario = spec.trajectory ? std::make_shared<const imu::RinsScenario>(spec.trajectory, spec.scheme)
                                        : std::make_shared<const imu::RinsScenario>(spec.base, spec.scheme);
  const auto errors = std::make_shared<const imu::ImuErrorModel>(spec.errors);
  const imu::SimulatorOptions so = spec.simulator;
  const std::int64_t n = std::llround(spec.duration / so.dt);
  imu::ImuSimulator check(*scenario, *errors, so);  // validate now, not in a worker
  return [scenario, errors, so, n] { return std::make_unique<imu::SimulatedRecord>(*scenario, *errors, so, n); };
}

RecordInfo simulated_record_info(const SimulatedRecordSpec& spec) {
  return RecordInfo{fmt::format("simulation of {} ({}, seed {})", spec.scheme.name, spec.errors.name,
                                spec.simulator.seed),
                    spec.simulator.dt, spec.simulator.t0};
}

namespace {
class SimulatedBank final : public SampleBank {
 public:
  SimulatedBank(const imu::RinsScenario& scenario, const imu::ImuErrorModel& errors, const imu::SimulatorOptions& so,
                const std::vector<std::uint64_t>& seeds, std::int64_t samples)
      : sim_(scenario, errors, so, seeds), samples_(samples) {}
  bool next(imu::ImuSample* out) override {
    if (sim_.count() >= samples_) return false;
    sim_.next(out);
    return true;
  }

 private:
  imu::SeedBankSimulator sim_;
  std::int64_t samples_;
};
}  // namespace

RecordBatch simulated_batch(const SimulatedRecordSpec& spec, const std::vector<std::uint64_t>& seeds) {
  RecordBatch b;
  for (const std::uint64_t seed : seeds) {
    SimulatedRecordSpec s = spec;
    s.simulator.seed = seed;
    b.info.push_back(simulated_record_info(s));
  }
  const auto scenario = spec.trajectory ? std::make_shared<const imu::RinsScenario>(spec.trajectory, spec.scheme)
                                        : std::make_shared<const imu::RinsScenario>(spec.base, spec.scheme);
  const auto errors = std::make_shared<const imu::ImuErrorModel>(spec.errors);
  const imu::SimulatorOptions so = spec.simulator;
  imu::SeedBankSimulator check(*scenario, *errors, so, seeds);  // validate now, not in a worker
  b.samples = std::llround(spec.duration / so.dt);
  b.open_all = [scenario, errors, so, seeds, n = b.samples] {
    return std::make_unique<SimulatedBank>(*scenario, *errors, so, seeds, n);
  };
  return b;
}

MonteCarloResult calibration_monte_carlo(const SimulatedRecordSpec& spec, const CalibrationOptions& options,
                                         const MonteCarloOptions& mc) {
  if (mc.runs < 2) throw CalibrationError("a Monte Carlo needs at least 2 runs");
  const auto t_start = std::chrono::steady_clock::now();
  MonteCarloResult res;
  res.layout = StateLayout(options.states);
  const StateLayout& L = res.layout;
  const int n0 = L.num_nav(), m = L.size() - n0;
  res.runs = mc.runs;
  res.dof = m;
  res.estimates.assign(static_cast<size_t>(mc.runs), LayoutVec());
  res.sigmas.assign(static_cast<size_t>(mc.runs), LayoutVec());
  res.nees.assign(static_cast<size_t>(mc.runs), 0.0);
  const LayoutVec truth = sensor_states(in_layout_form(spec.errors, options.states), L);
  CalibrationOptions o = options;
  o.curve_interval = 0.0;

  std::atomic<int> next{0}, done{0};
  std::mutex mu;
  std::exception_ptr failure, stopped;
  int failed_seed = -1;
  // options.progress, if set, is the caller's stop: called from every worker (concurrently, so
  // it must be thread-safe) with the run's own fraction, it may throw to stop the Monte Carlo,
  // and its exception (e.g. pipeline::Cancelled) propagates as is, not as a failed seed.
  if (options.progress)
    o.progress = [&](double fraction) {
      try {
        options.progress(fraction);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mu);
        if (!stopped) stopped = std::current_exception();
        next = mc.runs;  // stop handing out runs
        throw;
      }
    };
  if (mc.seeds_per_covariance < 1) throw CalibrationError("seeds per covariance: expected at least 1");
  const int group = o.propagation == Propagation::kFast ? std::min(mc.seeds_per_covariance, mc.runs) : 1;
  const int groups = (mc.runs + group - 1) / group;
  res.seeds_per_covariance = group;
  auto record_run = [&](int i, const CalibrationResult& r) {
    const Eigen::VectorXd e = (r.estimate - truth).tail(m);
    const Eigen::MatrixXd P = r.covariance.bottomRightCorner(m, m);
    res.estimates[static_cast<size_t>(i)] = r.estimate;
    res.sigmas[static_cast<size_t>(i)] = r.sigma;
    res.nees[static_cast<size_t>(i)] = e.dot(P.ldlt().solve(e));
  };
  auto worker = [&] {
    for (int g = next++; g < groups; g = next++) {
      const int i0 = g * group, count = std::min(group, mc.runs - i0);
      try {
        if (count == 1) {
          SimulatedRecordSpec s = spec;
          s.simulator.seed = mc.first_seed + static_cast<std::uint64_t>(i0);
          record_run(i0, calibrate(simulated_record(s), simulated_record_info(s), o));
        } else {
          std::vector<std::uint64_t> seeds;
          for (int i = i0; i < i0 + count; ++i) seeds.push_back(mc.first_seed + static_cast<std::uint64_t>(i));
          BatchSummary bs;
          const std::vector<CalibrationResult> r = calibrate_batch(simulated_batch(spec, seeds), o, &bs);
          for (int j = 0; j < count; ++j) record_run(i0 + j, r[static_cast<size_t>(j)]);
          const std::lock_guard<std::mutex> lock(mu);
          res.rest_disagreements += bs.rest_disagreements;
        }
      } catch (...) {
        // Keep the failure of the lowest seed: groups are handed out in order, so every lower
        // group has run too, and the message is the same on any number of threads.
        int seed = static_cast<int>(mc.first_seed) + i0;
        try {
          throw;
        } catch (const BatchRecordError& e) {
          seed += e.record();
        } catch (...) {
        }
        const std::lock_guard<std::mutex> lock(mu);
        if (!failure || seed < failed_seed) {
          failure = std::current_exception();
          failed_seed = seed;
        }
        next = groups;  // stop handing out groups
      }
      done += count;
      if (mc.progress) {
        const std::lock_guard<std::mutex> lock(mu);
        mc.progress(done.load(), mc.runs);
      }
    }
  };
  const int threads = std::max(1, std::min(groups, mc.threads > 0 ? mc.threads
                                                                   : static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (stopped) std::rethrow_exception(stopped);
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& e) {
      throw CalibrationError(fmt::format("Monte Carlo run with seed {}: {}", failed_seed, e.what()));
    }
  }
  // Statistics in run order: independent of the thread count.
  const double N = mc.runs;
  for (int j = 0; j < m; ++j) {
    const int i = n0 + j;
    StateStatistics st;
    st.name = L.name(i);
    st.truth = truth(i);
    double se = 0, se2 = 0, ss = 0;
    for (int r = 0; r < mc.runs; ++r) {
      const double e = res.estimates[static_cast<size_t>(r)](i) - truth(i);
      se += e;
      se2 += e * e;
      ss += res.sigmas[static_cast<size_t>(r)](i);
    }
    st.mean_error = se / N;
    st.rms_error = std::sqrt(se2 / N);
    st.std_error = std::sqrt(std::max(0.0, (se2 - se * se / N) / (N - 1)));
    st.mean_sigma = ss / N;
    res.states.push_back(st);
  }
  double sum = 0;
  for (double v : res.nees) sum += v;
  res.mean_nees = sum / N;
  res.nees_low = chi_squared_quantile(m * N, 0.025) / N;
  res.nees_high = chi_squared_quantile(m * N, 0.975) / N;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace rinskit::calib
