#include "rinskit/io/nav_output.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A fresh folder `name` inside this process's own temporary folder.
fs::path dir(const std::string& name) {
  static const rinskit::test::TempDir root("navout");
  const fs::path d = root.path() / name;
  fs::create_directories(d);
  return d;
}

long count_files(const fs::path& d) {
  long n = 0;
  for (const auto& e : fs::directory_iterator(d)) n += e.is_regular_file();
  return n;
}

TEST(NavCsvWriter, AppearsOnlyOnCommit) {
  const fs::path d = dir("atomic");
  {
    NavCsvWriter w((d / "a.csv").string(), NavFrame::kEnu, false);
    w.write(NavRecord{});
  }  // destroyed without commit: nothing left
  EXPECT_EQ(count_files(d), 0);
  NavCsvWriter w((d / "b.csv").string(), NavFrame::kEnu, false);
  w.commit();
  EXPECT_EQ(count_files(d), 1);
  EXPECT_THROW(NavCsvWriter("/nonexistent-dir/x.csv", NavFrame::kEnu, false), InputError);
}

TEST(NavCsvWriter, NedColumnsAndEmptyErrorsWithoutReference) {
  const fs::path d = dir("csv");
  const std::string p = (d / "n.csv").string();
  NavCsvWriter w(p, NavFrame::kNed, true);
  NavRecord r;
  r.t = 1.0;
  r.pos = {0.5, 1.0, 10.0};
  r.v_n = Vec3(1.0, 2.0, 3.0);  // E, N, U
  w.write(r);
  r.has_error = true;
  r.dpos_enu = Vec3(4.0, 5.0, 6.0);
  w.write(r);
  w.commit();
  std::ifstream in(p);
  std::string h, a, b;
  std::getline(in, h);
  std::getline(in, a);
  std::getline(in, b);
  EXPECT_THAT(h, HasSubstr("vN [m/s],vE [m/s],vD [m/s]"));
  EXPECT_THAT(a, HasSubstr(",2.000000,1.000000,-3.000000,"));  // N, E, D
  EXPECT_THAT(a, HasSubstr(",,,,,,"));
  EXPECT_THAT(b, HasSubstr("5.000000e+00,4.000000e+00,-6.000000e+00"));
}

TEST(TruthCsvReader, ReadsColumnsByNameWithUnits) {
  const fs::path d = dir("truth");
  std::ofstream(d / "t.csv")
      << "# truth\n"
      << "t [s], lat [deg], lon [deg], h [m], vE [m/s], vN [m/s], vU [m/s], pitch [deg], "
         "roll [deg], heading [deg], extra [m]\n"
      << "0.5, 30, 114, 50, 0.1, 0.2, 0.3, 1, 2, 90, 7\n";
  TruthCsvReader r((d / "t.csv").string());
  TruthRecord t;
  ASSERT_TRUE(r.next(t));
  EXPECT_DOUBLE_EQ(t.t, 0.5);
  ASSERT_TRUE(t.pos && t.v_n && t.C_n_b);
  EXPECT_DOUBLE_EQ(t.pos->lat, 30.0 * units::deg);
  EXPECT_DOUBLE_EQ(t.v_n->y(), 0.2);
  const Vec3 att = m2a(*t.C_n_b);
  EXPECT_NEAR(att.z(), -90.0 * units::deg, 1e-12);  // heading 90° = yaw −90°
  EXPECT_FALSE(t.C_n_p);
  EXPECT_FALSE(r.next(t));
}

TEST(TruthCsvReader, BadInputNamesFileLineAndColumn) {
  const fs::path d = dir("truthbad");
  std::ofstream(d / "nounit.csv") << "t [s],lat,lon [deg],h [m]\n0,1,2,3\n";
  try {
    TruthCsvReader r((d / "nounit.csv").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nounit.csv:1: field 'lat'"));
  }
  std::ofstream(d / "bad.csv") << "t [s],lat [deg],lon [deg],h [m]\n0,1,2,3\n1,nan,2,3\n";
  TruthCsvReader r((d / "bad.csv").string());
  TruthRecord t;
  EXPECT_TRUE(r.next(t));
  try {
    r.next(t);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.csv:3: field 'column 2': 'nan' is not a finite number"));
  }
  std::ofstream(d / "notime.csv") << "lat [deg]\n1\n";
  EXPECT_THROW(TruthCsvReader((d / "notime.csv").string()), InputError);
}

TEST(TruthCsvReader, ZeroQuaternionsAndLatitudesBeyondThePolesAreRejected) {
  // Inputs crafted for the fuzz target (fuzz/regressions/truth_csv/): a zero quaternion became the identity attitude without a word, and a latitude
  // of 1e308 deg passed into the error computations.
  const fs::path d = dir("truthrange");
  auto error_of_row = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name) << text;
    try {
      TruthCsvReader r((d / name).string());
      TruthRecord t;
      while (r.next(t)) {
      }
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of_row("q0.csv", "t [s],q_n_b_w,q_n_b_x,q_n_b_y,q_n_b_z\n0,0,0,0,0\n"),
              HasSubstr("q0.csv:2: field 'column 2': the quaternion has norm 0, expected 1"));
  EXPECT_THAT(error_of_row("qp.csv", "t [s],q_n_p_w,q_n_p_x,q_n_p_y,q_n_p_z\n0,1,0,0,0\n1,2,0,0,0\n"),
              HasSubstr("qp.csv:3: field 'column 2': the quaternion has norm 2, expected 1"));
  EXPECT_THAT(error_of_row("lat.csv", "t [s],lat [deg],lon [deg],h [m]\n0,1e308,0,0\n"),
              HasSubstr("lat.csv:2: field 'column 2': latitude 1e+308 deg is outside [-90, 90] deg"));
  // Six digits, as other tools write them, still pass.
  EXPECT_EQ(error_of_row("ok.csv", "t [s],q_n_b_w,q_n_b_x,q_n_b_y,q_n_b_z\n0,0.707107,0,0,0.707107\n"), "no error");
}

}  // namespace
}  // namespace rinskit::io
