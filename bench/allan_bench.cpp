// Cost of the streaming Allan deviation (noise/allan.hpp) per sample of six channels, beside the
// cost of generating the samples alone (the baseline, in the same run). The 24-hour record at
// 1 kHz (86.4 million samples) runs once when RINSKIT_ALLAN_24H=1 is set:
//   RINSKIT_ALLAN_24H=1 build/bench/allan_bench --benchmark_filter=24h
// Counters: ns per sample (time / samples), the accumulator's buffers (memory_MB) and the
// process's peak resident set (max_rss_MB).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <array>
#include <cmath>
#include <cstdlib>

#include "rinskit/imu/noise.hpp"
#include "rinskit/noise/allan.hpp"

namespace {
using rinskit::noise::AllanAccumulator;
using rinskit::noise::AllanKind;
using rinskit::noise::AllanOptions;

// White rate noise on six channels, and a constant (Earth rate, gravity) so the mean removal is
// exercised.
struct Stream {
  rinskit::imu::Rng rng{2026};
  double dt;
  explicit Stream(double dt_) : dt(dt_) {}
  std::array<double, 6> next() {
    std::array<double, 6> x;
    const double s = std::sqrt(dt);
    for (int c = 0; c < 3; ++c) x[c] = 7e-5 * dt + 1e-6 * s * rng.normal();
    for (int c = 3; c < 6; ++c) x[c] = 9.8 * dt + 5e-5 * s * rng.normal();
    return x;
  }
};

double max_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

void BM_GenerateOnly(benchmark::State& state) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  for (auto _ : state) {
    Stream s(1e-3);
    double sink = 0.0;
    for (std::int64_t k = 0; k < n; ++k) sink += s.next()[0];
    benchmark::DoNotOptimize(sink);
  }
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_GenerateOnly)->Arg(4'000'000)->Unit(benchmark::kMillisecond);

void run_allan(benchmark::State& state, AllanKind kind) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  std::size_t mem = 0;
  double err_first = 0.0, err_1s = 0.0;
  for (auto _ : state) {
    AllanOptions o;
    o.kind = kind;
    AllanAccumulator acc(1e-3, o);
    Stream s(1e-3);
    for (std::int64_t k = 0; k < n; ++k) acc.add(s.next());
    const auto r = acc.result();
    mem = r.memory_bytes;
    benchmark::DoNotOptimize(r.dev[0].data());
    // Precision check on gyro x's white noise (1e-6 rad/√s): the overlapping σ(τ) is N/√τ; the
    // relative errors at τ₀ and 1 s are statistical, about 1/√(2ν), unless digits are lost.
    if (kind == AllanKind::kOverlapping) {
      err_first = r.dev[0].front() / (1e-6 / std::sqrt(r.tau.front())) - 1.0;
      for (std::size_t i = 0; i < r.tau.size(); ++i)
        if (std::abs(r.tau[i] - 1.0) < 1e-9) err_1s = r.dev[0][i] / 1e-6 - 1.0;
    }
  }
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["memory_MB"] = static_cast<double>(mem) / 1e6;
  state.counters["max_rss_MB"] = max_rss_mb();
  state.counters["rel_err_tau0"] = err_first;
  state.counters["rel_err_1s"] = err_1s;
}
void BM_AllanOverlapping(benchmark::State& state) { run_allan(state, AllanKind::kOverlapping); }
void BM_AllanModified(benchmark::State& state) { run_allan(state, AllanKind::kModified); }
void BM_AllanHadamard(benchmark::State& state) { run_allan(state, AllanKind::kHadamard); }
BENCHMARK(BM_AllanOverlapping)->Arg(4'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllanHadamard)->Arg(4'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AllanModified)->Arg(4'000'000)->Unit(benchmark::kMillisecond);

// 24 h at 1 kHz, once, on request.
const bool kLongRegistered = [] {
  const char* e = std::getenv("RINSKIT_ALLAN_24H");
  if (e != nullptr && std::string(e) == "1")
    benchmark::RegisterBenchmark("BM_AllanOverlapping_24h_1kHz", BM_AllanOverlapping)
        ->Arg(86'400'000)
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  return true;
}();

}  // namespace
