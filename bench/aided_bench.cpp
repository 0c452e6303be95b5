// Aided navigation's cost per IMU sample (aid/aided_navigator.hpp), against the pure strapdown
// (nav::Strapdown) of the same record measured in the same process:
//  - BM_Strapdown: nav::Strapdown on the raw increments, the baseline;
//  - BM_AidedInertial: AidedNavigator with filter = false (compensation, strapdown, the filter
//    window's sums and its linearisation point once per second, no filter);
//  - BM_Aided15, BM_Aided30: the filter with 15 states (default) and 30 (sensor_matrices), one
//    GNSS position + velocity fix per 100 samples (1 Hz), so one time update and two 3-row
//    measurement updates (and two feedbacks) per epoch;
//  - BM_Aided15Smoother, BM_Aided30Smoother: the same with record_for_smoother, a forward run of
//    kSmootherSeconds, then the RTS backward pass (smooth()) timed alone.
// The record: one whole period of the fan48 scheme (Table 7 errors and Table 6 noise) on a static
// base at 34° N, 100 Hz, simulated once and replayed cyclically. The scheme's net gimbal rotation
// over a period is zero, so the replay is seamless (the IMU is back where it started); the GNSS fix
// is the true (fixed) site, at rest, 1 m and 0.05 m/s, gate 0: the cost is measured, not the
// accuracy, but the filter sees consistent data and stays numerically sane for days.
//
// Counters (CPU time of the process, so another process on a shared core disturbs them less):
//   ns_per_sample       CPU ns per IMU sample of the timed loop (the navigator runs for as long as
//                       the benchmark lasts: hours of record, the filter long converged);
//   strapdown_ns, pass_ns, inertial_ns
//                       nav::Strapdown, this navigator, and the navigator without the filter, per
//                       sample, each on one pass over the whole buffer from its start: three
//                       rounds of the three, interleaved, in the same benchmark function just
//                       before the timed loop, the best of each. Both sides of the ratio are
//                       measured the same way a few ms apart, so a load that comes and goes on
//                       the shared machine reaches both alike (a static measured once at start-up
//                       would see another load; the timed loop's mean against a minimum would
//                       overstate the ratio);
//   ratio_to_strapdown  pass_ns / strapdown_ns;
//   filter_us_per_epoch (pass_ns − inertial_ns)·100 / 1000: what the filter adds per 1 s epoch;
//   epoch_us            the epoch measured directly in the timed loop (steady clock around the
//                       push that closes the epoch and its gnss(); wall time of ~20 µs intervals);
//   three_days_s        ns_per_sample × 25.92e6 samples (3 days at 100 Hz) / 1e9.
// Smoother counters: bytes_per_epoch, smooth_us_per_epoch (the backward pass), three_days_GB and
// smooth_three_days_s (both extrapolated to 259 200 epochs), forward ns_per_sample and its ratio.
// Breakdown (where an epoch's time goes): BM_FilterPredict/<n> and BM_FilterUpdateGnssPos/<n>, the
// filter's two steps alone; BM_Series9x9Library against BM_Series9x9Powers, the 9×9 series of one
// predict as written and by shared powers (a proposed fix); BM_StrapdownCompensated, the strapdown
// with the navigator's compensation in front. Results: bench/README.md, "Aided navigation".
//   build/bench/aided_bench --benchmark_min_time=0.5   (benchmark 1.7: a plain number of seconds)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <vector>

#include "rinskit/aid/aided_navigator.hpp"
#include "rinskit/imu/compensation.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/nav/strapdown.hpp"

namespace {
using namespace rinskit;

constexpr double kDt = 0.01;
constexpr int kSamplesPerFix = 100;          // 1 Hz GNSS at 100 Hz
constexpr double kThreeDaysSamples = 25.92e6;  // 3 days at 100 Hz
constexpr double kThreeDaysEpochs = 259200.0;
constexpr double kSmootherSeconds = 1800.0;  // forward run of the smoother benchmarks

double cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

// One period of fan48 on a static base, simulated once.
struct Record {
  std::vector<Vec3> dth, dv;
  std::vector<Mat3> C_b_p;
  nav::NavState s0;
  Mat3 C_b_p0 = Mat3::Identity();
  earth::Geodetic site;
  std::size_t size() const { return dth.size(); }
};

const Record& record() {
  static const Record r = [] {
    Record rec;
    imu::BaseMotion base;
    base.position = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 380.0};
    const imu::RinsScenario sc(base, io::load_scheme("fan48"));
    imu::SimulatorOptions so;
    so.dt = kDt;
    so.seed = 7;
    imu::ImuSimulator sim(sc, io::load_error_model("fan2021-table7"), so);
    const double period = sc.turntable().period();
    const auto n = static_cast<std::size_t>(std::lround(period / kDt));
    const imu::TruthState t0 = sc.at(0.0);
    rec.s0.q_n_p = m2q(t0.C_n_p);
    rec.s0.v_n = t0.v_n;
    rec.s0.pos = t0.position;
    rec.C_b_p0 = t0.C_b_p;
    rec.site = t0.position;
    rec.dth.reserve(n);
    rec.dv.reserve(n);
    rec.C_b_p.reserve(n);
    imu::ImuSample s;
    for (std::size_t k = 0; k < n; ++k) {
      sim.next(&s);
      rec.dth.push_back(s.dtheta);
      rec.dv.push_back(s.dv);
      rec.C_b_p.push_back(sim.truth().C_b_p);
    }
    std::fprintf(stderr,
                 "record: fan48 period %.2f s = %zu samples (net gimbal turn per period %.3g, %.3g rad), "
                 "%.1f MB replayed cyclically\n",
                 period, n, sc.turntable().net_inner(), sc.turntable().net_outer(),
                 static_cast<double>(n) * (2 * sizeof(Vec3) + sizeof(Mat3)) / 1e6);
    return rec;
  }();
  return r;
}

aid::AidedOptions options(bool filter, bool thirty, bool smoother) {
  aid::AidedOptions o;
  o.filter = filter;
  o.states.sensor_matrices = thirty;
  o.record_for_smoother = smoother;
  o.gate = 0.0;
  // Table 6 / 7 noise: ARW 0.002 deg/√h, VRW 5 µg/√Hz; slow bias random walks.
  o.noise.gyro_arw = 0.002 * units::deg / 60.0;
  o.noise.accel_vrw = 5e-6 * 9.80665;
  o.noise.gyro_bias_rw = 1e-12;
  o.noise.accel_bias_rw = 1e-8;
  return o;
}

aid::GnssObservation fix_of(const Record& r) {
  aid::GnssObservation g;
  g.position = r.site;
  g.v_n = Vec3::Zero();
  g.position_sigma = 1.0;
  g.velocity_sigma = 0.05;
  return g;
}

// One pass over the whole buffer (960 s) from the record's start, CPU ns per sample.
double strapdown_pass_ns(const Record& r) {
  nav::Strapdown sd(r.s0, kDt, aid::AidedOptions{}.strapdown);
  const double c0 = cpu_ns();
  for (std::size_t i = 0; i < r.size(); ++i) sd.push(r.dth[i], r.dv[i]);
  benchmark::DoNotOptimize(sd.state());
  return (cpu_ns() - c0) / static_cast<double>(r.size());
}

double aided_pass_ns(const Record& r, const aid::AidedOptions& o, bool gnss) {
  aid::GnssObservation g = fix_of(r);
  const double c0 = cpu_ns();
  aid::AidedNavigator nav(r.s0, 0.0, kDt, r.C_b_p0, o);
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (nav.push(r.dth[i], r.dv[i], r.C_b_p[i]) && gnss && (i + 1) % kSamplesPerFix == 0) {
      g.t = nav.time();
      nav.gnss(g);
    }
  }
  benchmark::DoNotOptimize(nav.state());
  return (cpu_ns() - c0) / static_cast<double>(r.size());
}

// The baseline and the ratio: three rounds of {strapdown pass, aided pass, (inertial pass)}
// interleaved, the best of each. Both sides are measured the same way (the minimum, on the same
// buffer, in the same function, a few ms apart), so a load that comes and goes on the shared
// machine reaches both alike; a static measured once at start-up would see another load.
struct Baseline {
  double strapdown = 1e300, aided = 1e300, inertial = 1e300;
};
Baseline interleaved(const Record& r, const aid::AidedOptions& o, bool gnss) {
  Baseline b;
  for (int rep = 0; rep < 3; ++rep) {
    b.strapdown = std::min(b.strapdown, strapdown_pass_ns(r));
    b.aided = std::min(b.aided, aided_pass_ns(r, o, gnss));
    if (gnss) b.inertial = std::min(b.inertial, aided_pass_ns(r, options(false, false, false), false));
  }
  return b;
}

void BM_Strapdown(benchmark::State& st) {
  const Record& r = record();
  nav::Strapdown sd(r.s0, kDt, aid::AidedOptions{}.strapdown);
  std::size_t i = 0;
  const double c0 = cpu_ns();
  for (auto _ : st) {
    sd.push(r.dth[i], r.dv[i]);
    if (++i == r.size()) i = 0;
  }
  const double ns = (cpu_ns() - c0) / static_cast<double>(st.iterations());
  benchmark::DoNotOptimize(sd.state());
  st.counters["ns_per_sample"] = ns;
  st.counters["three_days_s"] = ns * kThreeDaysSamples / 1e9;
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Strapdown);

// The navigator per sample, with (gnss) a fix after every 100th sample.
void run_aided(benchmark::State& st, const aid::AidedOptions& o, bool gnss) {
  const Record& r = record();
  aid::GnssObservation g = fix_of(r);
  try {
    const Baseline b = interleaved(r, o, gnss);
    aid::AidedNavigator nav(r.s0, 0.0, kDt, r.C_b_p0, o);
    std::size_t i = 0;
    int k = 0;
    double epoch_ns = 0.0;
    std::int64_t epochs = 0;
    const double c0 = cpu_ns();
    for (auto _ : st) {
      if (gnss && ++k == kSamplesPerFix) {
        k = 0;
        const auto w0 = std::chrono::steady_clock::now();
        if (nav.push(r.dth[i], r.dv[i], r.C_b_p[i])) {
          g.t = nav.time();
          nav.gnss(g);
        }
        epoch_ns += static_cast<double>(
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - w0).count());
        ++epochs;
      } else {
        nav.push(r.dth[i], r.dv[i], r.C_b_p[i]);
      }
      if (++i == r.size()) i = 0;
    }
    const double ns = (cpu_ns() - c0) / static_cast<double>(st.iterations());
    benchmark::DoNotOptimize(nav.state());
    st.counters["ns_per_sample"] = ns;
    st.counters["strapdown_ns"] = b.strapdown;
    st.counters["pass_ns"] = b.aided;
    st.counters["ratio_to_strapdown"] = b.aided / b.strapdown;
    st.counters["three_days_s"] = ns * kThreeDaysSamples / 1e9;
    if (gnss) {
      st.counters["inertial_ns"] = b.inertial;
      st.counters["filter_us_per_epoch"] = (b.aided - b.inertial) * kSamplesPerFix / 1e3;
      if (epochs > 0) st.counters["epoch_us"] = epoch_ns / static_cast<double>(epochs) / 1e3;
      st.counters["updates"] = static_cast<double>(nav.updates());
      // Sanity, not accuracy: the navigator's distance from the (true) fixed site at the end [m].
      st.counters["pos_err_m"] = nav::position_error_enu(nav.state().pos, r.site).norm();
    }
    st.SetItemsProcessed(st.iterations());
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
  }
}

void BM_AidedInertial(benchmark::State& st) { run_aided(st, options(false, false, false), false); }
BENCHMARK(BM_AidedInertial);
void BM_Aided15(benchmark::State& st) { run_aided(st, options(true, false, false), true); }
BENCHMARK(BM_Aided15);
void BM_Aided30(benchmark::State& st) { run_aided(st, options(true, true, false), true); }
BENCHMARK(BM_Aided30);

// Forward run of kSmootherSeconds with records, then the backward pass; best of the iterations.
void run_smoother(benchmark::State& st, bool thirty) {
  const Record& r = record();
  double sd_ns = 1e300;
  for (int rep = 0; rep < 3; ++rep) sd_ns = std::min(sd_ns, strapdown_pass_ns(r));
  const aid::GnssObservation g0 = fix_of(r);
  const auto n = static_cast<std::size_t>(std::lround(kSmootherSeconds / kDt));
  double best_fwd = 1e300, best_smooth = 1e300;
  std::size_t bytes = 0, epochs = 0;
  try {
    for (auto _ : st) {
      aid::AidedNavigator nav(r.s0, 0.0, kDt, r.C_b_p0, options(true, thirty, true));
      aid::GnssObservation g = g0;
      std::size_t i = 0;
      int k = 0;
      const double c0 = cpu_ns();
      for (std::size_t s = 0; s < n; ++s) {
        const bool done = nav.push(r.dth[i], r.dv[i], r.C_b_p[i]);
        if (++k == kSamplesPerFix) {
          k = 0;
          if (done) {
            g.t = nav.time();
            nav.gnss(g);
          }
        }
        if (++i == r.size()) i = 0;
      }
      const double c1 = cpu_ns();
      const std::vector<aid::SmoothedEpoch> out = nav.smooth();
      const double c2 = cpu_ns();
      benchmark::DoNotOptimize(out.data());
      bytes = nav.bytes_per_epoch();
      epochs = nav.recorded_epochs();
      best_fwd = std::min(best_fwd, (c1 - c0) / static_cast<double>(n));
      best_smooth = std::min(best_smooth, (c2 - c1) / static_cast<double>(epochs));
    }
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return;
  }
  st.counters["ns_per_sample"] = best_fwd;
  st.counters["ratio_to_strapdown"] = best_fwd / sd_ns;
  st.counters["three_days_s"] = best_fwd * kThreeDaysSamples / 1e9;
  st.counters["bytes_per_epoch"] = static_cast<double>(bytes);
  st.counters["epochs"] = static_cast<double>(epochs);
  st.counters["three_days_GB"] = static_cast<double>(bytes) * kThreeDaysEpochs / 1e9;
  st.counters["smooth_us_per_epoch"] = best_smooth / 1e3;
  st.counters["smooth_three_days_s"] = best_smooth * kThreeDaysEpochs / 1e9;
}

void BM_Aided15Smoother(benchmark::State& st) { run_smoother(st, false); }
BENCHMARK(BM_Aided15Smoother)->Iterations(3)->Unit(benchmark::kMillisecond);
void BM_Aided30Smoother(benchmark::State& st) { run_smoother(st, true); }
BENCHMARK(BM_Aided30Smoother)->Iterations(3)->Unit(benchmark::kMillisecond);


// ---- Where the epoch's time goes ----------------------------------------------------------
// The filter's two steps alone, on a 34° N static point (P restarts from P0 every 64 calls, so
// neither a growing nor a collapsing covariance changes the work; the copy is in the time).
aid::AidedFilter make_filter(bool thirty) {
  const aid::AidedLayout L(aid::AidedStates{thirty, false});
  filter::LayoutVec d = filter::LayoutVec::Constant(L.size(), 1e-4);
  return aid::AidedFilter(L, options(true, thirty, false).noise, filter::LayoutMat(d.cwiseAbs2().asDiagonal()));
}
filter::LinearizationPoint static_point() {
  filter::LinearizationPoint p;
  p.lat = 34.0 * units::deg;
  p.h = 380.0;
  p.w_ip_p = Vec3(0.0, 6.0e-5, 4.1e-5);
  p.f_ip_p = Vec3(0.0, 0.0, 9.79);
  aid::set_gravity_gradient(&p);
  return p;
}

void BM_FilterPredict(benchmark::State& st) {
  const aid::AidedFilter start = make_filter(st.range(0) == 30);
  aid::AidedFilter kf = start;
  const filter::LinearizationPoint p = static_point();
  int k = 0;
  for (auto _ : st) {
    if (++k == 64) {
      k = 0;
      kf = start;
    }
    kf.predict(p, 1.0);
    benchmark::DoNotOptimize(kf.P().data());
  }
  st.counters["us_per_call"] = benchmark::Counter(static_cast<double>(st.iterations()) * 1e-6,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterPredict)->Arg(15)->Arg(30);

void BM_FilterUpdateGnssPos(benchmark::State& st) {
  const aid::AidedFilter start = make_filter(st.range(0) == 30);
  aid::AidedFilter kf = start;
  const double lat = 34.0 * units::deg;
  const aid::AidedMeasurement m =
      aid::gnss_position(start.layout(), lat, 380.0, Vec3::Zero(), Vec3(0.3, -0.2, 0.1), 1.0);
  int k = 0;
  for (auto _ : st) {
    if (++k == 64) {
      k = 0;
      kf = start;
    }
    benchmark::DoNotOptimize(kf.update(m));
  }
  st.counters["us_per_call"] = benchmark::Counter(static_cast<double>(st.iterations()) * 1e-6,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FilterUpdateGnssPos)->Arg(15)->Arg(30);

// The 9×9 series of AidedFilter::predict's nav_rows, as often as one predict needs it (at T and
// at the three Gauss–Legendre nodes: Φ_nn and Ψ to the sixth power, 11 products of 9×9 each, 44
// in all), as the library writes it; and the proposed fix: the powers A², …, A⁶ once (5
// products), then Φ_nn(s) = Σ Aᵏsᵏ/k! and Ψ(s)/s = Σ Aᵏsᵏ/(k+1)! at each s as sums of scaled
// matrices (the same polynomials, rounded differently at the 1e-16 level).
using NavMat = Eigen::Matrix<double, 9, 9>;
NavMat ann() {
  NavMat A = NavMat::Zero();
  A.block<3, 3>(0, 0) = -skew(Vec3(0.0, 6.0e-5, 4.1e-5));
  A.block<3, 3>(3, 0) = skew(Vec3(0.0, 0.0, 9.79));
  A.block<3, 3>(6, 3) = Mat3::Identity() * 1.6e-7;
  A(5, 8) = 3.1e-6;
  return A;
}
constexpr std::array<double, 4> kNodes{1.0, 0.5 - 0.5 * 0.7745966692414834, 0.5, 0.5 + 0.5 * 0.7745966692414834};
void BM_Series9x9Library(benchmark::State& st) {
  const NavMat A = ann();
  for (auto _ : st) {
    for (double s : kNodes) {
      const NavMat As = A * s;
      NavMat phi = NavMat::Identity() + As / 6.0;
      for (int k = 5; k >= 1; --k) phi = NavMat::Identity() + As * phi / static_cast<double>(k);
      NavMat psi = NavMat::Identity() + As / 7.0;
      for (int k = 6; k >= 2; --k) psi = NavMat::Identity() + As * psi / static_cast<double>(k);
      benchmark::DoNotOptimize(phi.data());
      benchmark::DoNotOptimize(psi.data());
      benchmark::ClobberMemory();
    }
  }
}
BENCHMARK(BM_Series9x9Library);
void BM_Series9x9Powers(benchmark::State& st) {
  const NavMat A = ann();
  std::array<NavMat, 7> Ak;
  for (auto _ : st) {
    Ak[0].setIdentity();
    Ak[1] = A;
    for (int k = 2; k <= 6; ++k) Ak[static_cast<std::size_t>(k)].noalias() = Ak[static_cast<std::size_t>(k - 1)] * A;
    for (double s : kNodes) {
      NavMat phi = Ak[0], psi = Ak[0];
      double sk = 1.0, fact = 1.0;
      for (int k = 1; k <= 6; ++k) {
        sk *= s;
        fact *= k;
        phi += (sk / fact) * Ak[static_cast<std::size_t>(k)];
        psi += (sk / (fact * (k + 1))) * Ak[static_cast<std::size_t>(k)];
      }
      benchmark::DoNotOptimize(phi.data());
      benchmark::DoNotOptimize(psi.data());
      benchmark::ClobberMemory();
    }
  }
}
BENCHMARK(BM_Series9x9Powers);

// The per-sample extras of the navigator over the strapdown, one at a time: the compensation
// (a perfect-IMU Compensator, as the navigator's before its first feedback), and the two
// quaternion-to-DCM conversions plus the body attitude the navigator computes per update.
void BM_StrapdownCompensated(benchmark::State& st) {
  const Record& r = record();
  nav::Strapdown sd(r.s0, kDt, aid::AidedOptions{}.strapdown);
  imu::Compensator comp(imu::perfect_imu(), kDt);
  std::size_t i = 0;
  for (auto _ : st) {
    Vec3 th = r.dth[i], v = r.dv[i];
    comp.apply(&th, &v);
    sd.push(th, v);
    if (++i == r.size()) i = 0;
  }
  benchmark::DoNotOptimize(sd.state());
}
BENCHMARK(BM_StrapdownCompensated);
}  // namespace
