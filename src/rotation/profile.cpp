#include "rinskit/rotation/profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rinskit::rotation {

TrapezoidProfile make_profile(double angle, double rate, double accel) {
  if (!std::isfinite(angle) || !(rate > 0.0) || !std::isfinite(rate) || !(accel > 0.0) || !std::isfinite(accel))
    throw std::invalid_argument(fmt::format(
        "rate profile: expected a finite angle and a positive, finite rate and acceleration, got {} rad, {} rad/s, "
        "{} rad/s^2",
        angle, rate, accel));
  TrapezoidProfile p;
  p.angle = angle;
  p.acceleration = accel;
  const double A = std::abs(angle);
  if (A == 0.0) return p;
  if (A * accel >= rate * rate) {
    p.peak_rate = rate;
    p.t_accel = rate / accel;
    p.t_cruise = A / rate - rate / accel;
  } else {
    p.peak_rate = std::sqrt(A * accel);
    p.t_accel = p.peak_rate / accel;
    p.t_cruise = 0.0;
  }
  return p;
}

ProfileSample sample(const TrapezoidProfile& p, double tau) {
  const double sgn = p.angle < 0 ? -1.0 : 1.0;
  const double T = p.duration();
  const double a = p.acceleration;
  ProfileSample s;
  if (T == 0.0) {
    s.angle = p.angle;
    return s;
  }
  tau = std::clamp(tau, 0.0, T);
  if (tau < p.t_accel) {
    s.angle = 0.5 * a * tau * tau;
    s.rate = a * tau;
    s.acceleration = a;
  } else if (tau <= p.t_accel + p.t_cruise) {
    s.angle = 0.5 * a * p.t_accel * p.t_accel + p.peak_rate * (tau - p.t_accel);
    s.rate = p.peak_rate;
    s.acceleration = 0.0;
  } else {
    const double r = T - tau;
    s.angle = std::abs(p.angle) - 0.5 * a * r * r;
    s.rate = a * r;
    s.acceleration = tau < T ? -a : 0.0;
  }
  s.angle *= sgn;
  s.rate *= sgn;
  s.acceleration *= sgn;
  return s;
}

}  // namespace rinskit::rotation
