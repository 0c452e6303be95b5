// The navigation Monte Carlo (simulate + navigate with noise, the study's monte_carlo jobs): its
// seeds run side by side on one truth (pipeline::run_simulation_seeds) against the same seeds
// one by one (the bank of one), in the same run. fan48, Table 6's errors with noise, 100 Hz,
// init from the truth, 2 samples per update, 10 seeds of 2 h.
//   navigation_mc_bench --benchmark_repetitions=3
// Counters: ns_per_seed_sample (wall time per seed and per IMU sample) and x_alone (the time
// over the seeds-alone run's, measured before it in the same process).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <vector>

#include "rinskit/io/run_config.hpp"
#include "rinskit/pipeline/simulated_run.hpp"

using namespace rinskit;

namespace {

constexpr int kSeeds = 10;
double alone_seconds = 0.0;

io::ResolvedRun bench_run() {
  io::RunConfig c;
  c.scheme = "fan48";
  c.errors = "fan2021-table6";
  c.duration = 2 * 3600.0;
  c.init = "truth";
  return io::resolve_run(c);
}

// Arg: seeds per bank (1: every seed alone, the baseline).
void BM_NavigationMonteCarlo(benchmark::State& state) {
  const io::ResolvedRun run = bench_run();
  const auto per_bank = static_cast<int>(state.range(0));
  pipeline::SimulatedRunOptions o;
  o.output_interval = 100.0;
  double check = 0.0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int first = 1; first <= kSeeds; first += per_bank) {
      std::vector<std::uint64_t> seeds;
      for (int s = first; s < first + per_bank && s <= kSeeds; ++s) seeds.push_back(static_cast<std::uint64_t>(s));
      for (const auto& r : pipeline::run_simulation_seeds(run, o, seeds)) check += r.stats.max_horizontal;
    }
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  benchmark::DoNotOptimize(check);
  if (per_bank == 1) alone_seconds = seconds;
  if (alone_seconds > 0.0) state.counters["x_alone"] = seconds / alone_seconds;
  state.counters["ns_per_seed_sample"] = 1e9 * seconds / (static_cast<double>(kSeeds) * static_cast<double>(run.samples));
}
BENCHMARK(BM_NavigationMonteCarlo)->Arg(1)->Arg(10)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
