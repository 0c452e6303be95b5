// A 24-hour calibration in service beside the bench calibration of the same length, in one run
// (issue 15's performance target: the moving-base calibration under 30 s on one core):
//  - BM_SimulateVoyage24h: the moving-base record alone (ocean-3d, fan48, Table 7 errors and
//    noise, 100 Hz, 8.64e6 samples) and its 86 400 GNSS fixes (1 Hz), simulated and dropped: the
//    share of the simulation in the next one;
//  - BM_InService24h: `calibrate --simulate --trajectory ocean-3d --duration 24h`, i.e.
//    pipeline::run_calibration of the request {trajectory, duration_s}: the same simulation
//    streamed into the aided 30-state filter (GNSS position and velocity at 1 Hz), one forward pass;
//  - BM_SimulateStatic24h: the bench's static record alone (the same scheme after a 5-min rest,
//    errors and noise, 34° N);
//  - BM_Bench24h: `calibrate --simulate --duration 24h`, the bench calibration of that record:
//    the calibration filter with zero-velocity updates at 1 Hz, every pass simulating the record
//    afresh (the passes' count is a counter).
// The calibrations' own cost is BM_InService24h − BM_SimulateVoyage24h and BM_Bench24h − passes ×
// BM_SimulateStatic24h (bench/README.md, "Calibration in service").
// One iteration each (minutes of CPU in all); counters: seconds (CPU time of the process),
// ns_per_sample, passes; the wall time is Google Benchmark's own column.
//   build/bench/sea_calibration_bench
#include <benchmark/benchmark.h>

#include <cstdint>
#include <ctime>
#include <memory>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/calibration_request.hpp"
#include "rinskit/traj/gnss.hpp"

namespace {
using namespace rinskit;

constexpr double kDay = 86400.0;
constexpr double kSamples = kDay * 100.0;

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void BM_SimulateVoyage24h(benchmark::State& state) {
  const auto trajectory = io::load_trajectory("ocean-3d");
  const imu::RinsScenario sc(trajectory, io::load_scheme("fan48"));
  const imu::ImuErrorModel errors = io::load_error_model("fan2021-table7");
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    imu::ImuSimulator sim(sc, errors, imu::SimulatorOptions{});
    imu::ImuSample s;
    Vec3 sum = Vec3::Zero();
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(kSamples); ++k) {
      sim.next(&s);
      sum += s.dtheta;
    }
    traj::GnssOptions g;
    g.position_noise = 1.0;
    g.velocity_noise = 0.05;
    const auto fixes = traj::simulate_fixes(trajectory, g, kDay);
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(fixes.data());
    const double c = cpu_seconds() - c0;
    state.counters["seconds"] = c;
    state.counters["ns_per_sample"] = 1e9 * c / kSamples;
  }
}

// The bench's static record alone: fan48 after a 5-min rest on a level base at 34° N.
void BM_SimulateStatic24h(benchmark::State& state) {
  rotation::Scheme scheme = io::load_scheme("fan48");
  scheme.start_after = 300.0;
  imu::BaseMotion base;
  base.position = earth::Geodetic{34.0 * units::deg, 0.0, 0.0};
  const imu::RinsScenario sc(base, scheme);
  const imu::ImuErrorModel errors = io::load_error_model("fan2021-table7");
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    imu::ImuSimulator sim(sc, errors, imu::SimulatorOptions{});
    imu::ImuSample s;
    Vec3 sum = Vec3::Zero();
    for (std::int64_t k = 0; k < static_cast<std::int64_t>(kSamples); ++k) {
      sim.next(&s);
      sum += s.dtheta;
    }
    benchmark::DoNotOptimize(sum);
    const double c = cpu_seconds() - c0;
    state.counters["seconds"] = c;
    state.counters["ns_per_sample"] = 1e9 * c / kSamples;
  }
}

void run(benchmark::State& state, const pipeline::Json& request) {
  const pipeline::CalibrationRequest q = pipeline::calibration_request(request, "bench");
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    const calib::CalibrationResult r = pipeline::run_calibration(q);
    benchmark::DoNotOptimize(r.estimate.data());
    const double c = cpu_seconds() - c0;
    state.counters["seconds"] = c;
    state.counters["ns_per_sample"] = 1e9 * c / kSamples;
    state.counters["passes"] = static_cast<double>(std::max<std::size_t>(1, r.passes.size()));
  }
}

void BM_InService24h(benchmark::State& state) {
  run(state, {{"trajectory", "ocean-3d"}, {"duration_s", kDay}, {"scheme", "fan48"}, {"errors", "fan2021-table7"}});
}

void BM_Bench24h(benchmark::State& state) {
  run(state, {{"duration_s", kDay}, {"scheme", "fan48"}, {"errors", "fan2021-table7"}});
}

}  // namespace

BENCHMARK(BM_SimulateVoyage24h)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_InService24h)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_SimulateStatic24h)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Bench24h)->Iterations(1)->Unit(benchmark::kSecond);
