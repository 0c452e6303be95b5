#include "rinskit/pipeline/simulated_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/pipeline/log_alignment.hpp"

namespace rinskit::pipeline {
namespace {
constexpr const char* kWhere = "run options";
}

std::int64_t samples_in(const char* field, double interval, double rate) {
  const double ratio = interval * rate;
  if (!(interval > 0) || !std::isfinite(ratio) || std::round(ratio) < 1 ||
      std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    throw io::InputError(kWhere, 0, field,
                         fmt::format("must be a whole number of samples at {} Hz, got {} s ({} Hz)", rate, interval,
                                     interval > 0 ? 1.0 / interval : 0.0));
  return static_cast<std::int64_t>(std::round(ratio));
}

SimulatedRunResult run_simulation(const io::ResolvedRun& run, const SimulatedRunOptions& o, const EpochSink& sink,
                                  const ProgressFn& progress) {
  const io::RunConfig& cfg = run.config;
  const double dt = run.simulator.dt;
  const std::int64_t out_every = samples_in("output_interval", o.output_interval, cfg.rate);
  const std::int64_t check_every = samples_in("check_interval", o.check_interval, cfg.rate);
  if (o.samples_per_update < 1 || o.samples_per_update > 4)
    throw io::InputError(kWhere, 0, "samples_per_update", "expected 1 to 4");
  const bool align = cfg.init == "align";
  const std::int64_t n_align = align ? std::llround(o.align_time / dt) : 0;
  const std::int64_t n_coarse = align ? std::llround(o.coarse_time / dt) : 0;
  if (align && (n_coarse < 1 || n_coarse > n_align))
    throw io::InputError(kWhere, 0, "coarse_time", "must be > 0 and no longer than the alignment");
  if (n_align >= run.samples)
    throw io::InputError(kWhere, 0, "align_time", "the alignment takes the whole run: lengthen the duration");

  if (run.trajectory && align)
    throw io::InputError(kWhere, 0, "init",
                         "alignment on a moving base (a trajectory) is not supported: use --init truth");
  const imu::RinsScenario scenario = run.scenario();
  imu::ImuSimulator sim(scenario, run.errors, run.simulator);
  std::optional<imu::Compensator> comp;
  if (o.calibration) {
    try {
      comp.emplace(*o.calibration, dt);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(kWhere, 0, "calibration", e.what());
    }
  }
  // The next simulated sample, as the navigation system sees it.
  auto next = [&](imu::ImuSample* x) {
    sim.next(x);
    if (comp) comp->apply(x);
  };
  imu::ImuSample s;
  SimulatedRunResult res;
  res.samples = run.samples;
  res.check_rate = cfg.rate / static_cast<double>(check_every);

  // 1. Initial state: the truth, or alignment over the first n_align samples.
  nav::NavState init;
  const earth::Geodetic site = cfg.base.position;
  if (!align) {
    const imu::TruthState t0 = scenario.at(run.simulator.t0);
    init.q_n_p = m2q(t0.C_n_p);
    init.v_n = t0.v_n;
    init.pos = t0.position;  // the site, unless the base moves
  } else {
    const rotation::TurntableMotion& tt = scenario.turntable();
    nav::CoarseAligner ca;
    std::vector<imu::ImuSample> first;
    first.reserve(static_cast<size_t>(n_coarse));
    Mat3 C_b_p_prev = tt.at(run.simulator.t0).C_b_p;
    const Mat3 C_b_p_start = C_b_p_prev;
    while (ca.count() < n_coarse) {
      next(&s);
      const Mat3 C_b_p = tt.C_b_p(s.inner, s.outer);
      ca.push_turning(s.dtheta, s.dv, C_b_p_prev, C_b_p);
      C_b_p_prev = C_b_p;
      first.push_back(s);
    }
    // Coarse C_n_b, then the fine filter replays the window from its start.
    const Mat3 C_n_b = ca.C_n_p(site.lat, dt, Mat3::Identity());
    nav::FineAlignmentOptions fo;
    fo.samples_per_update = o.samples_per_update;
    nav::FineAligner fa(C_n_b * C_b_p_start, site, dt, fo);
    for (const auto& x : first) fa.push(x.dtheta, x.dv);
    while (sim.count() < n_align) {
      next(&s);
      fa.push(s.dtheta, s.dv);
      if (progress && (sim.count() & 0xFFFF) == 0 && !progress(sim.count(), run.samples)) throw Cancelled();
    }
    const Mat3 C_b_p_now = tt.C_b_p(s.inner, s.outer);
    RunAlignment ra;
    ra.result = fa.result(C_b_p_now);
    ra.duration = static_cast<double>(n_align) * dt;
    const imu::TruthState tr = sim.truth();
    init.q_n_p = ra.result.q_n_p;
    init.v_n = Vec3::Zero();
    init.pos = site;
    init.index = 0;
    ra.phi = nav::misalignment(q2m(ra.result.q_n_p), tr.C_n_p);
    ra.error = alignment_error(ra.result, tr.C_n_b);
    res.alignment = ra;
  }

  // 2. Navigation from the end of the alignment to the end of the run.
  nav::StrapdownOptions so;
  so.samples_per_update = o.samples_per_update;
  // On a moving base the height changes (climbs, heave): the vertical channel runs free, and
  // its Earth terms are recomputed every update: the default refresh (0.6 m of latitude) is an
  // economy for a fixed base that costs ~1e-3″ and ~1 cm an hour moving (docs/trajectories.md).
  if (run.trajectory) {
    so.vertical = nav::VerticalChannel::kFree;
    so.earth_refresh_angle = 0.0;
    so.earth_refresh_height = 0.0;
  }
  nav::Strapdown sd(init, dt, so);
  const std::int64_t k0 = sim.count();
  auto record = [&](bool to_sink) {
    const NavEpoch e = epoch_against(sim.time(), sd.state(), sim.truth());
    res.stats.add(e.dpos_enu, e.dv_n, e.phi);
    if (to_sink && sink) sink(e);
  };
  record(true);
  for (std::int64_t k = k0 + 1; k <= run.samples; ++k) {
    next(&s);
    const bool updated = sd.push(s);
    const std::int64_t j = k - k0;
    if (updated && (j % check_every == 0 || k == run.samples)) record(j % out_every == 0);
    if (progress && (k & 0xFFFF) == 0 && !progress(k, run.samples)) throw Cancelled();
  }
  res.duration = static_cast<double>(run.samples - k0) * dt;
  return res;
}

}  // namespace rinskit::pipeline
