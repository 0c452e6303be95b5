// The C++ baseline of bench/binding_overhead.py: simulate and navigate one run in batches, as
// the Python binding does (Simulator.next(n) into arrays, then Navigator.push), timed inside.
//   sim_nav_baseline [seconds of data = 3600] [batch = 10000] [repeats = 5]
// Prints the best wall time [s] of the repeats.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/nav/strapdown.hpp"

using namespace rinskit;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3600.0;
  const long batch = argc > 2 ? std::atol(argv[2]) : 10000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  io::RunConfig c;
  c.scheme = "fan48";
  c.errors = "fan2021-table6";
  c.duration = seconds;
  c.init = "truth";
  double best = 1e300;
  double check = 0;
  std::int64_t samples = 0;
  for (int r = 0; r < repeats; ++r) {
    // From the configuration to the last state, as the Python loop is timed.
    const auto t0 = std::chrono::steady_clock::now();
    const io::ResolvedRun run = io::resolve_run(c);
    const imu::RinsScenario scenario(c.base, run.scheme);
    imu::ImuSimulator sim(scenario, run.errors, run.simulator);
    const imu::TruthState t = scenario.at(0.0);
    nav::NavState s0;
    s0.q_n_p = m2q(t.C_n_p);
    s0.pos = t.position;
    nav::Strapdown sd(s0, run.simulator.dt);
    // The same layout as the binding's arrays: t, dθ (n,3), dv (n,3), inner, outer.
    std::vector<double> tt(batch), dth(3 * batch), dv(3 * batch), in(batch), out(batch);
    imu::ImuSample smp;
    for (std::int64_t done = 0; done < run.samples;) {
      const long n = static_cast<long>(std::min<std::int64_t>(batch, run.samples - done));
      for (long k = 0; k < n; ++k) {
        sim.next(&smp);
        tt[k] = smp.t;
        std::copy(smp.dtheta.data(), smp.dtheta.data() + 3, dth.data() + 3 * k);
        std::copy(smp.dv.data(), smp.dv.data() + 3, dv.data() + 3 * k);
        in[k] = smp.inner;
        out[k] = smp.outer;
      }
      for (long k = 0; k < n; ++k)
        sd.push(Eigen::Map<const Vec3>(dth.data() + 3 * k), Eigen::Map<const Vec3>(dv.data() + 3 * k));
      done += n;
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    check = sd.state().pos.lat;
    samples = run.samples;
  }
  fmt::print("{{\"seconds\": {}, \"samples\": {}, \"lat\": {}}}\n", best, samples, check);
  return 0;
}
