#include "rinskit/imu/simulator.hpp"

#include <cmath>
#include <stdexcept>

namespace rinskit::imu {

bool SimulatorOptions::is_valid(std::string* why) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    if (why) *why = "the sampling interval dt must be positive and finite";
    return false;
  }
  if (!(t0 >= 0.0) || !std::isfinite(t0)) {
    if (why) *why = "the start time t0 must be >= 0 and finite";
    return false;
  }
  return integrator.is_valid(why);
}

ImuErrorModel ImuSimulator::effective(const ImuErrorModel& m, bool noise) {
  std::string why;
  if (!m.is_valid(&why)) throw std::invalid_argument("error model '" + m.name + "': " + why);
  ImuErrorModel e = m;
  if (!noise) e.mask &= ~kRandomTerms;
  return e;
}

ImuSimulator::ImuSimulator(const RinsScenario& scenario, const ImuErrorModel& errors, const SimulatorOptions& options)
    : options_(options),
      integrator_(scenario,
                  effective(errors, options.noise).enabled(kAccelLeverArm) ? errors.accel.lever_arm : Mat3::Zero(),
                  options.integrator),
      process_(effective(errors, options.noise), options.seed) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument("simulator: " + why);
  if ((process_.model().active() & kAccelTimeOffset) != 0) time_offset_ = process_.model().accel.time_offset;
}

void ImuSimulator::next(ImuSample* out) {
  const double ta = options_.t0 + static_cast<double>(k_) * options_.dt;
  ++k_;
  const double tb = options_.t0 + static_cast<double>(k_) * options_.dt;
  if (time_offset_ != 0.0) {
    // The accelerometers' interval first, so the gimbal angles are those at tb.
    const IntervalIntegrals a = integrator_.integrate(ta - time_offset_, tb - time_offset_);
    exact_ = integrator_.integrate(ta, tb);
    exact_.dv = a.dv;
    exact_.dv_lever = a.dv_lever;
    exact_.f2 = a.f2;
  } else {
    exact_ = integrator_.integrate(ta, tb);
  }
  out->index = k_;
  out->t = tb;
  process_.apply(exact_, tb - ta, &out->dtheta, &out->dv);
  out->inner = integrator_.inner();
  out->outer = integrator_.outer();
}

}  // namespace rinskit::imu
