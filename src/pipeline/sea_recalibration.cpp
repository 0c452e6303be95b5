#include "rinskit/pipeline/sea_recalibration.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "rinskit/aid/aided_navigator.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/pipeline/log_alignment.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::pipeline {
namespace {

// Running |error|/1σ statistics of the E and N position of a filter.
struct Ratio {
  double max = 0.0, sum2 = 0.0;
  std::int64_t n = 0;
  void add(const Vec3& dpos, const Vec<9>& sigma) {
    for (int a = 0; a < 2; ++a) {
      const double r = std::abs(dpos(a)) / sigma(6 + a);
      max = std::max(max, r);
      sum2 += r * r;
      ++n;
    }
  }
};

void record(SeaRecalibrationTrack* tr, double t, const NavEpoch& e) {
  tr->t.push_back(t);
  tr->horizontal.push_back(std::hypot(e.dpos_enu.x(), e.dpos_enu.y()));
  tr->error_e.push_back(e.dpos_enu.x());
  tr->error_n.push_back(e.dpos_enu.y());
}

void record_filter(SeaRecalibrationTrack* tr, const aid::AidedNavigator& an) {
  const Vec<9> sg = an.sigma();
  tr->sigma_e.push_back(sg(6));
  tr->sigma_n.push_back(sg(7));
  tr->estimate.push_back(an.compensation());
  tr->sigma.push_back(an.filter().P().diagonal().cwiseMax(0.0).cwiseSqrt());
}

}  // namespace

SeaRecalibrationResult sea_recalibration(const SeaRecalibrationSpec& s, const ProgressFn& progress) {
  if (!s.trajectory) throw std::invalid_argument("sea re-calibration: no trajectory");
  const double dt = s.simulator.dt;
  if (s.simulator.t0 != 0.0) throw std::invalid_argument("sea re-calibration: the voyage starts at t = 0");
  if (!(s.change_at >= 0.0) || !(s.change_at < s.duration) || !(s.duration <= s.trajectory->duration()) ||
      !(s.coast_at == 0.0 || (s.coast_at >= s.change_at && s.coast_at < s.duration)) ||
      !(s.output_interval >= dt))
    throw std::invalid_argument(
        "sea re-calibration: expected 0 <= change_at < duration <= the trajectory's, coast_at 0 or in "
        "[change_at, duration), output interval >= dt");
  const imu::RinsScenario sc(s.trajectory, s.scheme);
  imu::ImuSimulator sim(sc, s.before, s.simulator);
  imu::Compensator lab(s.lab, dt);
  const GimbalAttitude gimbal(s.scheme);
  const std::int64_t n = std::llround(s.duration / dt);
  const std::int64_t k_change = std::llround(s.change_at / dt);
  const double coast_at = s.coast_at > 0.0 ? s.coast_at : s.duration + 1.0;

  const imu::TruthState t0 = sc.at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n;
  s0.pos = t0.position;
  s0.index = 0;
  aid::AidedOptions a;
  a.states.sensor_matrices = true;
  a.noise = s.noise;
  a.initial.attitude = Vec3(5.0, 5.0, 30.0) * units::arcsec;  // from the truth, as navigate --init truth
  a.initial.position = s.gnss_position_noise;
  a.initial.velocity = s.gnss_velocity_noise;
  a.initial.gyro_bias = s.prior_gyro_bias;
  a.initial.accel_bias = s.prior_accel_bias;
  a.initial.gyro_matrix = s.prior_matrix;
  a.initial.accel_matrix = s.prior_matrix;
  a.strapdown.vertical = nav::VerticalChannel::kFree;
  aid::AidedNavigator tracked(s0, 0.0, dt, t0.C_b_p, a);
  std::optional<aid::AidedNavigator> constant;
  if (s.with_constant) {
    aid::AidedOptions c = a;
    c.noise.gyro_bias_rw = c.noise.accel_bias_rw = c.noise.gyro_matrix_rw = c.noise.accel_matrix_rw = 0.0;
    constant.emplace(s0, 0.0, dt, t0.C_b_p, c);
  }
  std::optional<nav::Strapdown> lab_nav;  // from coast_at
  nav::StrapdownOptions lab_options;
  lab_options.vertical = nav::VerticalChannel::kHold;  // a ship's navigator holds its height
  const double h_ref = t0.position.h;
  lab_options.reference_height = h_ref;

  SeaRecalibrationResult res;
  res.layout = tracked.filter().layout().base();
  const filter::StateLayout& L = res.layout;
  const filter::LayoutOptions lo;  // the 30 states, the gyro triad as the IMU frame
  const filter::LayoutVec lab_states = calib::sensor_states(calib::in_layout_form(s.lab, lo), L);
  res.truth_before = calib::sensor_states(calib::in_layout_form(s.before, lo), L) - lab_states;
  res.truth_after = calib::sensor_states(calib::in_layout_form(s.after, lo), L) - lab_states;

  traj::GnssOptions go;
  go.position_noise = s.gnss_position_noise;
  go.velocity_noise = s.gnss_velocity_noise;
  go.seed = traj::gnss_seed(s.simulator.seed);
  traj::GnssSimulator gnss(s.trajectory, go);
  const double T = dt * a.strapdown.samples_per_update;
  double next_check = 1.0, next_out = 0.0, next_vertical = coast_at;
  Ratio tracked_ratio, constant_ratio;

  auto series = [&](double t, const imu::TruthState& truth) {
    record(&res.tracked, t, epoch_against(t, tracked.state(), truth));
    record_filter(&res.tracked, tracked);
    if (constant) {
      record(&res.constant, t, epoch_against(t, constant->state(), truth));
      record_filter(&res.constant, *constant);
    }
    if (lab_nav) record(&res.lab, t, epoch_against(t, lab_nav->state(), truth));
    next_out += s.output_interval;
  };
  series(0.0, t0);

  imu::ImuSample smp;
  for (std::int64_t k = 1; k <= n; ++k) {
    if (sim.count() == k_change) sim.change_errors(s.after);
    sim.next(&smp);
    lab.apply(&smp);
    const Mat3 C_b_p = gimbal.at(smp);
    const bool updated = tracked.push(smp.dtheta, smp.dv, C_b_p);
    if (constant) constant->push(smp.dtheta, smp.dv, C_b_p);
    if (lab_nav) lab_nav->push(smp.dtheta, smp.dv);
    if (progress && (k & 0xFFFF) == 0 && !progress(k, n)) throw Cancelled();
    if (!updated) continue;
    const double t = static_cast<double>(k) * dt;
    if (t < coast_at - 0.5 * T) {
      while (gnss.next_time() <= t + 0.5 * T) {
        traj::GnssFix f;
        if (!gnss.next(&f)) continue;
        aid::GnssObservation ob;
        ob.t = f.t;
        ob.position = f.position;
        ob.v_n = f.v_n;
        ob.position_sigma = s.gnss_position_noise;
        ob.velocity_sigma = s.gnss_velocity_noise;
        tracked.gnss(ob);
        if (constant) constant->gnss(ob);
        ++res.fixes;
      }
    } else {
      // The coast: no fixes. The filters know the ship is at sea level within its heave (as the
      // at-sea study's outage); the lab's strapdown starts from the filter's state and holds it.
      if (!lab_nav) lab_nav.emplace(tracked.state(), dt, lab_options);
      if (t >= next_vertical - 0.5 * T) {
        tracked.vertical_reference(h_ref, 1.0, 0.1);
        if (constant) constant->vertical_reference(h_ref, 1.0, 0.1);
        next_vertical += 1.0;
      }
    }
    const bool check = t >= next_check - 0.5 * T || k == n;
    const bool out = t >= next_out - 0.5 * T || k == n;
    if (!check && !out) continue;
    const imu::TruthState truth = sim.truth();
    if (check) {
      const NavEpoch e = epoch_against(t, tracked.state(), truth);
      tracked_ratio.add(e.dpos_enu, tracked.sigma());
      if (constant) constant_ratio.add(epoch_against(t, constant->state(), truth).dpos_enu, constant->sigma());
      if (t >= coast_at - 0.5 * T) {
        res.tracked.coast.add(e.dpos_enu, e.dv_n, e.phi);
        if (constant) {
          const NavEpoch c = epoch_against(t, constant->state(), truth);
          res.constant.coast.add(c.dpos_enu, c.dv_n, c.phi);
        }
        if (lab_nav) {
          const NavEpoch l = epoch_against(t, lab_nav->state(), truth);
          res.lab.coast.add(l.dpos_enu, l.dv_n, l.phi);
        }
      }
      next_check += 1.0;
    }
    if (out) series(t, truth);
  }
  res.samples = n;
  res.tracked.max_error_to_sigma = tracked_ratio.max;
  res.tracked.rms_error_to_sigma = std::sqrt(tracked_ratio.sum2 / std::max<std::int64_t>(1, tracked_ratio.n));
  res.constant.max_error_to_sigma = constant_ratio.max;
  res.constant.rms_error_to_sigma = std::sqrt(constant_ratio.sum2 / std::max<std::int64_t>(1, constant_ratio.n));
  return res;
}

}  // namespace rinskit::pipeline
