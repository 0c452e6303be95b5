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

namespace {
ImuErrorModel effective_model(const ImuErrorModel& m, bool noise) {
  std::string why;
  if (!m.is_valid(&why)) throw std::invalid_argument("error model '" + m.name + "': " + why);
  ImuErrorModel e = m;
  if (!noise) e.mask &= ~kRandomTerms;
  return e;
}
}  // namespace

ImuErrorModel ImuSimulator::effective(const ImuErrorModel& m, bool noise) { return effective_model(m, noise); }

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

namespace {
// The exact integrals of sample (ta, tb]: with an accelerometer lag τ, the accelerometers'
// interval first, so that the gimbal angles are those at tb.
IntervalIntegrals sample_integrals(IncrementIntegrator& integrator, double ta, double tb, double time_offset) {
  if (time_offset == 0.0) return integrator.integrate(ta, tb);
  const IntervalIntegrals a = integrator.integrate(ta - time_offset, tb - time_offset);
  IntervalIntegrals exact = integrator.integrate(ta, tb);
  exact.dv = a.dv;
  exact.dv_lever = a.dv_lever;
  exact.f2 = a.f2;
  return exact;
}
}  // namespace

void ImuSimulator::next(ImuSample* out) {
  const double ta = options_.t0 + static_cast<double>(k_) * options_.dt;
  ++k_;
  const double tb = options_.t0 + static_cast<double>(k_) * options_.dt;
  exact_ = sample_integrals(integrator_, ta, tb, time_offset_);
  out->index = k_;
  out->t = tb;
  process_.apply(exact_, tb - ta, &out->dtheta, &out->dv);
  out->inner = integrator_.inner();
  out->outer = integrator_.outer();
}

SeedBankSimulator::SeedBankSimulator(const RinsScenario& scenario, const ImuErrorModel& errors,
                                     const SimulatorOptions& options, const std::vector<std::uint64_t>& seeds)
    : options_(options),
      integrator_(scenario,
                  effective_model(errors, options.noise).enabled(kAccelLeverArm) ? errors.accel.lever_arm
                                                                                  : Mat3::Zero(),
                  options.integrator) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument("simulator: " + why);
  if (seeds.empty()) throw std::invalid_argument("simulator: a bank of seeds needs at least one seed");
  const ImuErrorModel model = effective_model(errors, options.noise);
  processes_.reserve(seeds.size());
  for (const std::uint64_t seed : seeds) processes_.emplace_back(model, seed);
  if ((model.active() & kAccelTimeOffset) != 0) time_offset_ = model.accel.time_offset;
}

void SeedBankSimulator::next(ImuSample* out) {
  const double ta = options_.t0 + static_cast<double>(k_) * options_.dt;
  ++k_;
  const double tb = options_.t0 + static_cast<double>(k_) * options_.dt;
  const IntervalIntegrals exact = sample_integrals(integrator_, ta, tb, time_offset_);
  // The deterministic errors once (every seed has the same model), each seed's noise on them.
  Vec3 dth, dv;
  processes_.front().apply_deterministic(exact, tb - ta, &dth, &dv);
  for (std::size_t j = 0; j < processes_.size(); ++j) {
    ImuSample& s = out[j];
    s.index = k_;
    s.t = tb;
    processes_[j].apply_random(tb - ta, dth, dv, &s.dtheta, &s.dv);
    s.inner = integrator_.inner();
    s.outer = integrator_.outer();
  }
}

}  // namespace rinskit::imu
