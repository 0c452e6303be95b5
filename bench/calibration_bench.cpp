// The calibration filter's cost (docs/calibration.md, "Speed"):
//  - BM_FilterSample/<states>: one IMU sample's terms (add_sample) plus, every 100 samples
//    (1 s at 100 Hz), one time update and one zero-velocity measurement update, per sample;
//  - BM_TimeUpdate/<states>, BM_MeasurementUpdate/<states>: one of each alone;
//  - BM_Strapdown: the strapdown navigator per sample, the baseline of the same run (the
//    calibration pass runs both, and compensation);
//  - BM_Calibrate1h/<states>: a whole calibration of a 1 h, 100 Hz fan48 record simulated in
//    memory (static start 5 min, Table 7 errors and noise), all passes included.
//  - BM_CalibrationMonteCarlo/<seeds per covariance>/<runs>/<hours>: the calibration Monte Carlo
//    of a fan48 record (as BM_Calibrate1h, 30 states) on one thread; seeds per covariance 1 is
//    every seed its own calibration, the baseline of the same run. Counter x_alone: the time
//    against the last run of the same runs and hours with 1 (register it first).
// <states> is 30 (eq. 13) or 40 (nonlinearity, lever arms and time offset on). Counters:
// ns_per_sample and x_strapdown, the ratio to BM_Strapdown measured in the same process.
//   build/bench/calibration_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <map>
#include <utility>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/calib/monte_carlo.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace {
using namespace rinskit;

double strapdown_ns = 0.0;  // per sample, from BM_Strapdown (run first)

filter::StateLayout layout_of(int states) {
  filter::LayoutOptions o;
  o.nonlinearity = o.lever_arms = o.time_offset = states > 30;
  return filter::StateLayout(o);
}

calib::CalibrationFilter make_filter(const filter::StateLayout& L) {
  calib::CalibrationFilter kf(L, calib::FilterSite{0.6, 380.0, 9.795}, calib::FilterNoise{5.8e-7, 4.9e-5}, 1.0);
  filter::LayoutVec sd = filter::LayoutVec::Constant(L.size(), 1e-4);
  kf.reset(filter::LayoutVec::Zero(L.size()), filter::LayoutMat(sd.cwiseAbs2().asDiagonal()));
  return kf;
}

void BM_Strapdown(benchmark::State& st) {
  nav::NavState s0;
  s0.pos = earth::Geodetic{0.6, 1.9, 380.0};
  nav::Strapdown sd(s0, 0.01);
  const Vec3 th(1e-3, -2e-4, 3e-4), dv(1e-4, -2e-4, 0.098);
  const std::clock_t c0 = std::clock();
  for (auto _ : st) {
    sd.push(th, dv);
    benchmark::DoNotOptimize(sd.state());
  }
  strapdown_ns = 1e9 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / static_cast<double>(st.iterations());
  st.counters["ns_per_sample"] = strapdown_ns;
}
BENCHMARK(BM_Strapdown);

void BM_FilterSample(benchmark::State& st) {
  const filter::StateLayout L = layout_of(static_cast<int>(st.range(0)));
  calib::CalibrationFilter kf = make_filter(L);
  const Mat3 C = rotation_matrix(Vec3(1, 2, 3).normalized(), 0.4);
  const Vec3 th(1e-3, -2e-4, 3e-4), dv(1e-4, -2e-4, 0.098), al(0.1, 0, 0);
  Vec<6> z = Vec<6>::Zero(), r = Vec<6>::Constant(1e-8);
  const std::array<int, 6> idx{L.vel(), L.vel() + 1, L.vel() + 2, 0, 0, 0};
  int k = 0;
  const std::clock_t c0 = std::clock();
  for (auto _ : st) {
    kf.add_sample(C, th, dv, al, 0.01, (100 - k - 0.5) * 0.01);
    if (++k == 100) {
      k = 0;
      kf.predict();
      kf.update(z, idx, 3, r);
      kf.clear_navigation();
    }
  }
  const double ns = 1e9 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / static_cast<double>(st.iterations());
  st.counters["ns_per_sample"] = ns;
  if (strapdown_ns > 0) st.counters["x_strapdown"] = ns / strapdown_ns;
}
BENCHMARK(BM_FilterSample)->Arg(30)->Arg(40);

// Time updates alone grow the covariance without bound (no measurement holds it): a long run
// overflowed it to NaN. The filter starts again from its initial state every 1024 updates (17
// minutes of 1 s updates, far from overflow); the copy costs under 1% of the updates it covers.
void BM_TimeUpdate(benchmark::State& st) {
  const filter::StateLayout L = layout_of(static_cast<int>(st.range(0)));
  const calib::CalibrationFilter start = make_filter(L);
  calib::CalibrationFilter kf = start;
  int since = 0;
  for (auto _ : st) {
    if (++since == 1024) {
      kf = start;
      since = 0;
    }
    kf.predict();
    benchmark::DoNotOptimize(kf.P().data());
  }
  if (!kf.P().allFinite()) st.SkipWithError("the covariance is not finite");
}
BENCHMARK(BM_TimeUpdate)->Arg(30)->Arg(40);

void BM_MeasurementUpdate(benchmark::State& st) {
  const filter::StateLayout L = layout_of(static_cast<int>(st.range(0)));
  calib::CalibrationFilter kf = make_filter(L);
  Vec<6> z = Vec<6>::Zero(), r = Vec<6>::Constant(1e-8);
  const std::array<int, 6> idx{L.vel(), L.vel() + 1, L.vel() + 2, 0, 0, 0};
  for (auto _ : st) {
    kf.update(z, idx, 3, r);
    benchmark::DoNotOptimize(kf.P().data());
  }
}
BENCHMARK(BM_MeasurementUpdate)->Arg(30)->Arg(40);

void BM_Calibrate1h(benchmark::State& st) {
  calib::SimulatedRecordSpec spec;
  spec.scheme = io::load_scheme("fan48");
  spec.scheme.start_after = 300.0;
  spec.base.position = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
  spec.errors = io::load_error_model("fan2021-table7");
  spec.duration = 3600.0;
  calib::CalibrationOptions o;
  o.site = spec.base.position;
  o.states = layout_of(static_cast<int>(st.range(0))).options();
  if (st.range(1) == 0) o.record_memory = 0;  // the baseline: the record simulated again for every pass
  int passes = 0;
  for (auto _ : st) {
    const calib::CalibrationResult r =
        calib::calibrate(calib::simulated_record(spec), calib::simulated_record_info(spec), o);
    passes = static_cast<int>(r.passes.size());
  }
  st.counters["passes"] = passes;
}
// Second argument: 1 holds the record in memory for the passes (the default), 0 simulates it
// again for each (the baseline of the same run).
BENCHMARK(BM_Calibrate1h)
    ->Args({30, 0})
    ->Args({30, 1})
    ->Args({40, 0})
    ->Args({40, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

std::map<std::pair<int, int>, double> alone_seconds;  // (runs, hours) → seconds with groups of 1

void BM_CalibrationMonteCarlo(benchmark::State& st) {
  const int group = static_cast<int>(st.range(0)), runs = static_cast<int>(st.range(1)),
            hours = static_cast<int>(st.range(2));
  calib::SimulatedRecordSpec spec;
  spec.scheme = io::load_scheme("fan48");
  spec.scheme.start_after = 300.0;
  spec.base.position = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
  spec.errors = io::load_error_model("fan2021-table7");
  spec.duration = 3600.0 * hours;
  calib::CalibrationOptions o;
  o.site = spec.base.position;
  calib::MonteCarloOptions mc;
  mc.runs = runs;
  mc.threads = 1;
  mc.seeds_per_covariance = group;
  double seconds = 0.0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    const calib::MonteCarloResult r = calib::calibration_monte_carlo(spec, o, mc);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.mean_nees);
  }
  const auto key = std::make_pair(runs, hours);
  if (group == 1) alone_seconds[key] = seconds;
  if (const auto it = alone_seconds.find(key); it != alone_seconds.end())
    st.counters["x_alone"] = seconds / it->second;
  st.counters["ns_per_seed_sample"] = 1e9 * seconds / (runs * spec.duration / 0.01);
}
// The 8-hour pair is the target (50 seeds of 8 h); it takes several minutes:
//   build/bench/calibration_bench --benchmark_filter=MonteCarlo/.*/50/8
BENCHMARK(BM_CalibrationMonteCarlo)
    ->Args({1, 10, 2})
    ->Args({10, 10, 2})
    ->Args({1, 50, 8})
    ->Args({50, 50, 8})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
