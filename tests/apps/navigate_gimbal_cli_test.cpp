// rinskit navigate on a turning IMU's log (encoder angles, scheme in the header) without a truth:
// the static-start reference and the first CSV row use the body attitude, not the IMU's.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace {

TEST(NavigateGimbalCli, StaticStartReferenceIsTheBodyAttitude) {
  rinskit::test::TempDir d("navigate_gimbal");
  // fan48 turns from t = 0; at the end of the 5-minute alignment the IMU is far from its start.
  auto r = rinskit::test::run_cli("simulate --errors perfect --noise off --duration 8min --latitude 34 --heading 30 --out " +
                                  d / "sim.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  r = rinskit::test::run_cli("navigate " + d / "sim.csv" + " --out " + d / "nav.csv" + " --summary " + d / "s.json" +
                             " --output-rate '0.1 Hz'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(rinskit::test::read_file(d / "s.json"));
  EXPECT_EQ(j["reference"].get<std::string>().rfind("static start", 0), 0u);
  // A perfect IMU on a static base: the body does not move, so the attitude error stays at the
  // alignment's level (measured 5e-6 arcsec). With the IMU's attitude as the reference it was
  // the gimbal's rotation since the alignment, up to 180 deg.
  EXPECT_LT(j["max_attitude_error_arcsec"].get<double>(), 0.01);
  // The first row is the state at the end of the alignment with the gimbal attitude of that time.
  std::istringstream csv(rinskit::test::read_file(d / "nav.csv"));
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  const auto names = rinskit::test::csv_cells(header), row = rinskit::test::csv_cells(first);
  ASSERT_EQ(names.size(), row.size());
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "t [s]") EXPECT_NEAR(std::stod(row[i]), 300.0, 1e-9);
    if (names[i] == "pitch [deg]") EXPECT_NEAR(std::stod(row[i]), 0.0, 1e-4);
    if (names[i] == "roll [deg]") EXPECT_NEAR(std::stod(row[i]), 0.0, 1e-4);
    if (names[i] == "heading [deg]") EXPECT_NEAR(std::stod(row[i]), 30.0, 1e-4);
  }
}

}  // namespace
