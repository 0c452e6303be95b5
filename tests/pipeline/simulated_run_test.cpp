// pipeline::run_simulation: a perfect IMU gives zero error, the sink's epochs, seeds, options.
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
