#include "rinskit/io/imu_memory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// n samples with awkward values (not round in binary), t = k·dt + 0.37 s.
struct Rows {
  std::vector<double> t, dth, dv;
  explicit Rows(int n, double dt = 0.005) {
    for (int k = 1; k <= n; ++k) {
      t.push_back(0.37 + k * dt);
      for (int i = 0; i < 3; ++i) {
        dth.push_back(std::sin(0.1 * k + i) * 1e-5 / 3.0);
        dv.push_back(std::cos(0.2 * k + i) * 0.049 / 7.0);
      }
    }
  }
  ImuArrays arrays() const { return {static_cast<std::int64_t>(t.size()), t.data(), dth.data(), dv.data()}; }
};

// The same numbers as a .bin file without a sidecar (float64 rows t, dθ, dv).
void write_bin(const std::string& path, const Rows& r) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double row[7] = {r.t[k], r.dth[3 * k], r.dth[3 * k + 1], r.dth[3 * k + 2], r.dv[3 * k], r.dv[3 * k + 1],
                           r.dv[3 * k + 2]};
    std::fwrite(row, sizeof(double), 7, f);
  }
  std::fclose(f);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(MemoryImuLog, YieldsExactlyWhatTheBinReaderYieldsOfTheSameNumbers) {
  test::TempDir dir("imu_memory");
  const Rows r(2500);
  const std::string path = (dir.path() / "same.bin").string();
  write_bin(path, r);
  auto file = open_imu_bin(path);
  const MemoryImuLog mem(r.arrays(), ImuHeader{}, std::nullopt, "arrays");
  EXPECT_TRUE(same_bits(mem.header().dt, file->header().dt));
  EXPECT_TRUE(same_bits(mem.header().t0, file->header().t0));
  EXPECT_EQ(mem.header().format, "arrays");
  for (int pass = 0; pass < 2; ++pass) {  // every open() reads from the start again
    auto a = mem.open();
    auto b = pass == 0 ? std::move(file) : open_imu_bin(path);
    imu::ImuSample x, y;
    std::int64_t n = 0;
    while (b->next(y)) {
      ASSERT_TRUE(a->next(x));
      ++n;
      ASSERT_EQ(x.index, y.index);
      ASSERT_TRUE(same_bits(x.t, y.t));
      for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(same_bits(x.dtheta(i), y.dtheta(i)));
        ASSERT_TRUE(same_bits(x.dv(i), y.dv(i)));
      }
      EXPECT_FALSE(x.has_gimbal());
    }
    EXPECT_FALSE(a->next(x));
    EXPECT_EQ(n, 2500);
  }
}

TEST(MemoryImuLog, AGivenRateSetsDtAndMustAgreeWithTheTimeStamps) {
  const Rows r(100, 0.01);
  const MemoryImuLog ok(r.arrays(), ImuHeader{}, 0.01, "a");
  EXPECT_EQ(ok.header().dt, 0.01);
  EXPECT_EQ(ok.header().t0, r.t[0] - 0.01);
  EXPECT_THAT([&] { MemoryImuLog(r.arrays(), ImuHeader{}, 0.005, "a"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("rate"), HasSubstr("disagree"))));
  EXPECT_THAT([&] { MemoryImuLog(r.arrays(), ImuHeader{}, -1.0, "a"); },
              ThrowsMessage<InputError>(HasSubstr("rate")));
}

TEST(MemoryImuLog, BadArraysFailAtOnceNamingTheField) {
  Rows r(50);
  r.dv[3 * 20 + 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { MemoryImuLog(r.arrays(), ImuHeader{}, std::nullopt, "rec"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("rec"), HasSubstr("'dv'"), HasSubstr("dv[20, 2] is nan"))));
  Rows back(50);
  back.t[30] = back.t[29];
  EXPECT_THAT([&] { MemoryImuLog(back.arrays(), ImuHeader{}, std::nullopt, "rec"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("'t'"), HasSubstr("t[30]"), HasSubstr("repeats"))));
  Rows jump(50);
  for (std::size_t k = 40; k < jump.t.size(); ++k) jump.t[k] += 1.0;
  EXPECT_THAT([&] { MemoryImuLog(jump.arrays(), ImuHeader{}, std::nullopt, "rec"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("'t'"), HasSubstr("t[40]"))));
  const Rows one(1);
  EXPECT_THAT([&] { MemoryImuLog(one.arrays(), ImuHeader{}, std::nullopt, "rec"); },
              ThrowsMessage<InputError>(HasSubstr("fewer than two samples")));
  EXPECT_EQ(MemoryImuLog(one.arrays(), ImuHeader{}, 0.005, "rec").size(), 1);
}

}  // namespace
}  // namespace rinskit::io
