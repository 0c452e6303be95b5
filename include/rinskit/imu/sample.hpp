#pragma once
/// @file
/// One IMU output record: the angle and velocity increments over one sampling interval, as a
/// real strapdown IMU delivers them, with the gimbal angles an encoder log gives beside them.
#include <cstdint>
#include <limits>

#include "rinskit/math/types.hpp"

namespace rinskit::imu {

/// Increments over the interval (t − dt, t]. Frames: p (IMU). Units: rad, m/s, s.
/// The simulator and the rinskit readers count k from 1: sample k covers
/// (t0 + (k−1)·dt, t0 + k·dt], where t0 is the start of the first interval.
struct ImuSample {
  std::int64_t index = 0;     ///< sample number k; t = t0 + k·dt exactly, never accumulated
  double t = 0.0;             ///< end of the interval [s]
  Vec3 dtheta = Vec3::Zero();  ///< Δθ = ∫ ω_ip^p dt [rad]
  Vec3 dv = Vec3::Zero();      ///< Δv = ∫ f^p dt [m/s]
  /// Gimbal angles at t [rad] (encoder log); NaN when the record has none.
  double inner = std::numeric_limits<double>::quiet_NaN();
  double outer = std::numeric_limits<double>::quiet_NaN();
  bool has_gimbal() const { return inner == inner && outer == outer; }
};

/// A stream of samples read once from its start: a log reader, a simulator, a buffer.
class SampleSource {
 public:
  virtual ~SampleSource() = default;
  /// The next sample; false at the end.
  virtual bool next(ImuSample& out) = 0;
};

}  // namespace rinskit::imu
