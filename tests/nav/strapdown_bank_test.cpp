// nav::StrapdownBank: each seed's state bit for bit its own nav::Strapdown's, on every instruction
// set this machine runs, for every update length and vertical channel, with seeds that take the
// scalar branches at different updates (large rotations, refreshes of the Earth terms).
#include "rinskit/nav/strapdown_bank.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "rinskit/earth/wgs84.hpp"
#include "rinskit/imu/noise.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::nav {
namespace {

using units::deg;

// Seed j's samples: a static IMU's Earth rate and gravity plus seed-dependent noise, turning
// about a seed-dependent axis at a seed-dependent rate, so that some seeds' updates exceed the
// 0.01-rad series of the rotation vector and others stay below it.
struct Synthetic {
  std::vector<imu::Rng> rng;
  std::vector<Vec3> axis;
  std::vector<double> rate;  // [rad/s]
  double dt = 0.01;
  explicit Synthetic(std::size_t n) {
    for (std::size_t j = 0; j < n; ++j) {
      rng.emplace_back(100 + j);
      axis.push_back(Vec3(1.0, 0.3 * j, -0.2 * j).normalized());
      rate.push_back(0.05 + 0.12 * static_cast<double>(j % 5));  // up to 0.53 rad/s
    }
  }
  void next(std::vector<imu::ImuSample>& s, std::int64_t k) {
    for (std::size_t j = 0; j < s.size(); ++j) {
      imu::Rng& r = rng[j];
      // A rate that changes sign now and then: the lanes leave the series at different updates.
      const double w = rate[j] * std::sin(0.01 * static_cast<double>(k) + static_cast<double>(j));
      s[j].dtheta = axis[j] * (w * dt) + Vec3(r.normal(), r.normal(), r.normal()) * 1e-7;
      s[j].dv = Vec3(0.01, -0.02, 9.79) * dt + Vec3(r.normal(), r.normal(), r.normal()) * 1e-5;
      s[j].index = k;
    }
  }
};

void expect_bitwise(const NavState& a, const NavState& b, const std::string& where) {
  ASSERT_EQ(a.index, b.index) << where;
  EXPECT_EQ(a.q_n_p.coeffs(), b.q_n_p.coeffs()) << where;
  EXPECT_EQ(a.v_n, b.v_n) << where;
  EXPECT_EQ(a.pos.lat, b.pos.lat) << where;
  EXPECT_EQ(a.pos.lon, b.pos.lon) << where;
  EXPECT_EQ(a.pos.h, b.pos.h) << where;
}

// Seeds at several latitudes moving at several speeds (each refreshes its Earth terms at its own
// updates), n seeds: not a multiple of any lane count, so the last lanes are padding.
std::vector<NavState> starts(std::size_t n) {
  std::vector<NavState> s(n);
  for (std::size_t j = 0; j < n; ++j) {
    s[j].q_n_p = m2q(rotation_matrix(Vec3(0.1, 1.0, 0.2 * j).normalized(), 0.3 * static_cast<double>(j)));
    s[j].v_n = Vec3(3.0 * j, -2.0 + j, 0.1 * j);
    s[j].pos = earth::Geodetic{(20.0 + 5.0 * j) * deg, (100.0 + j) * deg, 10.0 * j};
  }
  return s;
}

TEST(StrapdownBank, EachSeedIsItsOwnStrapdownBitForBit) {
  const std::vector<std::string> simds = StrapdownBank::available_simd();
  ASSERT_FALSE(simds.empty());
  EXPECT_EQ(simds.back(), "scalar");
  const std::size_t n = 11;
  for (const std::string& simd : simds)
    for (int per_update = 1; per_update <= 4; ++per_update)
      for (VerticalChannel vc : {VerticalChannel::kHold, VerticalChannel::kDamped, VerticalChannel::kFree}) {
        StrapdownOptions o;
        o.samples_per_update = per_update;
        o.vertical = vc;
        const std::vector<NavState> init = starts(n);
        StrapdownBank bank(init, 0.01, o, simd);
        EXPECT_EQ(bank.simd(), simd);
        EXPECT_EQ(bank.size(), n);
        std::vector<Strapdown> alone;
        for (const NavState& s : init) alone.emplace_back(s, 0.01, o);
        Synthetic gen(n);
        std::vector<imu::ImuSample> s(n);
        for (std::int64_t k = 1; k <= 2000; ++k) {
          gen.next(s, k);
          bool each = false;
          for (std::size_t j = 0; j < n; ++j) each = alone[j].push(s[j]);
          ASSERT_EQ(bank.push(s.data()), each);
          if (each && (k % 200 == 0 || k > 1990))
            for (std::size_t j = 0; j < n; ++j)
              expect_bitwise(bank.state(j), alone[j].state(),
                             simd + " n=" + std::to_string(per_update) + " vertical " +
                                 std::to_string(static_cast<int>(vc)) + " seed " + std::to_string(j) +
                                 " sample " + std::to_string(k));
          if (::testing::Test::HasFailure()) return;
        }
        // The seeds moved apart: the comparison is not of one navigator with itself.
        EXPECT_NE(bank.state(0).pos.lat, bank.state(1).pos.lat);
      }
}

TEST(StrapdownBank, BadInputIsNamed) {
  EXPECT_THAT([] { StrapdownBank({}, 0.01); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("at least one")));
  EXPECT_THAT([] { StrapdownBank(starts(2), 0.01, {}, "neon"); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("'neon' is not available")));
  std::vector<NavState> bad = starts(3);
  bad[2].pos.lat = 90.0 * deg;  // the scalar navigator's own check
  EXPECT_THAT([&] { StrapdownBank(bad, 0.01); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("pole")));
  StrapdownBank bank(starts(2), 0.01);
  EXPECT_THROW(bank.state(2), std::out_of_range);
}

}  // namespace
}  // namespace rinskit::nav
