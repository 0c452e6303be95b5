// The aided navigator on simulated vehicles: a perfect IMU stays exact under the filter, the
// filter is consistent (NEES over seeds within its 95% bounds), the smoother is never worse
// than the filter, an outage's error grows and recovers as the 1σ says, a velocity log's scale
// factor is estimated, a zero-velocity update holds a resting IMU, and the classical damping
// decays a Schuler oscillation at the designed rate. Shortened cases (minutes, not days).
#include "rinskit/aid/aided_navigator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "rinskit/imu/noise.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/io/trajectory_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/nav_state.hpp"
#include "rinskit/traj/gnss.hpp"
#include "support/sanitized.hpp"

namespace rinskit::aid {
namespace {
using units::deg;

struct Case {
  std::string trajectory = "harbour";
  std::string scheme = "fan48";
  double seconds = 600.0;
  imu::ImuErrorModel errors = imu::perfect_imu();
  bool noise = false;
  std::uint64_t seed = 1;
  AidedOptions options;
  bool gnss = true;
  traj::GnssOptions gnss_options;
  double gnss_position_sigma = 1.0, gnss_velocity_sigma = 0.05;
  bool velocity_log = false;
  double velocity_log_scale = 0.0;  // the log's true scale error
  double velocity_log_sigma = 0.02;
  bool initial_error = false;  // drawn from the filter's P0
  Vec3 initial_velocity_error = Vec3::Zero();
};

struct Epoch {
  double t = 0.0;
  Vec<9> error = Vec<9>::Zero();  // φ [rad], δv [m/s], δp ENU [m]
  Vec<9> sigma = Vec<9>::Zero();
  Mat<9, 9> P = Mat<9, 9>::Zero();
};

struct Outcome {
  std::vector<Epoch> filtered, smoothed;
  SensorEstimate sensors;
  std::size_t bytes_per_epoch = 0;
};

Vec<9> error_of(const nav::NavState& s, const imu::TruthState& t) {
  Vec<9> e;
  e.segment<3>(0) = nav::misalignment(s.q_n_p.toRotationMatrix(), t.C_n_p);
  e.segment<3>(3) = s.v_n - t.v_n;
  e.segment<3>(6) = nav::position_error_enu(s.pos, t.position);
  return e;
}

Outcome run(const Case& c) {
  const auto tr = io::load_trajectory(c.trajectory);
  const imu::RinsScenario sc(tr, io::load_scheme(c.scheme));
  imu::SimulatorOptions so;
  so.noise = c.noise;
  so.seed = c.seed;
  imu::ImuSimulator sim(sc, c.errors, so);
  const imu::TruthState t0 = sc.at(0.0);
  nav::NavState s0;
  s0.q_n_p = m2q(t0.C_n_p);
  s0.v_n = t0.v_n + c.initial_velocity_error;
  s0.pos = t0.position;
  if (c.initial_error) {
    imu::Rng rng(c.seed ^ 0x1234567ULL);
    const InitialSigmas& is = c.options.initial;
    Vec3 phi, dv, dp;
    for (int i = 0; i < 3; ++i) phi(i) = is.attitude(i) * rng.normal();
    for (int i = 0; i < 3; ++i) dv(i) = is.velocity * rng.normal();
    for (int i = 0; i < 3; ++i) dp(i) = is.position * rng.normal();
    s0.q_n_p = m2q((Mat3::Identity() - skew(phi)) * t0.C_n_p);  // to first order, as the filter
    s0.v_n += dv;
    s0.pos = nav::offset_enu(s0.pos, dp);
  }
  AidedNavigator nav(s0, 0.0, so.dt, t0.C_b_p, c.options);
  std::unique_ptr<traj::GnssSimulator> gnss;
  if (c.gnss) gnss = std::make_unique<traj::GnssSimulator>(tr, c.gnss_options);
  imu::Rng log_noise(c.seed ^ 0x6c6f67ULL);
  double next_log = 1.0;
  Outcome out;
  std::map<long, imu::TruthState> truth;  // at whole seconds (the smoother's epochs)
  imu::ImuSample s;
  const long n = std::lround(c.seconds / so.dt);
  const double T = so.dt * c.options.strapdown.samples_per_update;
  for (long k = 1; k <= n; ++k) {
    sim.next(&s);
    const imu::TruthState tk = sim.truth();
    if (!nav.push(s.dtheta, s.dv, tk.C_b_p)) continue;
    const double t = nav.time();
    if (gnss && t >= gnss->next_time() - 0.5 * T) {
      traj::GnssFix f;
      if (gnss->next(&f)) {
        GnssObservation g;
        g.t = f.t;
        g.position = f.position;
        g.v_n = f.v_n;
        g.lever_arm_b = c.gnss_options.lever_arm_b;
        g.position_sigma = c.gnss_position_sigma;
        g.velocity_sigma = c.gnss_velocity_sigma;
        nav.gnss(g);
      }
    }
    if (c.velocity_log && t >= next_log - 0.5 * T) {
      const Vec3 v_b = traj::body_velocity(*tr, t);
      Vec3 noise;
      for (int i = 0; i < 3; ++i) noise(i) = c.velocity_log_sigma * log_noise.normal();
      const Vec3 reading = (1.0 + c.velocity_log_scale) * v_b + noise;
      if (c.options.filter)
        nav.velocity_log(t, reading, c.velocity_log_sigma);
      else
        nav.set_reference_velocity(nav.velocity_log_in_n(reading));
      next_log += 1.0;
    }
    if (k % 100 == 0) {
      Epoch e;
      e.t = t;
      e.error = error_of(nav.state(), tk);
      e.sigma = nav.sigma();
      e.P = nav.covariance();
      out.filtered.push_back(e);
      truth[std::lround(t)] = tk;
    }
  }
  out.sensors = nav.sensors();
  if (c.options.record_for_smoother) {
    out.bytes_per_epoch = nav.bytes_per_epoch();
    for (const SmoothedEpoch& se : nav.smooth()) {
      const double whole = std::round(se.t);
      if (std::abs(se.t - whole) > 1e-6) continue;
      const auto it = truth.find(std::lround(whole));
      if (it == truth.end()) continue;
      Epoch e;
      e.t = se.t;
      e.error = error_of(se.state, it->second);
      e.sigma = se.sigma;
      out.smoothed.push_back(e);
    }
  }
  return out;
}

double max_horizontal(const std::vector<Epoch>& es, double from = 0.0, double to = 1e300) {
  double m = 0.0;
  for (const Epoch& e : es)
    if (e.t >= from && e.t <= to) m = std::max(m, e.error.segment<2>(6).norm());
  return m;
}

// A perfect IMU with perfect fixes: the filter's corrections stay at the level of the
// strapdown's own error (tests/traj/perfect_imu_test.cpp: millimetres in an hour), so every
// term of the measurements and of the feedback is consistent with the strapdown's: the fix's
// time alignment (age, acceleration), the antenna's lever arm and its rate. The largest error is
// the heading's, the least observable state: in the harbour's gentle manoeuvres (0.2 m/s²)
// a velocity residual of 1e-7 m/s (the free vertical channel's, reaching the horizontal by
// Coriolis) moves it by ~1e-7/(a·t); 0.12″ is measured, 0.2″ is the bound.
TEST(AidedNavigator, PerfectImuAndPerfectFixesStayExact) {
  Case c;
  c.seconds = 900.0;
  c.gnss_options.lever_arm_b = Vec3(0.5, 3.0, 12.0);
  c.options.strapdown.vertical = nav::VerticalChannel::kFree;
  const Outcome o = run(c);
  double att = 0.0, vel = 0.0;
  for (const Epoch& e : o.filtered) {
    att = std::max(att, e.error.head<3>().norm());
    vel = std::max(vel, e.error.segment<3>(3).norm());
  }
  std::printf("perfect: horizontal %.2e m, attitude %.2e arcsec, velocity %.2e m/s\n", max_horizontal(o.filtered),
              att / units::arcsec, vel);
  EXPECT_LT(max_horizontal(o.filtered), 5e-3);
  EXPECT_LT(att / units::arcsec, 0.2);
  EXPECT_LT(vel, 5e-5);
  EXPECT_LT(o.sensors.gyro_bias.norm(), 2e-4 * units::deg / 3600.0);
  EXPECT_LT(o.sensors.accel_bias.norm(), 1e-6 * 9.8);
}

// A consistent filter: errors drawn from its P0 and a noisy IMU with the noise it assumes give
// a NEES of the nine navigation states whose mean over N seeds is χ²(9N)/N: within 95% bounds.
// The sanitized suite's shortened case (support/sanitized.hpp): 120 s per seed instead of 300 s,
// four epochs instead of ten, the same seeds and bounds (those of a single epoch).
TEST(AidedNavigator, NeesOverSeedsIsWithinItsBounds) {
  constexpr int kSeeds = 16;
  double sum = 0.0;
  int count = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Case c;
    c.seconds = test::whole_or_shortened(300.0, 120.0);
    c.seed = static_cast<std::uint64_t>(seed);
    c.noise = true;
    c.initial_error = true;
    imu::Rng rng(1000 + seed);
    c.errors.gyro.angle_random_walk.setConstant(0.005 * deg / 60.0);
    c.errors.accel.velocity_random_walk.setConstant(1e-4);
    c.options.noise.gyro_arw = 0.005 * deg / 60.0;
    c.options.noise.accel_vrw = 1e-4;
    c.options.initial.gyro_bias = 0.01 * deg / 3600.0;
    c.options.initial.accel_bias = 5e-4;
    for (int i = 0; i < 3; ++i) {
      c.errors.gyro.bias(i) = c.options.initial.gyro_bias * rng.normal();
      c.errors.accel.bias(i) = c.options.initial.accel_bias * rng.normal();
    }
    c.options.strapdown.vertical = nav::VerticalChannel::kFree;
    c.gnss_options.position_noise = 1.0;
    c.gnss_options.velocity_noise = 0.05;
    c.gnss_options.seed = 77 + seed;
    c.gnss_options.lever_arm_b = Vec3(0.0, 2.0, 10.0);
    const Outcome o = run(c);
    // NEES every 30 s, after the first half-minute (the fixes' first corrections are large
    // against P0, where the first-order model is least exact).
    for (const Epoch& e : o.filtered) {
      if (e.t < 30.0 || std::fmod(std::round(e.t), 30.0) != 0.0) continue;
      sum += e.error.dot(e.P.ldlt().solve(e.error));
      ++count;
    }
  }
  const double mean = sum / count;
  std::printf("mean NEES of the nine navigation errors: %.2f (9 expected), %d epochs\n", mean, count);
  // 95% bounds of the mean of kSeeds χ²(9) draws at one epoch: χ²(144)/16 ∈ [7.1, 11.1]
  // (the mean over several epochs varies less, so these bounds are conservative).
  EXPECT_GT(mean, 7.1);
  EXPECT_LT(mean, 11.1);
}


// A navigation-grade IMU with noise and biases, and noisy fixes: the case of the tests below.
Case noisy_case(std::uint64_t seed) {
  Case c;
  c.seed = seed;
  c.noise = true;
  c.errors.gyro.angle_random_walk.setConstant(0.005 * deg / 60.0);
  c.errors.accel.velocity_random_walk.setConstant(1e-4);
  c.options.noise.gyro_arw = 0.005 * deg / 60.0;
  c.options.noise.accel_vrw = 1e-4;
  c.options.initial.gyro_bias = 0.01 * deg / 3600.0;
  c.options.initial.accel_bias = 5e-4;
  c.errors.gyro.bias = Vec3(0.008, -0.01, 0.006) * deg / 3600.0;
  c.errors.accel.bias = Vec3(4e-4, -3e-4, 5e-4);
  c.options.strapdown.vertical = nav::VerticalChannel::kFree;
  c.gnss_options.position_noise = 1.0;
  c.gnss_options.velocity_noise = 0.05;
  c.gnss_options.seed = 99 + seed;
  c.gnss_options.lever_arm_b = Vec3(0.0, 2.0, 10.0);
  return c;
}

double rms_horizontal(const std::vector<Epoch>& es, double from, double to) {
  double s = 0.0;
  int n = 0;
  for (const Epoch& e : es)
    if (e.t >= from && e.t <= to) {
      s += e.error.segment<2>(6).squaredNorm();
      ++n;
    }
  return std::sqrt(s / std::max(1, n));
}

// A 4-minute outage of the fixes: the error grows as the 1σ says (within 3.5σ at every epoch),
// and comes back within two σ of the fixes' level once they return; the smoother bridges the
// outage with a fraction of the filter's error and is never worse than the filter overall.
TEST(AidedNavigator, OutageGrowsAndRecoversAsTheSigmaSaysAndTheSmootherBridgesIt) {
  Case c = noisy_case(5);
  c.seconds = 600.0;
  c.gnss_options.outages = {{200.0, 440.0}};
  c.options.record_for_smoother = true;
  const Outcome o = run(c);
  double worst_ratio = 0.0;
  for (const Epoch& e : o.filtered)
    for (int i = 6; i < 8; ++i) worst_ratio = std::max(worst_ratio, std::abs(e.error(i)) / e.sigma(i));
  const double before = max_horizontal(o.filtered, 150.0, 200.0);
  const double during = max_horizontal(o.filtered, 200.0, 440.0);
  const double after = max_horizontal(o.filtered, 470.0, 600.0);
  double sigma_end = 0.0;  // the filter's horizontal 1σ at the end of the outage
  for (const Epoch& e : o.filtered)
    if (std::abs(e.t - 439.0) < 0.5) sigma_end = e.sigma.segment<2>(6).norm();
  ASSERT_FALSE(o.smoothed.empty());
  const double smoothed_during = max_horizontal(o.smoothed, 200.0, 440.0);
  const double rms_f = rms_horizontal(o.filtered, 0.0, 600.0), rms_s = rms_horizontal(o.smoothed, 0.0, 600.0);
  std::printf("outage: before %.2f m, during %.2f m (1σ at its end %.2f m), after %.2f m; smoothed during %.2f m; "
              "rms filter %.2f m, smoother %.2f m; worst |e|/σ %.2f; %zu bytes per epoch\n",
              before, during, sigma_end, after, smoothed_during, rms_f, rms_s, worst_ratio, o.bytes_per_epoch);
  EXPECT_GT(during, 3.0 * before);  // it grows
  EXPECT_GT(sigma_end, 3.0 * before);
  EXPECT_LT(worst_ratio, 3.5);      // as the 1σ says
  EXPECT_LT(after, 2.5);            // and recovers to the fixes' level (1 m per axis)
  EXPECT_LT(smoothed_during, 0.5 * during);
  EXPECT_LE(rms_s, rms_f);
  // Smoothed 1σ never above the filter's at the same epoch.
  std::map<long, double> fsig;
  for (const Epoch& e : o.filtered) fsig[std::lround(e.t)] = e.sigma.segment<2>(6).norm();
  for (const Epoch& e : o.smoothed) {
    if (const auto it = fsig.find(std::lround(e.t)); it != fsig.end()) {
      EXPECT_LE(e.sigma.segment<2>(6).norm(), it->second * (1.0 + 1e-9)) << e.t;
    }
  }
}

// A velocity log with a 1% scale error beside the fixes: the filter estimates it to 0.1%, and
// finds no misalignment where there is none.
TEST(AidedNavigator, VelocityLogScaleAndMisalignmentAreEstimated) {
  Case c = noisy_case(11);
  c.seconds = 900.0;
  c.options.states.velocity_log = true;
  c.velocity_log = true;
  c.velocity_log_scale = 0.01;
  const Outcome o = run(c);
  std::printf("velocity log: scale %.5f (true 0.01)\n", o.sensors.velocity_log_scale);
  EXPECT_NEAR(o.sensors.velocity_log_scale, 0.01, 1e-3);
  EXPECT_LT(o.sensors.velocity_log_misalignment.z(), 2e-3);
}

// Zero-velocity updates on the harbour's first two minutes at the berth hold the velocity that
// an accelerometer bias of 500 µg would otherwise drive to several cm/s.
TEST(AidedNavigator, ZeroVelocityUpdatesHoldARestingVehicle) {
  for (bool zupt : {false, true}) {
    Case c = noisy_case(3);
    c.seconds = 110.0;
    c.gnss = false;
    c.options.strapdown.vertical = nav::VerticalChannel::kHold;
    const auto tr = io::load_trajectory(c.trajectory);
    const imu::RinsScenario sc(tr, io::load_scheme(c.scheme));
    imu::SimulatorOptions so;
    so.seed = c.seed;
    imu::ImuSimulator sim(sc, c.errors, so);
    const imu::TruthState t0 = sc.at(0.0);
    nav::NavState s0;
    s0.q_n_p = m2q(t0.C_n_p);
    s0.pos = t0.position;
    AidedNavigator nav(s0, 0.0, so.dt, t0.C_b_p, c.options);
    imu::ImuSample s;
    double worst = 0.0;
    for (long k = 1; k <= 11000; ++k) {
      sim.next(&s);
      if (!nav.push(s.dtheta, s.dv, sim.truth().C_b_p)) continue;
      if (zupt && k % 100 == 0) nav.zero_velocity(0.01);
      worst = std::max(worst, nav.state().v_n.head<2>().norm());
    }
    std::printf("%s: max horizontal speed at rest %.4f m/s\n", zupt ? "with ZUPT" : "without", worst);
    if (zupt)
      EXPECT_LT(worst, 0.01);
    else
      EXPECT_GT(worst, 0.02);
  }
}

// The classical damping: an initial velocity error of 0.1 m/s, a perfect IMU and a perfect velocity
// reference. Undamped, the Schuler oscillation keeps its amplitude; damped with ζ = 0.5, its
// envelope decays as e^(−ζ·ω_s·t)/√(1 − ζ²), i.e. by 0.043 per Schuler period (84.4 min).
TEST(AidedNavigator, DampingDecaysTheSchulerOscillationAtTheDesignedRate) {
  const double schuler = 2.0 * M_PI * std::sqrt(earth::kA / 9.8);
  for (bool damped : {false, true}) {
    Case c;
    c.seconds = 5400.0;
    c.gnss = false;
    c.velocity_log = true;
    c.velocity_log_sigma = 0.0;
    c.options.filter = false;
    c.options.damping = damped;
    c.options.strapdown.vertical = nav::VerticalChannel::kHold;
    c.initial_velocity_error = Vec3(0.1, 0.0, 0.0);
    const Outcome o = run(c);
    double late = 0.0;  // the largest horizontal velocity error in the last 15 minutes
    for (const Epoch& e : o.filtered)
      if (e.t > c.seconds - 900.0) late = std::max(late, e.error.segment<2>(3).norm());
    const double envelope = 0.1 * std::exp(-0.5 * 2.0 * M_PI / schuler * (c.seconds - 900.0)) / std::sqrt(0.75);
    std::printf("%s: late velocity error %.4f m/s (envelope %.4f m/s)\n", damped ? "damped" : "undamped", late,
                envelope);
    if (damped)
      EXPECT_LT(late, envelope);
    else
      EXPECT_GT(late, 0.07);
  }
}
}  // namespace
}  // namespace rinskit::aid
