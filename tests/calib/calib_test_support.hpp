#pragma once
// Shared by the calib tests: a simulated calibration record (a scheme with a static start on
// a static base) and the comparison of an estimate with the truth in the layout's form.
#include <memory>
#include <string>

#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"

namespace rinskit::calib::test {

/// A simulated record: scheme `name` after `start_after` seconds at rest, `hours` long.
struct SimRecord {
  imu::BaseMotion base;
  imu::RinsScenario scenario;
  imu::ImuErrorModel errors;
  imu::SimulatorOptions sim;
  std::int64_t samples;

  SimRecord(const std::string& scheme, const imu::ImuErrorModel& err, double hours, bool noise = false,
            std::uint64_t seed = 1, double start_after = 120.0, double dt = 0.01)
      : base(site()), scenario(base, with_start(scheme, start_after)), errors(err), samples(0) {
    sim.dt = dt;
    sim.noise = noise;
    sim.seed = seed;
    samples = std::llround(hours * 3600.0 / dt);
  }
  static imu::BaseMotion site() {
    imu::BaseMotion b;
    b.position = {34.0 * units::deg, 108.9 * units::deg, 380.0};
    return b;
  }
  static rotation::Scheme with_start(const std::string& name, double start_after) {
    rotation::Scheme s = io::load_scheme(name);
    s.start_after = start_after;
    return s;
  }
  RecordOpener opener() const {
    return [this] { return std::make_unique<imu::SimulatedRecord>(scenario, errors, sim, samples); };
  }
  RecordInfo info() const { return RecordInfo{"simulation", sim.dt, 0.0}; }
  CalibrationOptions options() const {
    CalibrationOptions o;
    o.site = base.position;
    return o;
  }
};

/// The truth's states in the estimate's layout (reference triad and lever-arm reference).
inline LayoutVec truth_states(const imu::ImuErrorModel& truth, const CalibrationResult& r) {
  return sensor_states(in_layout_form(truth, r.layout.options()), r.layout);
}

}  // namespace rinskit::calib::test
