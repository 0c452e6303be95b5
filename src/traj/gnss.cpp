#include "rinskit/traj/gnss.hpp"

#include "rinskit/nav/nav_state.hpp"

#include <cmath>
#include <stdexcept>

namespace rinskit::traj {

bool GnssOptions::is_valid(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(rate > 0.0) || !std::isfinite(rate)) return bad("the GNSS rate must be positive and finite");
  if (!(position_noise >= 0.0) || !std::isfinite(position_noise)) return bad("the GNSS position noise must be >= 0");
  if (!(velocity_noise >= 0.0) || !std::isfinite(velocity_noise)) return bad("the GNSS velocity noise must be >= 0");
  if (!lever_arm_b.allFinite()) return bad("the antenna lever arm must be finite");
  for (const auto& [a, b] : outages)
    if (!std::isfinite(a) || !std::isfinite(b) || !(b > a)) return bad("an outage needs a start before its end");
  return true;
}

GnssFix antenna_truth(const Trajectory& trajectory, const Vec3& lever_arm_b, double t) {
  const VehicleState v = trajectory.at(t);
  GnssFix f;
  f.t = t;
  f.position = v.position;
  f.v_n = v.v_n;
  if (lever_arm_b.isZero(0.0)) return f;
  f.position = nav::offset_enu(v.position, v.C_n_b * lever_arm_b);
  const Vec3 w_eb_b = v.C_n_b.transpose() * v.w_en_n + v.w_nb_b;
  f.v_n += v.C_n_b * w_eb_b.cross(lever_arm_b);
  return f;
}

Vec3 body_velocity(const Trajectory& trajectory, double t) {
  const VehicleState v = trajectory.at(t);
  return v.C_n_b.transpose() * v.v_n;
}

GnssSimulator::GnssSimulator(std::shared_ptr<const Trajectory> trajectory, const GnssOptions& options)
    : trajectory_(std::move(trajectory)), options_(options), rng_(options.seed) {
  std::string why;
  if (!trajectory_) throw std::invalid_argument("GNSS simulator: no trajectory");
  if (!options_.is_valid(&why)) throw std::invalid_argument("GNSS simulator: " + why);
}

bool GnssSimulator::next(GnssFix* out) {
  const double t = next_time();
  ++k_;
  Vec3 np, nv;
  for (int i = 0; i < 3; ++i) np(i) = rng_.normal();
  for (int i = 0; i < 3; ++i) nv(i) = rng_.normal();
  for (const auto& [a, b] : options_.outages)
    if (t >= a && t < b) return false;
  GnssFix f = antenna_truth(*trajectory_, options_.lever_arm_b, t);
  const Vec3 dp = options_.position_noise * np;
  const double RM = earth::meridian_radius(f.position.lat) + f.position.h;
  const double RN = earth::prime_vertical_radius(f.position.lat) + f.position.h;
  f.position.lat += dp.y() / RM;
  f.position.lon += dp.x() / (RN * std::cos(f.position.lat));
  f.position.h += dp.z();
  f.v_n += options_.velocity_noise * nv;
  *out = f;
  return true;
}

std::vector<GnssFix> simulate_fixes(std::shared_ptr<const Trajectory> trajectory, const GnssOptions& options,
                                    double t_end) {
  GnssSimulator sim(std::move(trajectory), options);
  std::vector<GnssFix> out;
  GnssFix f;
  while (sim.next_time() <= t_end + 1e-9)
    if (sim.next(&f)) out.push_back(f);
  return out;
}

}  // namespace rinskit::traj
