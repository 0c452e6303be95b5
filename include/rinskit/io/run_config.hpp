#pragma once
/// @file
/// The definition of a simulated run, shared by `rinskit simulate` and `rinskit run`: scheme,
/// error model, timing overrides, site and attitude, sway, duration, rate, seed and noise.
/// It comes from defaults, then an optional TOML file (docs/simulation.md, "Configuration
/// file"), then command-line flags (apps/rinskit/run_options.hpp), each overriding the last.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/imu_reader.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::io {

/// A run as the user states it, SI inside. Defaults: fan48, fan2021-table6, 1 h at 100 Hz,
/// 34° N 0° E 0 m, level, heading North, seed 1, noise on, initial attitude by alignment.
struct RunConfig {
  std::string scheme = "fan48";           ///< built-in name or file
  std::string errors = "fan2021-table6";  ///< built-in name or file
  double duration = 3600.0;               ///< [s]
  double rate = 100.0;                    ///< sampling rate [Hz]
  std::uint64_t seed = 1;
  bool noise = true;                      ///< the error model's random terms
  std::string init = "align";             ///< "align" or "truth" (rinskit run)
  imu::BaseMotion base = default_base();  ///< site, mean attitude, sway
  rotation::TimingOverride timing;        ///< --dwell, --turn-rate, --turn-acceleration
  /// If not empty, only these error terms act ("gyro.bias", ...; --error-terms): for runs
  /// with one error source at a time. The error model's own mask still applies.
  std::vector<std::string> error_terms;
  /// A moving base: built-in trajectory name or file ("" = the fixed or swaying base above;
  /// with a trajectory, site and attitude come from its start).
  std::string trajectory;
  bool heading_isolation = false;         ///< sets the scheme's turntable.heading_isolation
  std::string origin;                     ///< the configuration file, if any (for messages)

  static imu::BaseMotion default_base();
};

/// Apply a TOML configuration's values over *cfg. Relative scheme and error-model paths are
/// taken relative to the file's folder.
/// @throws InputError naming the file, line and field (unknown keys, bare numbers, wrong units).
void apply_run_config(const std::string& text, const std::string& origin, RunConfig* cfg);
/// Read a configuration file and apply it over *cfg. @throws InputError.
void load_run_config(const std::string& path, RunConfig* cfg);

/// Everything a run needs, loaded and checked.
struct ResolvedRun {
  RunConfig config;
  rotation::Scheme scheme;      ///< with the timing overrides applied
  imu::ImuErrorModel errors;    ///< as loaded (the simulator removes noise if config.noise is off)
  imu::SimulatorOptions simulator;
  std::int64_t samples = 0;     ///< round(duration·rate)
  std::shared_ptr<const traj::Trajectory> trajectory;  ///< the moving base, or nullptr
  /// The truth motion: on the trajectory if there is one, else on config.base.
  imu::RinsScenario scenario() const;

  /// The header the IMU log writers record (dt, t0, site, attitude, scheme).
  ImuHeader header() const;
  /// Facts recorded beside it: errors, seed, noise, timing, duration.
  LogInfo info() const;
};

/// Load the scheme and error model and check every value. A `scheme` or `errors` given (e.g.
/// Python's objects) stands for the one the config names; the timing overrides still apply.
/// @throws InputError (origin: the config file or "command line") if anything is invalid.
ResolvedRun resolve_run(const RunConfig& cfg, const rotation::Scheme* scheme = nullptr,
                        const imu::ImuErrorModel* errors = nullptr);

}  // namespace rinskit::io
