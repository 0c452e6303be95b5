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

namespace rinskit::pipeline {
namespace {

// The indices of at most max_points epochs of n, evenly strided, the last always kept.
std::vector<std::size_t> thinned(std::size_t n, int max_points) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t m = static_cast<std::size_t>(std::max(2, max_points));
  const std::size_t stride = (n + m - 2) / (m - 1);  // ⌈(n − 1)/(m − 1)⌉ for n > 1
  for (std::size_t k = 0; k < n; k += std::max<std::size_t>(1, stride)) out.push_back(k);
  if (out.back() != n - 1) out.push_back(n - 1);
  return out;
}

// The index of the series epoch nearest to t (the series run from 0 at output_interval).
std::size_t epoch_at(const SeaRecalibrationTrack& tr, double t) {
  std::size_t best = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    if (std::abs(tr.t[k] - t) < std::abs(tr.t[best] - t)) best = k;
  return best;
}

Json track_statistics_json(const SeaRecalibrationTrack& tr, bool filter, bool coasted) {
  Json j = Json::object();
  if (filter) {
    j["max_error_to_sigma"] = tr.max_error_to_sigma;
    j["rms_error_to_sigma"] = tr.rms_error_to_sigma;
  }
  if (!tr.horizontal.empty()) {
    j["final_horizontal_position_error_m"] = tr.horizontal.back();
    double mx = 0.0;
    for (double h : tr.horizontal) mx = std::max(mx, h);
    j["max_horizontal_position_error_m"] = mx;  // over the series' epochs
  }
  j["coast"] = coasted ? error_statistics_json(tr.coast) : Json(nullptr);
  return j;
}

}  // namespace

Json sea_recalibration_json(const SeaRecalibrationSpec& s, const SeaRecalibrationResult& r,
                            const std::string& errors_name, bool with_series, int max_points) {
  const filter::StateLayout& L = r.layout;
  const bool coasted = s.coast_at > 0.0;
  Json j = document(io::documents::kSeaRecalibration);
  j["trajectory"] = s.trajectory ? s.trajectory->spec().name : std::string();
  j["scheme"] = s.scheme.name;
  j["errors"] = errors_name;
  j["noise"] = s.simulator.noise;
  j["seed"] = s.simulator.seed;
  j["rate_hz"] = 1.0 / s.simulator.dt;
  j["change_at_s"] = s.change_at;
  j["coast_at_s"] = coasted ? Json(s.coast_at) : Json(nullptr);
  j["duration_s"] = s.duration;
  j["samples"] = r.samples;
  j["fixes"] = r.fixes;
  j["gnss"] = {{"position_noise_m", s.gnss_position_noise}, {"velocity_noise_mps", s.gnss_velocity_noise}};
  // The random walks that let the tracked filter follow the step, per √h in the states' units.
  j["random_walks"] = {{"gyro_bias_deg_h_per_sqrt_h", s.noise.gyro_bias_rw * 60.0 / units::deg_per_h},
                       {"accel_bias_ug_per_sqrt_h", s.noise.accel_bias_rw * 60.0 / units::ug},
                       {"gyro_matrix_ppm_per_sqrt_h", s.noise.gyro_matrix_rw * 60.0 / units::ppm},
                       {"accel_matrix_ppm_per_sqrt_h", s.noise.accel_matrix_rw * 60.0 / units::ppm}};
  j["prior"] = {{"gyro_bias_deg_h", s.prior_gyro_bias / units::deg_per_h},
                {"accel_bias_ug", s.prior_accel_bias / units::ug},
                {"matrix_ppm", s.prior_matrix / units::ppm}};
  j["with_constant"] = s.with_constant;
  j["tracks"] = {{"tracked", track_statistics_json(r.tracked, true, coasted)},
                 {"constant", s.with_constant ? track_statistics_json(r.constant, true, coasted) : Json(nullptr)},
                 {"lab", coasted ? track_statistics_json(r.lab, false, true) : Json(nullptr)}};

  // Each sensor state at the end, and at the coast's start (the filters' last fixes).
  const std::size_t end = r.tracked.t.empty() ? 0 : r.tracked.t.size() - 1;
  const std::size_t at_coast = coasted ? epoch_at(r.tracked, s.coast_at) : end;
  auto filter_cells = [&](const SeaRecalibrationTrack& tr, std::size_t k, int i, double si, Json* st,
                          const std::string& prefix) {
    if (k >= tr.estimate.size()) return;
    const double x = tr.estimate[k](i), sg = tr.sigma[k](i), e = x - r.truth_after(i);
    (*st)[prefix + "estimate"] = x / si;
    (*st)[prefix + "error"] = e / si;
    (*st)[prefix + "sigma"] = sg / si;
    (*st)[prefix + "error_to_sigma"] = sg > 0.0 ? Json(e / sg) : Json(nullptr);
  };
  Json states = Json::object();
  Json units_of = Json::object();
  int within_3 = 0, n_states = 0;
  for (int i = L.num_nav(); i < L.size(); ++i) {
    const calib::StateUnit u = calib::state_unit(L, i);
    Json st = {{"unit", u.name},
               {"truth_before", r.truth_before(i) / u.si},
               {"truth_after", r.truth_after(i) / u.si},
               {"step", (r.truth_after(i) - r.truth_before(i)) / u.si}};
    filter_cells(r.tracked, end, i, u.si, &st, "tracked_");
    if (s.with_constant) filter_cells(r.constant, end, i, u.si, &st, "constant_");
    if (coasted) {
      filter_cells(r.tracked, at_coast, i, u.si, &st, "coast_start_tracked_");
      if (s.with_constant) filter_cells(r.constant, at_coast, i, u.si, &st, "coast_start_constant_");
    }
    if (st.contains("tracked_error_to_sigma") && st["tracked_error_to_sigma"].is_number()) {
      ++n_states;
      within_3 += std::abs(st["tracked_error_to_sigma"].get<double>()) < 3.0 ? 1 : 0;
    }
    units_of[L.name(i)] = u.name;
    states[L.name(i)] = st;
  }
  j["states"] = states;
  j["tracked_within_3_sigma"] = {{"states", within_3}, {"of", n_states}};
  j["end_s"] = r.tracked.t.empty() ? Json(nullptr) : Json(r.tracked.t[end]);
  j["coast_start_s"] = coasted && !r.tracked.t.empty() ? Json(r.tracked.t[at_coast]) : Json(nullptr);

  if (with_series) {
    auto track_series = [&](const SeaRecalibrationTrack& tr, bool filter, bool with_states) {
      Json t = Json::array(), h = Json::array(), sh = Json::array();
      std::vector<Json> est(static_cast<std::size_t>(L.size()), Json::array()),
          sig(static_cast<std::size_t>(L.size()), Json::array());
      for (std::size_t k : thinned(tr.t.size(), max_points)) {
        t.push_back(tr.t[k]);
        h.push_back(tr.horizontal[k]);
        if (filter && k < tr.sigma_e.size()) sh.push_back(std::hypot(tr.sigma_e[k], tr.sigma_n[k]));
        if (with_states && k < tr.estimate.size())
          for (int i = L.num_nav(); i < L.size(); ++i) {
            const double si = calib::state_unit(L, i).si;
            est[static_cast<std::size_t>(i)].push_back(tr.estimate[k](i) / si);
            sig[static_cast<std::size_t>(i)].push_back(tr.sigma[k](i) / si);
          }
      }
      Json o = {{"t_s", t}, {"horizontal_m", h}};
      if (filter) o["sigma_horizontal_m"] = sh;
      if (with_states) {
        Json e = Json::object(), g = Json::object();
        for (int i = L.num_nav(); i < L.size(); ++i) {
          e[L.name(i)] = est[static_cast<std::size_t>(i)];
          g[L.name(i)] = sig[static_cast<std::size_t>(i)];
        }
        o["estimate"] = e;
        o["sigma"] = g;
      }
      return o;
    };
    Json se = {{"tracked", track_series(r.tracked, true, true)}};
    if (s.with_constant) se["constant"] = track_series(r.constant, true, false);
    if (coasted) se["lab"] = track_series(r.lab, false, false);
    se["units"] = units_of;
    j["series"] = se;
  }
  return j;
}

}  // namespace rinskit::pipeline
