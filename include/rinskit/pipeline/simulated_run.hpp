#pragma once
/// @file
/// A simulated run (`rinskit run`, the study's navigation jobs): simulate the IMU on its
/// turntable, initialise from the truth or by alignment over the first minutes (the turntable
/// keeps turning; the coarse part works in the body frame from the encoder angles), then
/// navigate to the end, comparing with the truth. One streaming pass with no intermediate
/// files: memory does not grow with the duration.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "rinskit/io/run_config.hpp"
#include "rinskit/nav/alignment.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"

namespace rinskit::pipeline {

/// Rates and alignment of a simulated run. Intervals must be whole numbers of samples.
struct SimulatedRunOptions {
  double output_interval = 10.0;  ///< [s] between epochs given to the sink
  double check_interval = 1.0;    ///< [s] between comparisons with the truth for the maxima
  double align_time = 300.0;      ///< [s], with init "align"
  double coarse_time = 60.0;      ///< [s], coarse part of the alignment
  int samples_per_update = 2;     ///< 1-4
  /// If set, every simulated sample is compensated with it before the alignment and the
  /// navigation (a calibration of the simulated IMU, e.g. from rinskit calibrate).
  std::optional<imu::ImuErrorModel> calibration;
};

/// The alignment of a simulated run, against its truth at the window end.
struct RunAlignment {
  double duration = 0.0;          ///< [s]
  nav::AlignmentResult result;
  Vec3 error = Vec3::Zero();      ///< pitch, roll, heading errors [rad] (heading = −yaw)
  Vec3 phi = Vec3::Zero();        ///< misalignment of the IMU attitude in n [rad]
};

/// What a simulated run found.
struct SimulatedRunResult {
  ErrorStatistics stats;
  std::optional<RunAlignment> alignment;  ///< with init "align"
  std::int64_t samples = 0;       ///< simulated samples
  double duration = 0.0;          ///< navigated time [s]
  double check_rate = 0.0;        ///< [Hz]
};

/// The number of samples in `interval` at `rate`.
/// @throws io::InputError (origin "run options", `field`) unless it is a whole number >= 1.
std::int64_t samples_in(const char* field, double interval, double rate);

/// Run it. The sink gets the initial epoch and one every output_interval (may be empty).
/// @throws io::InputError (origin "run options", field = member name) for bad options, or
///         an alignment that takes the whole run; Cancelled if progress returned false.
SimulatedRunResult run_simulation(const io::ResolvedRun& run, const SimulatedRunOptions& options,
                                  const EpochSink& sink = {}, const ProgressFn& progress = {});

/// An epoch of seed seeds[seed_index] of a run over several seeds.
using SeedEpochSink = std::function<void(std::size_t seed_index, const NavEpoch&)>;

/// The same run over several seeds side by side (a navigation Monte Carlo): the truth is
/// integrated once per sample for all of them (imu::SeedBankSimulator), and each seed aligns
/// and navigates on its own samples. Result j is bit for bit run_simulation's with
/// run.simulator.seed = seeds[j] (tested); run.simulator.seed itself is not used.
/// run_simulation is this with one seed. @throws as run_simulation, and io::InputError
/// (field "seeds") for no seed.
std::vector<SimulatedRunResult> run_simulation_seeds(const io::ResolvedRun& run, const SimulatedRunOptions& options,
                                                     const std::vector<std::uint64_t>& seeds,
                                                     const SeedEpochSink& sink = {}, const ProgressFn& progress = {});

}  // namespace rinskit::pipeline
