// Speed of the scheme search (docs/synthesis.md "Speed"): candidates evaluated per second, and
// the fast linear model against what it replaces, measured in the same process:
//  - BM_EvaluateFeasible: one feasible 48-sequence candidate with every objective of the built-in
//    search `paper` (3-day navigation at 10 s and at the three robust dwells, the covariance
//    analysis over 48 sequences, SOM, sawtooth, Fig. 3 peak);
//  - BM_EvaluateMix: the candidates a search meets, random genomes of the 4-pair mirrored
//    family, most of them rejected by the principle checks;
//  - BM_SearchGenetic: a genetic search of that family on 1 and 2 threads (candidates/s);
//  - BM_EvaluateAllFeasible: 16 feasible candidates on 1 and 2 threads (the search's parallel part);
//  - BM_FullSimulation1h against BM_FastNavigation3d and BM_PropagateNavigation3d:
//    `rinskit run`'s simulate-and-navigate over one hour of fan48 at 100 Hz (times 72 for 3 days)
//    against the evaluator's 3-day navigation objective and the general (uncached) propagation
//    of the same 3 days (x_full_simulation: how many times faster);
//  - BM_CovarianceAnalysis against BM_FastCovariance: analysis::analyze_covariance over 12
//    sequences against the evaluator's Kalman covariance of the same run.
//   build/bench/synthesis_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <chrono>

#include "rinskit/imu/noise.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/search_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/synthesis/search.hpp"

namespace {
using namespace rinskit;
using namespace rinskit::synthesis;

const SearchSpec& paper() {
  static const SearchSpec s = io::load_search("paper");
  return s;
}
const SchemeEvaluator& evaluator() {
  static const SchemeEvaluator ev(paper().design);
  return ev;
}
const rotation::Scheme& fan48() {
  static const rotation::Scheme s = io::load_scheme("fan48");
  return s;
}

// Random genomes of the 4-pair mirrored family, the same every run.
std::vector<std::vector<Move>> random_periods(int n) {
  const Structure st{48, 4, 6, true};
  imu::Rng rng(1);
  std::vector<std::vector<Move>> out;
  for (int i = 0; i < n; ++i) {
    Genome g;
    for (int k = 0; k < st.path; ++k) g.moves.push_back({static_cast<int>(rng.uniform() * 2), rng.uniform() < 0.5 ? 1 : -1});
    for (int k = 1; k < st.pairs; ++k) g.codes.push_back(static_cast<int>(rng.uniform() * mirror_codes(st.path)));
    out.push_back(expand(g, st));
  }
  return out;
}

void BM_EvaluateFeasible(benchmark::State& state) {
  const SchemeEvaluator& ev = evaluator();
  const std::vector<Move> moves = ev.moves_of(fan48());
  for (auto _ : state) benchmark::DoNotOptimize(ev.evaluate(moves));
  state.SetItemsProcessed(state.iterations());
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluateFeasible)->Unit(benchmark::kMillisecond);

void BM_EvaluateMix(benchmark::State& state) {
  const SchemeEvaluator& ev = evaluator();
  const std::vector<std::vector<Move>> periods = random_periods(4096);
  size_t i = 0, feasible = 0, n = 0;
  for (auto _ : state) {
    const Evaluation e = ev.evaluate(periods[i]);
    feasible += e.feasible;
    ++n;
    i = (i + 1) % periods.size();
  }
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
  state.counters["feasible_share"] = static_cast<double>(feasible) / static_cast<double>(n);
}
BENCHMARK(BM_EvaluateMix)->Unit(benchmark::kMicrosecond);

void BM_SearchGenetic(benchmark::State& state) {
  SearchSpace sp = paper().space;
  sp.pairs = {4};
  sp.free_paths = false;
  SearchOptions opt = paper().options;
  opt.method = SearchMethod::kGenetic;
  opt.population = 100;
  opt.offspring = 1000;
  opt.generations = 5;
  opt.threads = static_cast<int>(state.range(0));
  opt.reference = evaluator().evaluate(evaluator().moves_of(fan48()), true).objectives;
  long evaluated = 0;
  for (auto _ : state) evaluated += search(evaluator(), sp, opt).evaluated;
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(evaluated), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SearchGenetic)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One hour of fan48 at 100 Hz, Table 6 without noise, from the true attitude: the loop of
// `rinskit run --init truth`, errors compared every second.
double full_simulation_hour() {
  imu::BaseMotion base;
  base.position.lat = 34.0 * units::deg;
  const imu::RinsScenario scenario(base, fan48());
  imu::SimulatorOptions so;
  so.noise = false;
  imu::ImuSimulator sim(scenario, io::load_error_model("fan2021-table6"), so);
  nav::NavState init;
  init.q_n_p = m2q(scenario.at(0.0).C_n_p);
  init.pos = base.position;
  nav::Strapdown sd(init, so.dt);
  double max_pos = 0.0;
  imu::ImuSample s;
  for (long k = 1; k <= 360000; ++k) {
    sim.next(&s);
    if (sd.push(s) && k % 100 == 0) {
      const Vec3 dp = nav::position_error_enu(sd.state().pos, sim.truth().position);
      max_pos = std::max(max_pos, std::hypot(dp.x(), dp.y()));
    }
  }
  return max_pos;
}

double seconds_of(double (*f)()) {
  const auto t0 = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(f());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs f once per benchmark iteration; the mean wall time of one call [s].
template <class F>
double mean_seconds(benchmark::State& state, F f) {
  double total = 0.0;
  long n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f());
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n;
  }
  return total / static_cast<double>(n);
}

double full_simulation_seconds() {
  static const double s = seconds_of(full_simulation_hour);
  return s;
}

void BM_FullSimulation1h(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(full_simulation_hour());
}
BENCHMARK(BM_FullSimulation1h)->Unit(benchmark::kMillisecond)->Iterations(3);

// The evaluator's 3-day navigation objective alone (no robust dwells, a one-sequence
// calibration), against 72 times the hour of full simulation.
void BM_FastNavigation3d(benchmark::State& state) {
  const double full = 72.0 * full_simulation_seconds();
  DesignSpec d = paper().design;
  d.robust_dwells.clear();
  d.calibration_sequences = 1;
  const SchemeEvaluator ev(d);
  const std::vector<Move> moves = ev.moves_of(fan48());
  state.counters["x_full_simulation"] = full / mean_seconds(state, [&] { return ev.evaluate(moves); });
}
BENCHMARK(BM_FastNavigation3d)->Unit(benchmark::kMillisecond);

// The general propagation of any scheme (transitions built for it, not cached) over 3 days.
void BM_PropagateNavigation3d(benchmark::State& state) {
  const double full = 72.0 * full_simulation_seconds();
  analysis::SiteOptions site;
  site.latitude = 34.0 * units::deg;
  const filter::StateVec x0 = evaluator().initial().x0;
  state.counters["x_full_simulation"] =
      full / mean_seconds(state, [&] { return propagate_navigation(fan48(), site, x0, 3.0 * units::day); });
}
BENCHMARK(BM_PropagateNavigation3d)->Unit(benchmark::kMillisecond);

// Feasible candidates (every objective) in parallel: the part of a search that both cores share.
void BM_EvaluateAllFeasible(benchmark::State& state) {
  const std::vector<std::vector<Move>> batch(16, evaluator().moves_of(fan48()));
  long n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluate_all(evaluator(), batch, static_cast<int>(state.range(0))));
    n += static_cast<long>(batch.size());
  }
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EvaluateAllFeasible)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The covariance analysis of `rinskit observability` over 12 sequences, and the evaluator's.
DesignSpec twelve_sequences() {
  DesignSpec d = paper().design;
  d.calibration_sequences = 12;
  d.robust_dwells.clear();
  d.nav_duration = 600.0;
  return d;
}

double covariance_analysis() { return check_calibration(fan48(), twelve_sequences()).ratio_mean; }

void BM_CovarianceAnalysis(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(covariance_analysis());
}
BENCHMARK(BM_CovarianceAnalysis)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_FastCovariance(benchmark::State& state) {
  static const double full = seconds_of(covariance_analysis);
  const SchemeEvaluator ev(twelve_sequences());
  const std::vector<Move> moves = ev.moves_of(fan48());
  // Includes the short navigation and the other objectives: a lower bound of the speed-up.
  state.counters["x_covariance_analysis"] = full / mean_seconds(state, [&] { return ev.evaluate(moves); });
}
BENCHMARK(BM_FastCovariance)->Unit(benchmark::kMillisecond);

}  // namespace
