#include "rinskit/pipeline/calibration_experiments.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "rinskit/imu/compensation.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace rinskit::pipeline {

void ErrorSeries::add(const NavEpoch& e) {
  t.push_back(e.t);
  horizontal.push_back(std::hypot(e.dpos_enu.x(), e.dpos_enu.y()));
  dv_e.push_back(e.dv_n.x());
  dv_n.push_back(e.dv_n.y());
}

calib::SimulatedRecordSpec record_spec(const io::ResolvedRun& run) {
  calib::SimulatedRecordSpec spec;
  spec.scheme = run.scheme;
  spec.base = run.config.base;
  spec.errors = run.errors;
  spec.simulator = run.simulator;
  spec.duration = run.config.duration;
  return spec;
}

CalibrateNavigateResult calibrate_then_navigate(const calib::SimulatedRecordSpec& record,
                                                const calib::CalibrationOptions& calibration,
                                                const io::ResolvedRun& navigation, const SimulatedRunOptions& options,
                                                const ProgressFn& progress) {
  CalibrateNavigateResult res;
  res.calibration = calib::calibrate(calib::simulated_record(record), calib::simulated_record_info(record), calibration);
  SimulatedRunOptions with = options, without = options;
  with.calibration = res.calibration.calibration;
  without.calibration.reset();
  res.calibrated = run_simulation(navigation, with, [&](const NavEpoch& e) { res.calibrated_series.add(e); }, progress);
  res.uncalibrated =
      run_simulation(navigation, without, [&](const NavEpoch& e) { res.uncalibrated_series.add(e); }, progress);
  return res;
}

namespace {

// The simulated record of the running system from t = 0, with its errors changing at change_at.
class ChangingRecord : public imu::SampleSource {
 public:
  ChangingRecord(const imu::RinsScenario& sc, const RecalibrationSpec& s, std::int64_t first, std::int64_t last)
      : sim_(sc, s.before, s.simulator), after_(s.after), change_(std::llround(s.change_at / s.simulator.dt)),
        first_(first), last_(last) {}
  // Samples first..last (1-based), simulating the ones before without returning them.
  bool next(imu::ImuSample& out) override {
    while (true) {
      if (sim_.count() >= last_) return false;
      if (sim_.count() == change_) sim_.change_errors(after_);
      sim_.next(&out);
      if (sim_.count() >= first_) return true;
    }
  }
  const imu::ImuSimulator& simulator() const { return sim_; }

 private:
  imu::ImuSimulator sim_;
  imu::ImuErrorModel after_;
  std::int64_t change_, first_, last_;
};

// A navigator of the running system: its compensation and its errors against the static truth.
struct System {
  imu::Compensator comp;
  nav::Strapdown sd;
  ErrorSeries* series;
  ErrorStatistics* after;
  void push(imu::ImuSample s) {
    comp.apply(&s);
    sd.push(s);
  }
  void record(double t, const imu::TruthState& tr, bool past_window) {
    const NavEpoch e = epoch_against(t, sd.state(), tr);
    series->add(e);
    if (past_window) after->add(e.dpos_enu, e.dv_n, e.phi);
  }
};

}  // namespace

RecalibrationResult recalibration(const RecalibrationSpec& s, const ProgressFn& progress) {
  const double dt = s.simulator.dt;
  if (!(s.change_at >= 0) || !(s.recalibrate_at >= s.change_at) || !(s.window > 0) ||
      !(s.recalibrate_at + s.window < s.duration) || !(s.output_interval >= dt))
    throw std::invalid_argument(
        "recalibration: expected 0 <= change_at <= recalibrate_at, recalibrate_at + window < duration, "
        "output interval >= dt");
  if (!s.base.is_static()) throw std::invalid_argument("recalibration: the base must be static");
  const imu::RinsScenario sc(s.base, s.scheme);
  const std::int64_t n = std::llround(s.duration / dt);
  const std::int64_t k_recal = std::llround(s.recalibrate_at / dt);
  const std::int64_t k_end = k_recal + std::llround(s.window / dt);
  const std::int64_t out_every = std::max<std::int64_t>(1, std::llround(s.output_interval / dt));
  RecalibrationResult res;

  nav::StrapdownOptions so;  // the navigators hold their height, as a ship's does
  nav::NavState init;
  init.q_n_p = m2q(sc.at(0.0).C_n_p);
  init.pos = s.base.position;
  System a{imu::Compensator(s.initial_calibration, dt), nav::Strapdown(init, dt, so), &res.a, &res.a_after};
  System b{imu::Compensator(s.initial_calibration, dt), nav::Strapdown(init, dt, so), &res.b, &res.b_after};
  std::optional<System> c;

  ChangingRecord rec(sc, s, 1, n);
  imu::ImuSample smp;
  std::int64_t k = 0;
  auto record_all = [&](bool past) {
    const imu::TruthState tr = rec.simulator().truth();
    const double t = rec.simulator().time();
    a.record(t, tr, past);
    b.record(t, tr, past);
    if (c) c->record(t, tr, past);
  };
  record_all(false);
  Mat3 C_recal = Mat3::Identity();
  while (rec.next(smp)) {
    ++k;
    a.push(smp);
    b.push(smp);
    if (c) c->push(smp);
    if (k == k_recal) C_recal = q2m(b.sd.state().q_n_p);
    if (k == k_end) {
      // The re-calibration of the window [recalibrate_at, recalibrate_at + window] of the same
      // running record, from B's attitude at its start: no static start, no stop.
      calib::CalibrationOptions o = s.calibration;
      o.initial_attitude = C_recal;
      o.static_begin = 0.0;
      const std::int64_t first = k_recal + 1, last = k_end;
      const calib::RecordOpener open = [&sc, &s, first, last] {
        return std::make_unique<ChangingRecord>(sc, s, first, last);
      };
      res.recalibration =
          calib::calibrate(open, calib::RecordInfo{"re-calibration window", dt, s.recalibrate_at}, o);
      // B navigates on from the calibration's final state with the new values; C from the same
      // state with the old ones.
      nav::NavState from = res.recalibration.final_state;
      from.index = 0;
      b.comp = imu::Compensator(res.recalibration.calibration, dt);
      b.sd = nav::Strapdown(from, dt, so);
      c.emplace(System{imu::Compensator(s.initial_calibration, dt), nav::Strapdown(from, dt, so), &res.c, &res.c_after});
    }
    if (k % out_every == 0 || k == n) record_all(k > k_end);
    if (progress && (k & 0xFFFF) == 0 && !progress(k, n)) throw Cancelled();
  }
  return res;
}

}  // namespace rinskit::pipeline
