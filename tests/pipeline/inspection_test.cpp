// pipeline::inspect_log and its JSON document on files the test writes.
#include "rinskit/pipeline/inspection.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::pipeline {
namespace {

// 20 s of a level IMU at rest, noise free (every block's MAD is 0), with one gyro spike at
// t = 5 s and stamps that repeat at record 1200.
std::string write_log(const test::TempDir& d) {
  io::ImuHeader h;
  h.dt = 0.01;
  const std::string path = d / "rest.csv";
  auto w = io::create_imu_csv(path, h);
  for (int k = 1; k <= 2000; ++k) {
    imu::ImuSample s;
    s.index = k;
    s.t = (k == 1200 ? k - 1 : k) * 0.01;
    s.dtheta = Vec3(0.0, 6e-7, 5e-7);
    s.dv = Vec3(0.0, 0.0, 0.098);
    if (k == 500) s.dtheta.x() = 20.0 * units::deg * 0.01;
    w->write(s);
  }
  w->commit();
  return path;
}

TEST(Inspection, TheDocumentNamesItsSchemaAndUnitsAndHoldsNoInfinity) {
  const test::TempDir d("inspection");
  const LogInspection li = inspect_log(write_log(d), "");
  EXPECT_EQ(li.format, "csv");
  EXPECT_EQ(li.result.repeated, 1);
  EXPECT_EQ(li.result.spike_count, 1);
  const nlohmann::ordered_json j = inspection_json(li);
  EXPECT_EQ(j["schema"], "rinskit.inspection/1");
  EXPECT_EQ(j["sound"], false);
  EXPECT_EQ(j["time"]["repeated"], 1);
  EXPECT_EQ(j["time"]["faults"][0]["kind"], "repeated");
  EXPECT_EQ(j["time"]["faults"][0]["record"], 1200);
  ASSERT_EQ(j["spikes"].size(), 1u);
  EXPECT_EQ(j["spikes"][0]["channel"], "gyro x");
  EXPECT_NEAR(j["spikes"][0]["value_deg_per_s"].get<double>(), 20.0, 1e-9);
  EXPECT_TRUE(j["spikes"][0]["robust_sigmas"].is_null());  // MAD 0: infinite, not written as such
  EXPECT_EQ(j["turns"].size(), 0u);
  EXPECT_FALSE(j.contains("scheme"));
  // Parses back: no NaN or infinity in the text.
  const std::string text = j.dump();
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_NO_THROW((void)nlohmann::json::parse(text));
}

TEST(Inspection, AnUnknownSchemeIsAnInputError) {
  const test::TempDir d("inspection_scheme");
  EXPECT_THROW(inspect_log(write_log(d), "no-such-scheme"), io::InputError);
}

}  // namespace
}  // namespace rinskit::pipeline
