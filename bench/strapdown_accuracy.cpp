// Perfect-IMU accuracy of the strapdown navigator over long runs (run by hand; the figures go in
// docs/navigation.md). Exact increments: on a static base Δθ = C_p_n·ω_ie^n·dt and
// Δv = C_p_n·(0,0,γ)·dt; on a turntable running a scheme, the gimbal part of Δθ is the exact
// profile angle change about the step's axis, and the Earth-rate and specific-force parts are
// integrated by 5-point Gauss-Legendre quadrature on the pieces between the profile's corners.
//
// With SCHEME written sim:NAME, the increments come instead from the IMU simulator
// (imu/simulator.hpp, perfect error model), as an independent cross-check of both.
// Once per simulated day it prints the maxima so far and the resident memory (bench/long_run.sh
// runs 30 days and checks that the memory stays flat).
//
//   strapdown_accuracy SCHEME|sim:SCHEME|static DAYS [RATE_HZ] [SAMPLES_PER_UPDATE] [TURN_RATE_DEG_S]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/error_model.hpp"
#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

using namespace rinskit;

namespace {

constexpr double kGlX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                            0.9061798459386640};
constexpr double kGlW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                            0.2369268850561891};

struct Generator {
  const rotation::TurntableMotion* motion = nullptr;  // nullptr: static
  Mat3 C_n_b = Mat3::Identity();
  Vec3 w_ie_n, g_up_n;
  std::vector<double> corners;  // breakpoints within one period, sorted, including 0 and P
  double P = 0.0;

  void init() {
    if (!motion || motion->period() <= 0.0) return;
    P = motion->period();
    for (const auto& r : motion->steps()) {
      const double ta = r.profile.t_accel, tc = r.profile.t_cruise;
      for (double t : {r.t_start, r.t_start + ta, r.t_start + ta + tc, r.t_dwell, r.t_end})
        corners.push_back(t);
    }
    corners.push_back(0.0);
    corners.push_back(P);
    std::sort(corners.begin(), corners.end());
  }
  Mat3 C_n_p(double t) const {
    if (!motion) return C_n_b;
    return C_n_b * motion->at(t).C_b_p;
  }
  // Increments over [t1, t2] (absolute times).
  void increments(double t1, double t2, Vec3& dth, Vec3& dv) const {
    dth.setZero();
    dv.setZero();
    if (!motion || P <= 0.0) {
      const Mat3 C_p_n = C_n_b.transpose();
      dth = C_p_n * w_ie_n * (t2 - t1);
      dv = C_p_n * g_up_n * (t2 - t1);
      return;
    }
    // Split at the corners of the profiles (periodic).
    const double base = std::floor(t1 / P) * P;
    std::vector<double> cuts{t1};
    for (double b = base; b < t2; b += P)
      for (double c : corners)
        if (b + c > t1 && b + c < t2) cuts.push_back(b + c);
    cuts.push_back(t2);
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double a = cuts[i], b = cuts[i + 1];
      const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
      for (int j = 0; j < 5; ++j) {
        const double t = mid + half * kGlX[j];
        const rotation::TurntableState st = motion->at(t);
        const Mat3 C_p_n = (C_n_b * st.C_b_p).transpose();
        dth += (half * kGlW[j]) * (C_p_n * w_ie_n + st.w_bp_p);
        dv += (half * kGlW[j]) * (C_p_n * g_up_n);
      }
    }
  }
};

// Resident set size of this process [kB] (/proc/self/statm), 0 if unknown.
long rss_kb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long pages = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return n == 2 ? resident * (sysconf(_SC_PAGESIZE) / 1024) : 0;
}

void print_day(long k, double rate_hz, double max_pos, double max_vel, double max_att) {
  std::printf("day %3ld: max position %.3e m, max speed %.3e m/s, max attitude %.3e arcsec, RSS %ld kB\n",
              std::lround(static_cast<double>(k) / (86400.0 * rate_hz)), max_pos, max_vel, max_att / units::arcsec,
              rss_kb());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCHEME|static DAYS [RATE_HZ] [SAMPLES_PER_UPDATE] [TURN_RATE_DEG_S]\n",
                 argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  const double days = std::atof(argv[2]);
  const double rate_hz = argc > 3 ? std::atof(argv[3]) : 100.0;
  const int spu = argc > 4 ? std::atoi(argv[4]) : 2;
  const double turn = argc > 5 ? std::atof(argv[5]) : 10.0;
  const earth::Geodetic site{34.0 * units::deg, 108.9 * units::deg, 380.0};
  const double dt = 1.0 / rate_hz;

  if (mode.rfind("sim:", 0) == 0) {
    rotation::TimingOverride tim;
    tim.rate = turn * units::deg;
    imu::BaseMotion base;
    base.position = site;
    const imu::RinsScenario scenario(base, rotation::with_timing(io::load_scheme(mode.substr(4)), tim));
    imu::SimulatorOptions so;
    so.dt = dt;
    so.noise = false;
    imu::ImuSimulator sim(scenario, imu::perfect_imu(), so);
    nav::NavState s0;
    s0.q_n_p = m2q(scenario.at(0.0).C_n_p);
    s0.pos = site;
    nav::StrapdownOptions opt;
    opt.samples_per_update = spu;
    nav::Strapdown sd(s0, dt, opt);
    const long samples = std::lround(days * 86400.0 * rate_hz);
    const long check_every = std::lround(rate_hz);
    double max_pos = 0.0, max_att = 0.0, max_vel = 0.0;
    imu::ImuSample smp;
    const auto t_start = std::chrono::steady_clock::now();
    const long per_day = std::lround(86400.0 * rate_hz);
    for (long k = 0; k < samples; ++k) {
      sim.next(&smp);
      if (!sd.push(smp.dtheta, smp.dv) || (k + 1) % check_every != 0) continue;
      const nav::NavState& s = sd.state();
      max_pos = std::max(max_pos, nav::position_error_enu(s.pos, site).head<2>().norm());
      max_vel = std::max(max_vel, s.v_n.head<2>().norm());
      max_att = std::max(max_att, nav::misalignment(s.q_n_p.toRotationMatrix(), sim.truth().C_n_p).norm());
      if ((k + 1) % per_day == 0) print_day(k + 1, rate_hz, max_pos, max_vel, max_att);
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    std::printf(
        "mode=%s days=%g rate=%g Hz samples/update=%d turn=%g deg/s samples=%ld\n"
        "max horizontal position error   %.3e m\n"
        "max horizontal speed error      %.3e m/s\n"
        "max attitude error              %.3e arcsec\n"
        "wall time %.1f s (simulation included)\n",
        mode.c_str(), days, rate_hz, spu, turn, samples, max_pos, max_vel, max_att / units::arcsec, secs);
    return 0;
  }

  std::unique_ptr<rotation::TurntableMotion> motion;
  if (mode != "static") {
    rotation::TimingOverride tim;
    tim.rate = turn * units::deg;
    motion = std::make_unique<rotation::TurntableMotion>(rotation::with_timing(io::load_scheme(mode), tim));
  }
  Generator gen;
  gen.motion = motion.get();
  gen.w_ie_n = earth::w_ie_n(site.lat);
  gen.g_up_n = Vec3(0.0, 0.0, earth::normal_gravity(site.lat, site.h));
  gen.init();

  nav::NavState s0;
  s0.q_n_p = m2q(gen.C_n_p(0.0));
  s0.pos = site;
  nav::StrapdownOptions opt;
  opt.samples_per_update = spu;
  nav::Strapdown sd(s0, dt, opt);

  const long samples = std::lround(days * 86400.0 * rate_hz);
  const long check_every = std::lround(rate_hz);  // 1 s
  double max_pos = 0.0, max_att = 0.0, max_vel = 0.0;
  Vec3 dth, dv;
  // Static increments are constant: compute once.
  if (!motion) gen.increments(0.0, dt, dth, dv);
  const auto t_start = std::chrono::steady_clock::now();
  const long per_day = std::lround(86400.0 * rate_hz);
  for (long k = 0; k < samples; ++k) {
    if (motion) gen.increments(k * dt, (k + 1) * dt, dth, dv);
    if (!sd.push(dth, dv) || (k + 1) % check_every != 0) continue;
    const nav::NavState& s = sd.state();
    max_pos = std::max(max_pos, nav::position_error_enu(s.pos, site).head<2>().norm());
    max_vel = std::max(max_vel, s.v_n.head<2>().norm());
    const Mat3 C_true = gen.C_n_p((k + 1) * dt);
    max_att = std::max(max_att, nav::misalignment(s.q_n_p.toRotationMatrix(), C_true).norm());
    if ((k + 1) % per_day == 0) print_day(k + 1, rate_hz, max_pos, max_vel, max_att);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const nav::NavState& s = sd.state();
  std::printf(
      "mode=%s days=%g rate=%g Hz samples/update=%d turn=%g deg/s samples=%ld\n"
      "max horizontal position error   %.3e m\n"
      "final horizontal position error %.3e m\n"
      "max horizontal speed error      %.3e m/s\n"
      "max attitude error              %.3e arcsec\n"
      "wall time %.1f s\n",
      mode.c_str(), days, rate_hz, spu, turn, samples, max_pos,
      nav::position_error_enu(s.pos, site).head<2>().norm(), max_vel, max_att / units::arcsec, secs);
  return 0;
}
