// Strapdown update cost per IMU sample, against baselines measured in the same run:
//  - NaiveStrapdown: a textbook per-sample update (one sample per update, Earth terms, sin/cos
//    and the DCM recomputed every time, Eigen's normalize), i.e. what a direct transcription does;
//  - QuaternionMultiply: one bare Hamilton product and normalisation, each depending on the
//    previous one: the latency of that chain (sqrt and division), not a throughput bound.
// At the end the program prints ns per sample and the ratio of each benchmark to the naive one.
//   build/bench/strapdown_bench --benchmark_repetitions=5 [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "../tests/nav/exact_motion.hpp"
#include "rinskit/earth/wgs84.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/nav/strapdown.hpp"

using namespace rinskit;

namespace {

const earth::Geodetic kSite{34.0 * units::deg, 108.9 * units::deg, 380.0};
constexpr double kDt = 0.01;

// 36 000 exact samples (one full turn) of an IMU turning at 10°/s about a tilted axis on a
// static base, from the tests' closed-form generator.
struct Samples {
  std::vector<Vec3> dth, dv;
  Samples() {
    test::RotatingMotion m{kSite, Mat3::Identity(), Vec3(1.0, 2.0, 2.0) / 3.0, 10.0 * units::deg, kDt};
    Vec3 a, b;
    for (int k = 0; k < 36000; ++k) {
      m.increments(k, a, b);
      dth.push_back(a);
      dv.push_back(b);
    }
  }
};
const Samples& samples() {
  static const Samples s;
  return s;
}

nav::NavState start() {
  nav::NavState s;
  s.pos = kSite;
  return s;
}

void BM_Strapdown(benchmark::State& state) {
  nav::StrapdownOptions opt;
  opt.samples_per_update = static_cast<int>(state.range(0));
  nav::Strapdown sd(start(), kDt, opt);
  const Samples& s = samples();
  size_t i = 0;
  for (auto _ : state) {
    sd.push(s.dth[i], s.dv[i]);
    if (++i == s.dth.size()) i = 0;
  }
  benchmark::DoNotOptimize(sd.state());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Strapdown)->Arg(1)->Arg(2)->Arg(3)->Arg(4);

// A vehicle moving north-east at 14 m/s (increments of rest, so it also accelerates): the
// latitude moves by more than the refresh threshold every few updates.
void BM_StrapdownMoving(benchmark::State& state) {
  nav::NavState s0 = start();
  s0.v_n = Vec3(10.0, 10.0, 0.0);
  nav::Strapdown sd(s0, kDt);
  const Samples& s = samples();
  size_t i = 0;
  for (auto _ : state) {
    sd.push(s.dth[i], s.dv[i]);
    if (++i == s.dth.size()) i = 0;
  }
  benchmark::DoNotOptimize(sd.state());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StrapdownMoving);

// Textbook per-sample strapdown: everything recomputed each sample.
struct Naive {
  Quat q = Quat::Identity();
  Vec3 v = Vec3::Zero();
  earth::Geodetic pos = kSite;
  void step(const Vec3& dth, const Vec3& dv) {
    const Vec3 w_ie = earth::w_ie_n(pos.lat);
    const Vec3 w_en = earth::w_en_n(pos, v);
    const Vec3 w_in = w_ie + w_en;
    const Mat3 C = q.toRotationMatrix();
    const Vec3 dv_n = C * (dv + 0.5 * dth.cross(dv)) - 0.5 * (w_in * kDt).cross(C * dv);
    const Vec3 v_new = v + dv_n + (earth::gravity_n(pos.lat, pos.h) - (2.0 * w_ie + w_en).cross(v)) * kDt;
    const double rm = earth::meridian_radius(pos.lat) + pos.h;
    const double rn = earth::prime_vertical_radius(pos.lat) + pos.h;
    const Vec3 va = 0.5 * (v + v_new);
    pos.lat += va.y() / rm * kDt;
    pos.lon += va.x() / (rn * std::cos(pos.lat)) * kDt;
    v = v_new;
    q = (rv2q(-w_in * kDt) * q * rv2q(dth)).normalized();
  }
};

void BM_NaiveStrapdown(benchmark::State& state) {
  Naive nv;
  const Samples& s = samples();
  size_t i = 0;
  for (auto _ : state) {
    nv.step(s.dth[i], s.dv[i]);
    if (++i == s.dth.size()) i = 0;
  }
  benchmark::DoNotOptimize(nv.q);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NaiveStrapdown);

void BM_QuaternionMultiply(benchmark::State& state) {
  Quat q = Quat::Identity();
  const Quat dq = rv2q(Vec3(1e-4, 2e-4, -1e-4));
  for (auto _ : state) {
    q = (q * dq).normalized();
    benchmark::DoNotOptimize(q);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuaternionMultiply);

// Collects ns per item to print the ratios after the console table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    // Best CPU time over the repetitions (ns per iteration = per sample): on a shared machine
    // the minimum is the least disturbed measurement.
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.iterations == 0) continue;
      const std::string name =
          r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args);
      const double ns = r.GetAdjustedCPUTime();
      const auto it = ns_.find(name);
      if (it == ns_.end() || ns < it->second) ns_[name] = ns;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto naive = ns_.find("BM_NaiveStrapdown");
    std::printf(
        "\nCPU ns per IMU sample (best repetition), and the ratio to the naive per-sample strapdown:\n");
    for (const auto& [name, ns] : ns_) {
      std::printf("  %-24s %7.2f ns   %5.2fx faster than naive\n", name.c_str(), ns,
                  naive != ns_.end() ? naive->second / ns : 0.0);
    }
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
