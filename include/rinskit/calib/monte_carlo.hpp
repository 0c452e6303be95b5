#pragma once
/// @file
/// Monte Carlo of the calibration on simulated records: the same truth and options over N
/// seeds, each state's mean error and spread beside the filter's own 1σ, and the NEES of the
/// sensor states against its χ² bounds. Runs on all cores; the result does not depend on
/// the number of threads (each seed's run is a pure function of its seed). docs/calibration.md.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::calib {

/// A simulated calibration record: a scheme (with its static start) on a static base, or on a
/// vehicle moving along a trajectory (then `base` is unused).
struct SimulatedRecordSpec {
  rotation::Scheme scheme;
  imu::BaseMotion base;
  std::shared_ptr<const traj::Trajectory> trajectory;  ///< a moving base from t = 0, or nullptr
  imu::ImuErrorModel errors;        ///< the truth
  imu::SimulatorOptions simulator;  ///< dt, seed, noise
  double duration = 3600.0;         ///< [s]
};

/// An opener of the record (every call simulates it afresh from its start) and its info.
/// The spec is copied. @throws as imu::ImuSimulator for an invalid spec.
RecordOpener simulated_record(const SimulatedRecordSpec& spec);
RecordInfo simulated_record_info(const SimulatedRecordSpec& spec);
/// The spec's record over the given seeds (its own seed unused), as a batch read side by side:
/// the truth integrated once per sample for all (imu::SeedBankSimulator). @throws as
/// imu::SeedBankSimulator for an invalid spec.
RecordBatch simulated_batch(const SimulatedRecordSpec& spec, const std::vector<std::uint64_t>& seeds);

struct MonteCarloOptions {
  int runs = 50;
  std::uint64_t first_seed = 1;  ///< seeds first_seed … first_seed + runs − 1
  int threads = 0;               ///< 0: all cores
  /// Seeds calibrated side by side on one covariance (calibrate_batch): groups of this many
  /// consecutive seeds from first_seed, the first of each group driving the filter, its truth
  /// integrated once for the group (imu::SeedBankSimulator). The groups do not depend on the
  /// thread count, so neither does the result. 1: every seed its own filter, as calibrate()
  /// alone. With Propagation::kExact every seed has its own filter.
  int seeds_per_covariance = 25;
  std::function<void(int done, int total)> progress;  ///< called from the workers, serialised
};

/// One sensor state over the runs (SI, the layout's form of the truth).
struct StateStatistics {
  std::string name;
  double truth = 0.0;
  double mean_error = 0.0;  ///< mean of estimate − truth
  double std_error = 0.0;   ///< sample standard deviation of the error
  double rms_error = 0.0;
  double mean_sigma = 0.0;  ///< mean of the filter's 1σ
};

struct MonteCarloResult {
  StateLayout layout;
  std::vector<StateStatistics> states;  ///< the sensor states, in layout order
  std::vector<double> nees;             ///< per run: eᵀP⁻¹e of the sensor states
  double mean_nees = 0.0;
  int dof = 0;                          ///< sensor states per run
  /// 95% interval of the mean NEES of a consistent filter: χ²(dof·runs) quantiles / runs.
  double nees_low = 0.0, nees_high = 0.0;
  std::vector<LayoutVec> estimates, sigmas;  ///< per run
  int runs = 0;
  int seeds_per_covariance = 1;  ///< as run
  int rest_disagreements = 0;    ///< BatchSummary's, summed over the groups
  double seconds = 0.0;
};

/// @throws CalibrationError as calibrate() (the first failing seed, named).
MonteCarloResult calibration_monte_carlo(const SimulatedRecordSpec& spec, const CalibrationOptions& options,
                                         const MonteCarloOptions& mc);

/// Quantile p of the χ² distribution with k degrees of freedom, for any k > 0 (Newton on the
/// regularized incomplete gamma function from Wilson–Hilferty's start; relative error ~1e-12).
double chi_squared_quantile(double k, double p);

}  // namespace rinskit::calib
