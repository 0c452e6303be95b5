// Define a new rotation scheme, analyse it, simulate a day and navigate it, in C++ with the
// rinskit library (the same stages the command line and Python call).
//
//   build/example_new_scheme [duration in hours, default 24]
//
// The calibration step follows once the calibration stage exists.
#include <fmt/format.h>

#include <cstdlib>
#include <string>

#include "rinskit/analysis/modulation.hpp"
#include "rinskit/analysis/modulation_symbolic.hpp"
#include "rinskit/io/run_config.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/pipeline/observability_run.hpp"
#include "rinskit/pipeline/simulated_run.hpp"
#include "rinskit/rotation/scheme.hpp"
#include "rinskit/rotation/turntable_motion.hpp"

using namespace rinskit;

int main(int argc, char** argv) {
  const double hours = argc > 1 ? std::atof(argv[1]) : 24.0;
  if (!(hours > 0)) {
    fmt::print(stderr, "usage: example_new_scheme [hours > 0]\n");
    return 2;
  }
  // 1. The scheme, built in code: eight 180° rotations about IMU z and x, then reversed.
  rotation::Scheme s = io::load_scheme("yuan16");  // its turntable: inner IMU x, outer Up
  s.name = "eight";
  s.description = "8-sequence 180-degree scheme: z x x z, then reversed";
  s.steps.resize(4);
  s.steps[0].axis = s.steps[3].axis = *rotation::parse_axis("+z");
  s.steps[1].axis = s.steps[2].axis = *rotation::parse_axis("-x");
  for (int k = 0; k < 4; ++k) {
    rotation::Step back = s.steps[static_cast<size_t>(3 - k)];
    back.angle = -back.angle;
    s.steps.push_back(back);
  }
  rotation::validate(s);
  const rotation::TurntableMotion motion(s);
  fmt::print("{}: {} sequences, period {:.1f} min\n", s.name, s.steps.size(), motion.period() / 60.0);

  // 2. Analyse it.
  const analysis::ModulationReport m = analysis::analyze_modulation(s);
  fmt::print("mean eastward sawtooth: {} [g*T_S]\n", analysis::symbolic_combination(m.sawtooth_east_mean));
  for (const auto& p : m.principles) fmt::print("  {} {}: {}\n", p.id, p.title, p.holds ? "holds" : "FAILS");
  pipeline::ObservabilitySettings os;
  os.covariance = false;
  os.site.sequences = 48;
  const pipeline::ObservabilityReport o = pipeline::observe_scheme(s, os, s.name);
  fmt::print("final SOM rank: {}\n", o.som.rank.back());

  // 3. Simulate and navigate it with Table 6's errors (no noise), streaming.
  io::RunConfig c;
  c.scheme = "yuan16";
  c.errors = "fan2021-table6";
  c.noise = false;
  c.init = "truth";
  c.duration = hours * 3600.0;
  io::ResolvedRun run = io::resolve_run(c);
  run.scheme = s;  // the resolved run carries the scheme itself
  pipeline::SimulatedRunOptions ro;
  ro.output_interval = 600.0;
  const pipeline::SimulatedRunResult r = pipeline::run_simulation(run, ro);
  fmt::print("navigated {:.1f} h: max position error {:.3f} nmi, max |dv_E| {:.3f} m/s\n", r.duration / 3600.0,
             r.stats.max_horizontal / units::nmi, r.stats.max_abs_dv.x());
  return 0;
}
