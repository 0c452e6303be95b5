// pipeline::run_simulation: a perfect IMU gives zero error, the sink's epochs, seeds, options;
// run_simulation_seeds: each seed bit for bit its run alone.
#include "rinskit/pipeline/simulated_run.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::pipeline {
namespace {

io::RunConfig config(const char* scheme, const char* errors, double seconds) {
  io::RunConfig c;
  c.scheme = scheme;
  c.errors = errors;
  c.duration = seconds;
  c.init = "truth";
  return c;
}

TEST(RunSimulation, PerfectImuRotatingStaysOnTheTruth) {
  const io::ResolvedRun run = io::resolve_run(config("fan48", "perfect", 1800.0));
  SimulatedRunOptions o;
  o.output_interval = 60.0;
  std::vector<NavEpoch> rows;
  const SimulatedRunResult r = run_simulation(run, o, [&](const NavEpoch& e) { rows.push_back(e); });
  EXPECT_EQ(r.samples, 180000);
  EXPECT_DOUBLE_EQ(r.duration, 1800.0);
  EXPECT_DOUBLE_EQ(r.check_rate, 1.0);
  EXPECT_EQ(r.stats.compared, 1801);
  ASSERT_EQ(rows.size(), 31u);
  EXPECT_DOUBLE_EQ(rows.back().t, 1800.0);
  EXPECT_LT(r.stats.max_horizontal, 1e-3);
  EXPECT_LT(r.stats.max_att, 1e-4 * units::arcsec);
  EXPECT_FALSE(r.alignment);
}

TEST(RunSimulation, SeedsAndAlignment) {
  io::RunConfig c = config("fan48", "fan2021-table6", 900.0);
  c.init = "align";
  const SimulatedRunResult a = run_simulation(io::resolve_run(c), {});
  const SimulatedRunResult b = run_simulation(io::resolve_run(c), {});
  ASSERT_TRUE(a.alignment);
  EXPECT_EQ(a.stats.max_horizontal, b.stats.max_horizontal);
  EXPECT_EQ(a.alignment->result.att, b.alignment->result.att);
  EXPECT_DOUBLE_EQ(a.duration, 600.0);
  c.seed = 2;
  EXPECT_NE(run_simulation(io::resolve_run(c), {}).stats.max_horizontal, a.stats.max_horizontal);
}

TEST(RunSimulation, AlignmentOnAStaticStartIsWithinThreeSigmaOverTwentySeeds) {
  // fan48 with Table 6's errors: aligning while the turntable turns gives heading errors of
  // several σ (the 12 alignment states have no scale factors or misalignments); with the
  // scheme resting first (start_after) the system aligns on a static IMU.
  io::RunConfig c = config("fan48", "fan2021-table6", 330.0);
  c.init = "align";
  c.timing.start_after = 300.0;
  SimulatedRunOptions o;
  o.align_time = 300.0;
  o.check_interval = 10.0;
  o.output_interval = 30.0;
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    c.seed = seed;
    const SimulatedRunResult r = run_simulation(io::resolve_run(c), o);
    ASSERT_TRUE(r.alignment);
    const double ratio = std::abs(r.alignment->error.z()) / r.alignment->result.sigma_att.z();
    EXPECT_LT(ratio, 3.0) << "seed " << seed;
    worst = std::max(worst, ratio);
  }
  EXPECT_GT(worst, 0.1);  // the errors are real, not zero
}

// The same run over several seeds side by side: each seed's result and epochs are bit for bit
// its run alone, with an alignment (the coarse and fine aligners per seed) and without, with
// Gauss-Markov noise (errors with every random term) and a calibration compensating the IMU.
void expect_same(const SimulatedRunResult& a, const SimulatedRunResult& b, std::uint64_t seed) {
  EXPECT_EQ(a.stats.max_abs_dv, b.stats.max_abs_dv) << "seed " << seed;
  EXPECT_EQ(a.stats.max_horizontal, b.stats.max_horizontal) << "seed " << seed;
  EXPECT_EQ(a.stats.final_horizontal, b.stats.final_horizontal) << "seed " << seed;
  EXPECT_EQ(a.stats.max_abs_phi, b.stats.max_abs_phi) << "seed " << seed;
  EXPECT_EQ(a.stats.compared, b.stats.compared) << "seed " << seed;
  EXPECT_EQ(a.duration, b.duration);
  ASSERT_EQ(a.alignment.has_value(), b.alignment.has_value());
  if (a.alignment) {
    EXPECT_EQ(a.alignment->result.q_n_p.coeffs(), b.alignment->result.q_n_p.coeffs()) << "seed " << seed;
    EXPECT_EQ(a.alignment->error, b.alignment->error) << "seed " << seed;
  }
}

TEST(RunSimulationSeeds, EachSeedIsItsRunAloneBitForBit) {
  for (const char* init : {"align", "truth"}) {
    io::RunConfig c = config("fan48", "fan2021-table6", 900.0);
    c.init = init;
    SimulatedRunOptions o;
    o.output_interval = 60.0;
    if (c.init == "truth") {
      o.samples_per_update = 1;
      imu::ImuErrorModel cal = io::resolve_run(c).errors;  // compensate part of the errors
      cal.gyro.bias *= 0.5;
      o.calibration = cal;
    }
    const std::vector<std::uint64_t> seeds = {4, 1, 9};
    std::vector<std::vector<NavEpoch>> rows(seeds.size());
    const io::ResolvedRun run = io::resolve_run(c);
    const std::vector<SimulatedRunResult> bank =
        run_simulation_seeds(run, o, seeds, [&](std::size_t j, const NavEpoch& e) { rows.at(j).push_back(e); });
    ASSERT_EQ(bank.size(), seeds.size());
    for (std::size_t j = 0; j < seeds.size(); ++j) {
      c.seed = seeds[j];
      std::vector<NavEpoch> alone_rows;
      const SimulatedRunResult alone =
          run_simulation(io::resolve_run(c), o, [&](const NavEpoch& e) { alone_rows.push_back(e); });
      expect_same(bank[j], alone, seeds[j]);
      ASSERT_EQ(rows[j].size(), alone_rows.size());
      for (std::size_t i = 0; i < alone_rows.size(); ++i) {
        EXPECT_EQ(rows[j][i].t, alone_rows[i].t);
        EXPECT_EQ(rows[j][i].dpos_enu, alone_rows[i].dpos_enu) << init << " seed " << seeds[j] << " epoch " << i;
        EXPECT_EQ(rows[j][i].phi, alone_rows[i].phi);
      }
    }
    EXPECT_NE(bank[0].stats.max_horizontal, bank[1].stats.max_horizontal);  // the seeds differ
  }
}

TEST(RunSimulationSeeds, GaussMarkovNoiseAndNoSeed) {
  io::RunConfig c = config("yuan16", "fan2021-table6", 600.0);
  imu::ImuErrorModel errors = io::resolve_run(c).errors;
  errors.gyro.bias_instability = Vec3::Constant(0.003 * units::deg_per_h);
  errors.gyro.correlation_time = Vec3::Constant(600.0);
  errors.mask |= imu::kGyroBiasInstability;
  const io::ResolvedRun run = io::resolve_run(c, nullptr, &errors);
  const std::vector<SimulatedRunResult> bank = run_simulation_seeds(run, {}, {7, 8});
  for (std::size_t j = 0; j < 2; ++j) {
    io::ResolvedRun one = run;
    one.simulator.seed = 7 + j;
    expect_same(bank[j], run_simulation(one, {}), one.simulator.seed);
  }
  EXPECT_THAT([&] { run_simulation_seeds(run, {}, {}); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'seeds'")));
}

TEST(RunSimulation, BadOptionsAndCancel) {
  const io::ResolvedRun run = io::resolve_run(config("fan48", "perfect", 60.0));
  SimulatedRunOptions o;
  o.output_interval = 1.0 / 3.0;  // not a whole number of samples at 100 Hz
  EXPECT_THAT([&] { run_simulation(run, o); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'output_interval'")));
  EXPECT_EQ(samples_in("x", 0.01, 100.0), 1);
  EXPECT_THROW(samples_in("x", 0.0, 100.0), io::InputError);
  io::RunConfig c = config("fan48", "perfect", 60.0);
  c.init = "align";
  EXPECT_THAT([&] { run_simulation(io::resolve_run(c), {}); },
              ::testing::ThrowsMessage<io::InputError>(::testing::HasSubstr("field 'align_time'")));
  const io::ResolvedRun long_run = io::resolve_run(config("fan48", "perfect", 3600.0));
  EXPECT_THROW(run_simulation(long_run, {}, {}, [](std::int64_t, std::int64_t) { return false; }), Cancelled);
}

}  // namespace
}  // namespace rinskit::pipeline
