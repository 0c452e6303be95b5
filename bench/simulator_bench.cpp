// Simulator throughput: ns per IMU sample at 100 Hz, on a static base at 34° N.
// Every benchmark reports ns_per_sample (process CPU time, so other processes on a shared
// machine disturb it less) and x_gl_everywhere, its speed-up over the reference path
// (Gauss–Legendre on the full state everywhere, 4 nodes per piece, fan48 with Table 6), which
// is measured in the same process. BM_CopySample is the floor: copying one ImuSample.
//   build/bench/simulator_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <cstring>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"

namespace {
using namespace rinskit;

constexpr int kBatch = 100'000;  // 1000 s at 100 Hz per iteration

imu::BaseMotion site() {
  imu::BaseMotion b;
  b.position.lat = 34.0 * units::deg;
  return b;
}

imu::ImuSimulator make(const char* scheme, const char* errors, bool noise, bool closed_form) {
  imu::SimulatorOptions o;
  o.noise = noise;
  o.integrator.closed_form = closed_form;
  return imu::ImuSimulator(imu::RinsScenario(site(), io::load_scheme(scheme)), io::load_error_model(errors), o);
}

double cpu_ns() { return static_cast<double>(std::clock()) * (1e9 / CLOCKS_PER_SEC); }

double run_ns(imu::ImuSimulator& sim, int n) {
  imu::ImuSample s;
  const double t0 = cpu_ns();
  for (int i = 0; i < n; ++i) {
    sim.next(&s);
    benchmark::DoNotOptimize(s);
  }
  return (cpu_ns() - t0) / n;
}

// The reference path, fan48 with Table 6 and noise: best of three runs of 2000 s.
double reference_ns() {
  static const double ns = [] {
    imu::ImuSimulator sim = make("fan48", "fan2021-table6", true, false);
    double best = 1e300;
    for (int r = 0; r < 3; ++r) best = std::min(best, run_ns(sim, 2 * kBatch));
    return best;
  }();
  return ns;
}

void simulate(benchmark::State& state, const char* scheme, const char* errors, bool noise, bool closed_form) {
  const double ref = reference_ns();
  imu::ImuSimulator sim = make(scheme, errors, noise, closed_form);
  imu::ImuSample s;
  int64_t n = 0;
  double ns_total = 0;
  for (auto _ : state) {
    const double t0 = cpu_ns();
    for (int i = 0; i < kBatch; ++i) {
      sim.next(&s);
      benchmark::DoNotOptimize(s);
    }
    ns_total += cpu_ns() - t0;
    n += kBatch;
  }
  state.SetItemsProcessed(n);
  const double ns = ns_total / static_cast<double>(n);
  state.counters["ns_per_sample"] = ns;
  state.counters["x_gl_everywhere"] = ref / ns;
}

void BM_CopySample(benchmark::State& state) {
  imu::ImuSample src, dst;
  src.dtheta = Vec3(1e-7, 2e-7, 3e-7);
  int64_t n = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBatch; ++i) {
      src.index = i;
      dst = src;
      benchmark::DoNotOptimize(dst);
    }
    n += kBatch;
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_CopySample)->Unit(benchmark::kMillisecond);

void BM_StaticNoRotation_Perfect(benchmark::State& s) { simulate(s, "none", "perfect", true, true); }
void BM_StaticNoRotation_Table6(benchmark::State& s) { simulate(s, "none", "fan2021-table6", true, true); }
void BM_Fan48_Perfect(benchmark::State& s) { simulate(s, "fan48", "perfect", true, true); }
void BM_Fan48_Table6_NoNoise(benchmark::State& s) { simulate(s, "fan48", "fan2021-table6", false, true); }
void BM_Fan48_Table6(benchmark::State& s) { simulate(s, "fan48", "fan2021-table6", true, true); }
void BM_Yuan16_Table6(benchmark::State& s) { simulate(s, "yuan16", "fan2021-table6", true, true); }
void BM_Fan48_Table6_GlEverywhere(benchmark::State& s) { simulate(s, "fan48", "fan2021-table6", true, false); }
BENCHMARK(BM_StaticNoRotation_Perfect)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StaticNoRotation_Table6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fan48_Perfect)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fan48_Table6_NoNoise)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fan48_Table6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Yuan16_Table6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fan48_Table6_GlEverywhere)->Unit(benchmark::kMillisecond);

}  // namespace
