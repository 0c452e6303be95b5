#pragma once
/// @file
/// The IMU simulator: a streaming source of what a real IMU outputs. For sample k = 1, 2, …
/// it integrates the truth exactly over (t0 + (k−1)·dt, t0 + k·dt] (imu/increments.hpp),
/// applies the error model (imu/error_model.hpp, eq. 2) and returns the increments with the
/// gimbal angles at the sample's end. It stores nothing per sample, so a run of any length
/// costs constant memory. docs/simulation.md.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/increments.hpp"
#include "rinskit/imu/sample.hpp"
#include "rinskit/imu/scenario.hpp"

namespace rinskit::imu {

/// Sampling, seeding and quadrature of a simulation.
struct SimulatorOptions {
  double dt = 0.01;         ///< sampling interval [s] (100 Hz)
  double t0 = 0.0;          ///< start of the first interval [s]
  std::uint64_t seed = 1;   ///< seed of every random draw
  bool noise = true;        ///< false: the random terms (kRandomTerms) are switched off
  IntegratorOptions integrator;
  /// Returns false and the reason in *why if invalid.
  bool is_valid(std::string* why) const;
};

/// Streams ImuSample records from a scenario and an error model.
class ImuSimulator {
 public:
  /// @throws std::invalid_argument if the options or the error model are invalid.
  ImuSimulator(const RinsScenario& scenario, const ImuErrorModel& errors, const SimulatorOptions& options = {});

  /// The next sample. Its index k counts from 1 and its time is t0 + k·dt, never accumulated.
  void next(ImuSample* out);
  /// The next n samples.
  void next(ImuSample* out, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) next(out + i);
  }
  /// Error-free integrals of the last sample (what a perfect IMU would have output; with a
  /// time offset, dv, f2 and dv_lever are those of the accelerometers' shifted interval).
  const IntervalIntegrals& last_exact() const { return exact_; }
  /// Number of samples produced so far.
  std::int64_t count() const { return k_; }
  /// Time of the end of the last sample [s].
  double time() const { return options_.t0 + static_cast<double>(k_) * options_.dt; }
  /// The truth at the end of the last sample (costly: call it at output epochs only).
  TruthState truth() const { return integrator_.scenario().at(time()); }

  const RinsScenario& scenario() const { return integrator_.scenario(); }
  const SimulatorOptions& options() const { return options_; }
  const ImuErrorProcess& errors() const { return process_; }
  /// From the next sample on, the deterministic errors of m (ImuErrorProcess::change_deterministic):
  /// a step in the IMU's biases and scale factors part-way through a run.
  void change_errors(const ImuErrorModel& m) { process_.change_deterministic(m); }

 private:
  static ImuErrorModel effective(const ImuErrorModel& m, bool noise);
  SimulatorOptions options_;
  IncrementIntegrator integrator_;
  ImuErrorProcess process_;
  IntervalIntegrals exact_;
  double time_offset_ = 0.0;  // accelerometer lag τ [s] when that term acts
  std::int64_t k_ = 0;
};

/// The same scenario and error model over several seeds side by side, as a Monte Carlo reads
/// them: the truth is integrated once per sample for all seeds, and each seed's errors and
/// noise are applied to it. Seed j's samples are bit for bit those of an ImuSimulator with
/// seed seeds[j] (the same integrals, the same error process).
class SeedBankSimulator {
 public:
  /// options.seed is not used. @throws as ImuSimulator, and std::invalid_argument for no seed.
  SeedBankSimulator(const RinsScenario& scenario, const ImuErrorModel& errors, const SimulatorOptions& options,
                    const std::vector<std::uint64_t>& seeds);
  /// The next sample of every seed: out[0 .. seeds()).
  void next(ImuSample* out);
  std::size_t seeds() const { return processes_.size(); }
  std::int64_t count() const { return k_; }
  /// Time of the end of the last sample [s].
  double time() const { return options_.t0 + static_cast<double>(k_) * options_.dt; }
  /// The truth at the end of the last sample, the same for every seed (costly: call it at
  /// output epochs only).
  TruthState truth() const { return integrator_.scenario().at(time()); }
  const RinsScenario& scenario() const { return integrator_.scenario(); }

 private:
  SimulatorOptions options_;
  IncrementIntegrator integrator_;
  std::vector<ImuErrorProcess> processes_;
  double time_offset_ = 0.0;
  std::int64_t k_ = 0;
};

/// A simulation of n samples as a SampleSource (the simulator's record, in memory, streamed).
class SimulatedRecord : public SampleSource {
 public:
  /// @throws as ImuSimulator
  SimulatedRecord(const RinsScenario& scenario, const ImuErrorModel& errors, const SimulatorOptions& options,
                  std::int64_t samples)
      : sim_(scenario, errors, options), samples_(samples) {}
  bool next(ImuSample& out) override {
    if (sim_.count() >= samples_) return false;
    sim_.next(&out);
    return true;
  }
  const ImuSimulator& simulator() const { return sim_; }

 private:
  ImuSimulator sim_;
  std::int64_t samples_;
};

}  // namespace rinskit::imu
