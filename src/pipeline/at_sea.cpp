#include "rinskit/pipeline/at_sea.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "rinskit/aid/aided_navigator.hpp"
#include "rinskit/calib/calibration.hpp"
#include "rinskit/imu/noise.hpp"
#include "rinskit/imu/scenario.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/turntable_motion.hpp"
#include "rinskit/traj/gnss.hpp"

namespace rinskit::pipeline {

const char* at_sea_mode_name(AtSeaMode m) {
  switch (m) {
    case AtSeaMode::kInertial: return "inertial";
    case AtSeaMode::kDamped: return "damped";
    case AtSeaMode::kGnss: return "gnss";
  }
  return "?";
}

bool parse_at_sea_mode(const std::string& name, AtSeaMode* out) {
  for (AtSeaMode m : {AtSeaMode::kInertial, AtSeaMode::kDamped, AtSeaMode::kGnss})
    if (name == at_sea_mode_name(m)) {
      *out = m;
      return true;
    }
  return false;
}

const char* at_sea_base_name(AtSeaBase b) {
  switch (b) {
    case AtSeaBase::kVoyage: return "voyage";
    case AtSeaBase::kStatic: return "static";
    case AtSeaBase::kMoored: return "moored";
  }
  return "?";
}

bool parse_at_sea_base(const std::string& name, AtSeaBase* out) {
  for (AtSeaBase b : {AtSeaBase::kVoyage, AtSeaBase::kStatic, AtSeaBase::kMoored})
    if (name == at_sea_base_name(b)) {
      *out = b;
      return true;
    }
  return false;
}

void AtSeaOptions::validate() const {
  auto bad = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("at sea: {} {}", field, why));
  };
  if (!(rate > 0) || !std::isfinite(rate)) bad("rate", "must be positive");
  if (!(duration > 0) || !std::isfinite(duration)) bad("duration", "must be positive");
  if (modes.empty()) bad("modes", "must name at least one mode");
  for (std::size_t i = 0; i < modes.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (modes[i] == modes[k]) bad("modes", fmt::format("names {} twice", at_sea_mode_name(modes[i])));
  if (base != AtSeaBase::kVoyage) {
    if (modes.size() != 1 || modes[0] != AtSeaMode::kInertial)
      bad("modes", fmt::format("on a {} base must be [inertial] (no fixes, no log)", at_sea_base_name(base)));
    if (heading_isolation) bad("heading_isolation", "is for the voyage only (a fixed base does not turn)");
  }
  if (!(gnss_rate > 0)) bad("gnss_rate", "must be positive");
  if (!(gnss_position_noise > 0) || !(gnss_velocity_noise > 0)) bad("gnss noise", "must be positive");
  if (!(outage_start >= 0) || !(outage_length >= 0)) bad("outage", "start and length must be >= 0");
  if (!(vertical_reference_height > 0) || !(vertical_reference_velocity > 0))
    bad("vertical reference", "1σ must be positive");
  if (!(velocity_log_noise > 0)) bad("velocity_log_noise", "must be positive");
  if (!(damping_ratio > 0) || damping_ratio > 2) bad("damping_ratio", "must be in (0, 2]");
  if (!lever_arm_b.allFinite()) bad("lever_arm", "must be finite");
  const double n = series_interval * rate;
  if (!(series_interval > 0) || std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
    bad("series_interval", "must be a whole number of samples at the rate");
  if (samples_per_update < 1 || samples_per_update > 4) bad("samples_per_update", "must be 1 to 4");
}

namespace {

imu::Sway sway_of(const std::vector<traj::Sinusoid>& channel) {
  imu::Sway s;
  if (channel.empty()) return s;
  s.amplitude = channel[0].amplitude;
  s.period = channel[0].period;
  s.phase = channel[0].phase;
  return s;
}

double max_abs(const Vec3& v) { return v.cwiseAbs().maxCoeff(); }

}  // namespace

AtSeaResult run_at_sea(const AtSeaOptions& o, const ProgressFn& progress) {
  o.validate();
  const std::shared_ptr<const traj::Trajectory> tr = io::load_trajectory(o.trajectory);
  if (o.duration > tr->duration() + 1e-6)
    throw std::invalid_argument(fmt::format("at sea: duration {} s is longer than the trajectory {} ({} s)",
                                            o.duration, tr->spec().name, tr->duration()));
  rotation::Scheme scheme = o.scheme;
  scheme.turntable.heading_isolation = o.heading_isolation;
  std::unique_ptr<imu::RinsScenario> sc;
  if (o.base == AtSeaBase::kVoyage) {
    sc = std::make_unique<imu::RinsScenario>(tr, scheme);
  } else {
    imu::BaseMotion b;
    b.position = tr->spec().start.position;
    b.heading = tr->spec().start.heading;
    if (o.base == AtSeaBase::kMoored) {
      const traj::SeaState& sea = tr->spec().sea;
      b.sway_roll = sway_of(sea.roll);
      b.sway_pitch = sway_of(sea.pitch);
      b.sway_heading = sway_of(sea.heading);
    }
    sc = std::make_unique<imu::RinsScenario>(b, scheme);
  }
  imu::SimulatorOptions so;
  so.dt = 1.0 / o.rate;
  so.seed = o.seed;
  so.noise = o.noise;
  imu::ImuSimulator sim(*sc, o.errors, so);
  const imu::TruthState t0 = sc->at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n;
  s0.pos = t0.position;

  AtSeaResult res;
  res.trajectory = tr->spec().name;
  res.scheme_period = sc->turntable().period();
  const calib::FilterNoise noise = calib::filter_noise_of(o.errors);
  std::vector<std::unique_ptr<aid::AidedNavigator>> navs;
  int gnss_index = -1, damped_index = -1;
  for (AtSeaMode m : o.modes) {
    aid::AidedOptions a;
    a.filter = m == AtSeaMode::kGnss;
    a.damping = m == AtSeaMode::kDamped;
    a.damping_options.damping_ratio = o.damping_ratio;
    a.noise = noise;
    // From the truth: a few arcseconds of attitude (a prior much wider than the start's error
    // would let the fixes' noise move the unobservable heading), the fixes' position and velocity.
    a.initial.attitude = Vec3(5.0, 5.0, 30.0) * units::arcsec;
    a.initial.position = o.gnss_position_noise;
    a.initial.velocity = o.gnss_velocity_noise;
    a.initial.gyro_bias = std::max(max_abs(o.errors.gyro.bias), 1e-3 * units::deg_per_h);
    a.initial.accel_bias = std::max(max_abs(o.errors.accel.bias), 1.0 * units::ug);
    a.states.sensor_matrices = o.sensor_matrices && m == AtSeaMode::kGnss;
    a.initial.gyro_matrix = std::max(o.errors.gyro.E.cwiseAbs().maxCoeff(), 1.0 * units::ppm);
    a.initial.accel_matrix = std::max(o.errors.accel.K.cwiseAbs().maxCoeff(), 1.0 * units::ppm);
    a.strapdown.samples_per_update = o.samples_per_update;
    a.strapdown.vertical = m == AtSeaMode::kGnss ? nav::VerticalChannel::kFree : nav::VerticalChannel::kHold;
    if (m == AtSeaMode::kGnss) gnss_index = static_cast<int>(navs.size());
    if (m == AtSeaMode::kDamped) damped_index = static_cast<int>(navs.size());
    navs.push_back(std::make_unique<aid::AidedNavigator>(s0, 0.0, so.dt, t0.C_b_p, a));
    AtSeaModeResult mr;
    mr.mode = m;
    res.modes.push_back(mr);
  }
  std::optional<traj::GnssSimulator> gnss;
  const double outage_end = o.outage_start + o.outage_length;
  if (gnss_index >= 0) {
    traj::GnssOptions g;
    g.rate = o.gnss_rate;
    g.position_noise = o.gnss_position_noise;
    g.velocity_noise = o.gnss_velocity_noise;
    g.lever_arm_b = o.lever_arm_b;
    if (o.outage_length > 0) g.outages = {{o.outage_start, outage_end}};
    g.seed = traj::gnss_seed(o.seed);
    gnss.emplace(tr, g);
  }
  imu::Rng log_noise(o.seed ^ 0x6c6f67ULL);
  const double T = so.dt * o.samples_per_update;
  const std::int64_t n = std::llround(o.duration * o.rate);
  res.samples = n;
  double next_log = 0.0, next_check = 1.0, next_series = 0.0;
  double next_period = res.scheme_period;
  const double h_ref = s0.pos.h;
  imu::TruthState truth = t0;

  auto record_series = [&](double t) {
    res.t.push_back(t);
    for (std::size_t i = 0; i < navs.size(); ++i) {
      const NavEpoch e = epoch_against(t, navs[i]->state(), truth);
      AtSeaModeResult& mr = res.modes[i];
      mr.horizontal.push_back(std::hypot(e.dpos_enu.x(), e.dpos_enu.y()));
      mr.heading_error.push_back(e.phi.z());
      if (mr.mode == AtSeaMode::kGnss) mr.sigma_horizontal.push_back(navs[i]->sigma().segment<2>(6).norm());
    }
    next_series += o.series_interval;
  };
  record_series(0.0);

  imu::ImuSample s;
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.next(&s);
    const bool at_update = k % o.samples_per_update == 0;
    const double tk = static_cast<double>(k) * so.dt;
    // The gimbal attitude matters at the sample that completes an update (the navigators keep it):
    // at every update for the GNSS mode (the antenna's lever-arm velocity uses the last three),
    // else only where it is read (the truth costs about a microsecond on a moving base).
    const bool event = tk >= next_check - 0.5 * T || tk >= next_series - 0.5 * T || tk >= next_period - 0.5 * T ||
                       (damped_index >= 0 && tk >= next_log - 0.5 * T) || k == n;
    if (at_update && (gnss_index >= 0 || event)) truth = sim.truth();
    bool updated = false;
    for (auto& nv : navs) updated = nv->push(s.dtheta, s.dv, truth.C_b_p);
    if (progress && (k & 0xFFFF) == 0 && !progress(k, n)) throw Cancelled();
    if (!updated) continue;
    if (!at_update) throw std::logic_error("at sea: a strapdown update off the expected sample");
    const double t = static_cast<double>(k) * so.dt;
    if (gnss && t >= gnss->next_time() - 0.5 * T) {
      traj::GnssFix f;
      aid::AidedNavigator& g = *navs[static_cast<std::size_t>(gnss_index)];
      if (gnss->next(&f)) {
        aid::GnssObservation ob;
        ob.t = f.t;
        ob.position = f.position;
        ob.v_n = f.v_n;
        ob.lever_arm_b = o.lever_arm_b;
        ob.position_sigma = o.gnss_position_noise;
        ob.velocity_sigma = o.gnss_velocity_noise;
        g.gnss(ob);
        ++res.modes[static_cast<std::size_t>(gnss_index)].fixes;
      } else {
        // No fix (the outage): a ship is at sea level, within its heave.
        g.vertical_reference(h_ref, o.vertical_reference_height, o.vertical_reference_velocity);
      }
    }
    if (damped_index >= 0 && t >= next_log - 0.5 * T) {
      const Vec3 v_b = traj::body_velocity(*tr, t);
      Vec3 reading;
      for (int i = 0; i < 3; ++i) reading(i) = v_b(i) + o.velocity_log_noise * log_noise.normal();
      aid::AidedNavigator& d = *navs[static_cast<std::size_t>(damped_index)];
      d.set_reference_velocity(d.velocity_log_in_n(reading));
      next_log += 1.0 / o.gnss_rate;
    }
    const bool period_end = t >= next_period - 0.5 * T;
    if (t >= next_check - 0.5 * T || period_end || k == n) {
      const bool check = t >= next_check - 0.5 * T || k == n;
      for (std::size_t i = 0; i < navs.size(); ++i) {
        const NavEpoch e = epoch_against(t, navs[i]->state(), truth);
        AtSeaModeResult& mr = res.modes[i];
        if (period_end) mr.max_period_end_heading_error = std::max(mr.max_period_end_heading_error, std::abs(e.phi.z()));
        if (!check) continue;
        mr.stats.add(e.dpos_enu, e.dv_n, e.phi);
        mr.max_abs_heading_error = std::max(mr.max_abs_heading_error, std::abs(e.phi.z()));
        mr.final_heading_error = e.phi.z();
        if (mr.mode != AtSeaMode::kGnss) continue;
        const double hz = std::hypot(e.dpos_enu.x(), e.dpos_enu.y());
        const Vec<9> sg = navs[i]->sigma();
        for (int a = 0; a < 2; ++a)
          if (const double ratio = std::abs(e.dpos_enu(a)) / sg(6 + a); ratio > mr.max_error_to_sigma) {
            mr.max_error_to_sigma = ratio;
            mr.max_error_to_sigma_at = t;
          }
        if (o.outage_length > 0) {
          if (t >= o.outage_start - 3600.0 && t < o.outage_start) mr.before_outage_max = std::max(mr.before_outage_max, hz);
          if (t >= o.outage_start && t < outage_end) {
            mr.outage_max = std::max(mr.outage_max, hz);
            mr.outage_end_error = hz;
            mr.outage_end_sigma = sg.segment<2>(6).norm();
          }
          if (t >= outage_end + 600.0) mr.after_outage_max = std::max(mr.after_outage_max, hz);
        }
      }
      if (check) next_check += 1.0;
      if (period_end) next_period += res.scheme_period;
    }
    if (t >= next_series - 0.5 * T) record_series(t);
  }
  return res;
}

Json at_sea_json(const AtSeaOptions& o, const AtSeaResult& r, bool with_series) {
  Json j = document(io::documents::kAtSea);
  j["trajectory"] = r.trajectory;
  j["base"] = at_sea_base_name(o.base);
  j["scheme"] = o.scheme.name;
  j["heading_isolation"] = o.heading_isolation;
  j["errors"] = o.errors.name;
  j["noise"] = o.noise;
  j["seed"] = o.seed;
  j["rate_hz"] = o.rate;
  j["duration_s"] = o.duration;
  j["samples"] = r.samples;
  j["scheme_period_s"] = r.scheme_period;
  Json modes = Json::array();
  bool gnss = false, damped = false;
  for (AtSeaMode m : o.modes) {
    modes.push_back(at_sea_mode_name(m));
    gnss = gnss || m == AtSeaMode::kGnss;
    damped = damped || m == AtSeaMode::kDamped;
  }
  j["modes_run"] = modes;
  j["filter_states"] = o.sensor_matrices ? 30 : 15;
  if (gnss)
    j["gnss"] = {{"rate_hz", o.gnss_rate},
                 {"position_noise_m", o.gnss_position_noise},
                 {"velocity_noise_mps", o.gnss_velocity_noise},
                 {"lever_arm_body_m", {{"x", o.lever_arm_b.x()}, {"y", o.lever_arm_b.y()}, {"z", o.lever_arm_b.z()}}},
                 {"outage_start_s", o.outage_length > 0 ? Json(o.outage_start) : Json(nullptr)},
                 {"outage_end_s", o.outage_length > 0 ? Json(o.outage_start + o.outage_length) : Json(nullptr)},
                 {"vertical_reference_height_sigma_m", o.vertical_reference_height},
                 {"vertical_reference_velocity_sigma_mps", o.vertical_reference_velocity}};
  if (damped)
    j["damping"] = {{"velocity_log_noise_mps", o.velocity_log_noise},
                    {"velocity_log_rate_hz", o.gnss_rate},
                    {"damping_ratio", o.damping_ratio}};
  Json per = Json::object();
  for (const AtSeaModeResult& m : r.modes) {
    Json mj = error_statistics_json(m.stats);
    mj["max_abs_heading_error_arcsec"] = m.max_abs_heading_error / units::arcsec;
    mj["max_period_end_heading_error_arcsec"] = m.max_period_end_heading_error / units::arcsec;
    mj["final_heading_error_arcsec"] = m.final_heading_error / units::arcsec;
    if (m.mode == AtSeaMode::kGnss) {
      mj["fixes"] = m.fixes;
      mj["max_error_to_sigma"] = m.max_error_to_sigma;
      mj["max_error_to_sigma_at_s"] = m.max_error_to_sigma_at;
      if (o.outage_length > 0)
        mj["outage"] = {{"start_s", o.outage_start},
                        {"end_s", o.outage_start + o.outage_length},
                        {"before_max_horizontal_m", m.before_outage_max},
                        {"max_horizontal_m", m.outage_max},
                        {"end_horizontal_m", m.outage_end_error},
                        {"end_sigma_horizontal_m", m.outage_end_sigma},
                        {"after_max_horizontal_m", m.after_outage_max}};
    }
    per[at_sea_mode_name(m.mode)] = mj;
  }
  j["modes"] = per;
  if (with_series) {
    Json s = Json::object();
    s["t_s"] = r.t;
    for (const AtSeaModeResult& m : r.modes) {
      Json c = Json::object();
      c["horizontal_m"] = m.horizontal;
      Json h = Json::array();
      for (double v : m.heading_error) h.push_back(v / units::arcsec);
      c["heading_error_arcsec"] = h;
      if (m.mode == AtSeaMode::kGnss) c["sigma_horizontal_m"] = m.sigma_horizontal;
      s[at_sea_mode_name(m.mode)] = c;
    }
    j["series"] = s;
  }
  return j;
}

}  // namespace rinskit::pipeline
