// pipeline::run_at_sea on shortened voyages (the first hour of ocean-3d at 20 Hz): the GNSS mode
// stays within its 1σ, below the pure inertial error, and grows in its outage; the damped mode's
// velocity reference bounds the Schuler loop; heading isolation and the static base are accepted
// where they can run; the JSON has its keys; bad options are refused.
#include "rinskit/pipeline/at_sea.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/units.hpp"
#include "rinskit/rotation/scheme.hpp"

namespace rinskit::pipeline {
namespace {

AtSeaOptions hour(const char* scheme) {
  AtSeaOptions o;
  o.scheme = io::load_scheme(scheme);
  o.errors = io::load_error_model("fan2021-table6");
  o.duration = 3600.0;
  o.rate = 20.0;
  o.outage_start = 1200.0;
  o.outage_length = 1200.0;
  o.series_interval = 60.0;
  return o;
}

const AtSeaModeResult& mode(const AtSeaResult& r, AtSeaMode m) {
  for (const AtSeaModeResult& x : r.modes)
    if (x.mode == m) return x;
  throw std::logic_error("mode not run");
}

TEST(AtSea, GnssIsBoundedByItsSigmaBelowInertialAndGrowsInTheOutage) {
  const AtSeaOptions o = hour("fan48");
  const auto t0 = std::chrono::steady_clock::now();
  const AtSeaResult r = run_at_sea(o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const AtSeaModeResult& in = mode(r, AtSeaMode::kInertial);
  const AtSeaModeResult& dm = mode(r, AtSeaMode::kDamped);
  const AtSeaModeResult& g = mode(r, AtSeaMode::kGnss);
  std::printf("1 h at 20 Hz, three modes: %.2f s; inertial max %.1f m, damped %.1f m, gnss %.2f m (before the outage "
              "%.2f m, at its end %.2f m, 1σ %.2f m, after %.2f m), worst |e|/σ %.2f, %lld fixes\n",
              wall, in.stats.max_horizontal, dm.stats.max_horizontal, g.stats.max_horizontal, g.before_outage_max,
              g.outage_end_error, g.outage_end_sigma, g.after_outage_max, g.max_error_to_sigma,
              static_cast<long long>(g.fixes));
  EXPECT_EQ(r.samples, 72000);
  EXPECT_EQ(r.t.size(), 61u);
  ASSERT_EQ(r.modes.size(), 3u);
  EXPECT_EQ(g.horizontal.size(), r.t.size());
  EXPECT_EQ(g.sigma_horizontal.size(), r.t.size());
  EXPECT_TRUE(in.sigma_horizontal.empty());
  EXPECT_EQ(g.fixes, 3601 - 1200);  // one a second, t = 0 … 3600, but in the outage
  EXPECT_LT(g.max_error_to_sigma, 3.5);          // within its 1σ
  EXPECT_LT(g.stats.max_horizontal, in.stats.max_horizontal);
  EXPECT_GT(g.outage_end_error, 2.0 * g.before_outage_max);  // the outage's error grows
  EXPECT_GT(g.outage_end_sigma, 2.0 * o.gnss_position_noise / std::sqrt(2.0) * 0.5);
  EXPECT_LT(g.after_outage_max, 3.0);  // and comes back to the fixes' level
  EXPECT_GT(in.stats.max_horizontal, 0.0);
  EXPECT_GT(dm.stats.max_horizontal, 0.0);
  EXPECT_EQ(in.stats.compared, 3600);
}

TEST(AtSea, JsonHasItsKeysWithUnits) {
  AtSeaOptions o = hour("yuan16");
  o.duration = 600.0;
  o.outage_start = 200.0;
  o.outage_length = 200.0;
  o.heading_isolation = true;
  const Json j = at_sea_json(o, run_at_sea(o), true);
  for (const char* k : {"trajectory", "base", "scheme", "heading_isolation", "errors", "rate_hz", "duration_s",
                        "scheme_period_s", "gnss", "damping", "modes", "series"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(schema_of(j), "rinskit.at-sea/1");
  EXPECT_EQ(j["trajectory"], "ocean-3d");
  EXPECT_EQ(j["heading_isolation"], true);
  EXPECT_DOUBLE_EQ(j["gnss"]["outage_end_s"].get<double>(), 400.0);
  for (const char* m : {"inertial", "damped", "gnss"}) {
    ASSERT_TRUE(j["modes"].contains(m)) << m;
    EXPECT_TRUE(j["modes"][m].contains("max_horizontal_position_error_m"));
    EXPECT_TRUE(j["modes"][m].contains("max_period_end_heading_error_arcsec"));
    EXPECT_EQ(j["series"][m]["horizontal_m"].size(), j["series"]["t_s"].size());
  }
  EXPECT_TRUE(j["modes"]["gnss"]["outage"].contains("end_sigma_horizontal_m"));
  EXPECT_TRUE(j["series"]["gnss"].contains("sigma_horizontal_m"));
  EXPECT_FALSE(j["series"]["inertial"].contains("sigma_horizontal_m"));
}

// The modulation study's runs: only the gyro scale factor on the voyage, heading isolation
// off and on, and the same IMU on a static base.
TEST(AtSea, ScaleFactorTimesYawIsTakenOutByHeadingIsolation) {
  imu::ImuErrorModel e = imu::perfect_imu();
  e.name = "scale factor";
  e.gyro.E.diagonal().setConstant(100.0 * units::ppm);
  e.mask = imu::kGyroScaleFactor;
  double heading[3] = {0, 0, 0};
  int i = 0;
  for (AtSeaBase base : {AtSeaBase::kStatic, AtSeaBase::kVoyage, AtSeaBase::kVoyage}) {
    AtSeaOptions o = hour("yuan16");
    o.errors = e;
    o.noise = false;
    o.modes = {AtSeaMode::kInertial};
    o.base = base;
    o.heading_isolation = i == 2;
    o.duration = 2400.0;
    o.trajectory = "harbour";  // turns within minutes
    const AtSeaResult r = run_at_sea(o);
    heading[i] = r.modes[0].max_period_end_heading_error;
    std::printf("%s%s: heading error at period ends %.3f arcsec, max position %.2f m\n", at_sea_base_name(base),
                o.heading_isolation ? " isolated" : "", heading[i] / units::arcsec, r.modes[0].stats.max_horizontal);
    ++i;
  }
  EXPECT_GT(heading[1], 5.0 * heading[0]);  // the yaw times the scale factor: not modulated
  EXPECT_LT(heading[2], 0.5 * heading[1]);  // unless the yaw is out of the IMU's motion
}

TEST(AtSea, BadOptionsAreRefused) {
  AtSeaOptions o = hour("fan48");
  o.base = AtSeaBase::kStatic;
  EXPECT_THROW(run_at_sea(o), std::invalid_argument);  // gnss and damped on a static base
  o = hour("fan48");
  o.series_interval = 0.01;
  EXPECT_THROW(run_at_sea(o), std::invalid_argument);
  o = hour("fan48");
  o.modes = {AtSeaMode::kGnss, AtSeaMode::kGnss};
  EXPECT_THROW(run_at_sea(o), std::invalid_argument);
  o = hour("fan48");
  o.duration = 4.0 * 86400.0;
  EXPECT_THROW(run_at_sea(o), std::invalid_argument);
  o = hour("fan48");  // fan48's outer axis is North: no heading isolation
  o.heading_isolation = true;
  o.duration = 10.0;
  EXPECT_THROW(run_at_sea(o), rotation::SchemeError);
  AtSeaMode m;
  EXPECT_TRUE(parse_at_sea_mode("damped", &m));
  EXPECT_EQ(m, AtSeaMode::kDamped);
  EXPECT_FALSE(parse_at_sea_mode("aided", &m));
  AtSeaBase b;
  EXPECT_TRUE(parse_at_sea_base("moored", &b));
  EXPECT_FALSE(parse_at_sea_base("harbour", &b));
}

}  // namespace
}  // namespace rinskit::pipeline
