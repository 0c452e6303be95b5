#include "rinskit/pipeline/simulated_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/nav/strapdown_bank.hpp"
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

std::vector<SimulatedRunResult> run_simulation_seeds(const io::ResolvedRun& run, const SimulatedRunOptions& o,
                                                     const std::vector<std::uint64_t>& seeds,
                                                     const SeedEpochSink& sink, const ProgressFn& progress) {
  const io::RunConfig& cfg = run.config;
  const double dt = run.simulator.dt;
  const std::int64_t out_every = samples_in("output_interval", o.output_interval, cfg.rate);
  const std::int64_t check_every = samples_in("check_interval", o.check_interval, cfg.rate);
  if (o.samples_per_update < 1 || o.samples_per_update > 4)
    throw io::InputError(kWhere, 0, "samples_per_update", "expected 1 to 4");
  if (seeds.empty()) throw io::InputError(kWhere, 0, "seeds", "expected at least one seed");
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
  // The truth once per sample for all seeds; each seed's samples are its own simulator's.
  imu::SeedBankSimulator sim(scenario, run.errors, run.simulator, seeds);
  const std::size_t n = seeds.size();
  std::vector<std::optional<imu::Compensator>> comp(n);
  if (o.calibration) {
    try {
      for (auto& c : comp) c.emplace(*o.calibration, dt);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(kWhere, 0, "calibration", e.what());
    }
  }
  // The next simulated sample of every seed, as its navigation system sees it.
  std::vector<imu::ImuSample> s(n);
  auto next = [&] {
    sim.next(s.data());
    for (std::size_t j = 0; j < n; ++j)
      if (comp[j]) comp[j]->apply(&s[j]);
  };
  std::vector<SimulatedRunResult> res(n);
  for (SimulatedRunResult& r : res) {
    r.samples = run.samples;
    r.check_rate = cfg.rate / static_cast<double>(check_every);
  }

  // 1. Initial state: the truth, or alignment over the first n_align samples.
  std::vector<nav::NavState> init(n);
  const earth::Geodetic site = cfg.base.position;
  if (!align) {
    const imu::TruthState t0 = scenario.at(run.simulator.t0);
    for (nav::NavState& x : init) {
      x.q_n_p = m2q(t0.C_n_p);
      x.v_n = t0.v_n;
      x.pos = t0.position;  // the site, unless the base moves
    }
  } else {
    const rotation::TurntableMotion& tt = scenario.turntable();
    std::vector<nav::CoarseAligner> ca(n);
    std::vector<std::vector<imu::ImuSample>> first(n);
    for (auto& f : first) f.reserve(static_cast<size_t>(n_coarse));
    std::vector<Mat3> C_b_p_prev(n, tt.at(run.simulator.t0).C_b_p);
    const Mat3 C_b_p_start = C_b_p_prev[0];
    while (sim.count() < n_coarse) {
      next();
      for (std::size_t j = 0; j < n; ++j) {
        const Mat3 C_b_p = tt.C_b_p(s[j].inner, s[j].outer);
        ca[j].push_turning(s[j].dtheta, s[j].dv, C_b_p_prev[j], C_b_p);
        C_b_p_prev[j] = C_b_p;
        first[j].push_back(s[j]);
      }
    }
    // Coarse C_n_b, then the fine filter replays the window from its start.
    nav::FineAlignmentOptions fo;
    fo.samples_per_update = o.samples_per_update;
    std::vector<nav::FineAligner> fa;
    fa.reserve(n);
    for (std::size_t j = 0; j < n; ++j) {
      const Mat3 C_n_b = ca[j].C_n_p(site.lat, dt, Mat3::Identity());
      fa.emplace_back(C_n_b * C_b_p_start, site, dt, fo);
      for (const auto& x : first[j]) fa[j].push(x.dtheta, x.dv);
      first[j] = {};
    }
    while (sim.count() < n_align) {
      next();
      for (std::size_t j = 0; j < n; ++j) fa[j].push(s[j].dtheta, s[j].dv);
      if (progress && (sim.count() & 0xFFFF) == 0 && !progress(sim.count(), run.samples)) throw Cancelled();
    }
    const imu::TruthState tr = sim.truth();
    for (std::size_t j = 0; j < n; ++j) {
      const Mat3 C_b_p_now = tt.C_b_p(s[j].inner, s[j].outer);
      RunAlignment ra;
      ra.result = fa[j].result(C_b_p_now);
      ra.duration = static_cast<double>(n_align) * dt;
      init[j].q_n_p = ra.result.q_n_p;
      init[j].v_n = Vec3::Zero();
      init[j].pos = site;
      init[j].index = 0;
      ra.phi = nav::misalignment(q2m(ra.result.q_n_p), tr.C_n_p);
      ra.error = alignment_error(ra.result, tr.C_n_b);
      res[j].alignment = ra;
    }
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
  // Several seeds navigate in SIMD lanes, each bit for bit its own nav::Strapdown; one seed is
  // one Strapdown (the lanes would compute a vector's width for it).
  nav::StrapdownBank sd(init, dt, so, n > 1 ? "best" : "scalar");
  const std::int64_t k0 = sim.count();
  // Every seed's errors against the one truth at this sample's end.
  auto record = [&](bool to_sink) {
    const imu::TruthState truth = sim.truth();
    for (std::size_t j = 0; j < n; ++j) {
      const NavEpoch e = epoch_against(sim.time(), sd.state(j), truth);
      res[j].stats.add(e.dpos_enu, e.dv_n, e.phi);
      if (to_sink && sink) sink(j, e);
    }
  };
  record(true);
  for (std::int64_t k = k0 + 1; k <= run.samples; ++k) {
    next();
    const bool updated = sd.push(s.data());  // every seed updates on the same samples
    const std::int64_t j = k - k0;
    if (updated && (j % check_every == 0 || k == run.samples)) record(j % out_every == 0);
    if (progress && (k & 0xFFFF) == 0 && !progress(k, run.samples)) throw Cancelled();
  }
  for (SimulatedRunResult& r : res) r.duration = static_cast<double>(run.samples - k0) * dt;
  return res;
}

SimulatedRunResult run_simulation(const io::ResolvedRun& run, const SimulatedRunOptions& o, const EpochSink& sink,
                                  const ProgressFn& progress) {
  SeedEpochSink each;
  if (sink) each = [&](std::size_t, const NavEpoch& e) { sink(e); };
  return std::move(run_simulation_seeds(run, o, {run.simulator.seed}, each, progress).front());
}

}  // namespace rinskit::pipeline
