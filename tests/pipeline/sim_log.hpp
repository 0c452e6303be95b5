#pragma once
// A simulated IMU log with its truth, written into a test's folder: the input of the log
// pipelines' tests.
#include <string>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/run_config.hpp"

namespace rinskit::test {

/// Simulate `cfg` to `imu_path` (rinskit CSV with encoder angles) and its truth at 1 Hz.
inline io::ResolvedRun write_sim_log(const io::RunConfig& cfg, const std::string& imu_path,
                                     const std::string& truth_path) {
  const io::ResolvedRun run = io::resolve_run(cfg);
  const imu::RinsScenario scenario(cfg.base, run.scheme);
  imu::ImuSimulator sim(scenario, run.errors, run.simulator);
  auto log = io::create_imu_csv(imu_path, run.header(), run.info());
  io::TruthWriter truth(truth_path, run.header(), static_cast<std::int64_t>(cfg.rate));
  truth.write(scenario.at(0.0));
  imu::ImuSample s;
  for (std::int64_t k = 0; k < run.samples; ++k) {
    sim.next(&s);
    log->write(s);
    if (truth.wants(s.index)) truth.write(sim.truth());
  }
  log->commit();
  truth.commit();
  return run;
}

}  // namespace rinskit::test
