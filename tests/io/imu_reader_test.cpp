#include "rinskit/io/imu_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {
using ::testing::HasSubstr;

TEST(ImuReader, DispatchesPsinsByExtension) {
  const auto rd = open_imu_log(rinskit::test::recording("lasergyro.imu"));
  EXPECT_EQ(rd->header().format, "psins-imu");
  EXPECT_NEAR(rd->header().dt, 0.01, 1e-12);
}

TEST(ImuReader, DispatchesCsvByExtensionAndByContent) {
  const rinskit::test::TempDir tmp("imu_reader_test");
  const auto& dir = tmp.path();
  ImuHeader h;
  h.dt = 0.01;
  const std::string csv = (dir / "log.csv").string();
  {
    auto w = create_imu_csv(csv, h);
    imu::ImuSample s;
    for (int k = 1; k <= 3; ++k) {
      s.index = k;
      s.t = 0.01 * k;
      w->write(s);
    }
    w->commit();
  }
  EXPECT_EQ(open_imu_log(csv)->header().format, "csv");
  const std::string noext = (dir / "log").string();
  std::filesystem::copy_file(csv, noext, std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(open_imu_log(noext)->header().format, "csv");
}

TEST(ImuReader, UnknownTypeAndMissingFileAreClearErrors) {
  try {
    open_imu_log("/nonexistent/x.imu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/x.imu"));
  }
  const rinskit::test::TempDir tmp("imu_reader_unknown");
  const auto p = tmp.path() / "unknown.dat";
  std::ofstream(p) << "hello\n";
  try {
    open_imu_log(p.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown IMU log type"));
  }
}

}  // namespace
}  // namespace rinskit::io
