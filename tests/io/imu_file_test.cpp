#include "rinskit/io/imu_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rinskit/imu/simulator.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"
#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ImuFile : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // gimbal: the records carry the encoder angles (9 columns in a binary log, else 7).
  static ImuHeader header(bool gimbal = true) {
    ImuHeader h;
    h.dt = 0.01;
    h.t0 = 0.0;
    h.site = earth::Geodetic{34.0 * units::deg, 108.9 * units::deg, 412.5};
    h.att0 = Vec3(1 * units::deg, -2 * units::deg, heading_to_yaw(30 * units::deg));
    h.scheme = "fan48";
    h.has_gimbal = gimbal;
    return h;
  }
  // n noisy samples from the simulator: full-precision values to round-trip.
  static std::vector<imu::ImuSample> samples(int n) {
    imu::BaseMotion b;
    b.position.lat = 34 * units::deg;
    imu::ImuSimulator sim(imu::RinsScenario(b, load_scheme("fan48")), load_error_model("fan2021-table6"));
    std::vector<imu::ImuSample> v(n);
    for (auto& s : v) sim.next(&s);
    return v;
  }
  void write_text(const std::string& p, const std::string& text) const { std::ofstream(p, std::ios::binary) << text; }
  std::string read_text(const std::string& p) const {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // The message of the InputError that reading every record of `p` throws.
  static std::string read_error(const std::function<std::unique_ptr<ImuReader>()>& open) {
    try {
      auto r = open();
      imu::ImuSample s;
      while (r->next(s)) {
      }
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string csv_error(const std::string& text) {
    write_text(path("bad.csv"), text);
    return read_error([&] { return open_imu_csv(path("bad.csv")); });
  }
  // No file other than the expected ones is left in the folder (no temporary files).
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  rinskit::test::TempDir tmp_{"imu_file_test"};
  const fs::path& dir_ = tmp_.path();
};

constexpr const char* kGoodHead =
    "# rinskit imu log 1\n# dt = 0.01 s\n# t0 = 0 s\n"
    "t [s],dtheta_x [rad],dtheta_y [rad],dtheta_z [rad],dv_x [m/s],dv_y [m/s],dv_z [m/s]\n";

TEST_F(ImuFile, CsvRoundTripIsExact) {
  const auto v = samples(1500);
  auto w = create_imu_log(path("a.csv"), header(), {{"errors", "fan2021-table6"}});
  for (const auto& s : v) w->write(s);
  EXPECT_FALSE(fs::exists(path("a.csv")));  // nothing before commit
  w->commit();
  EXPECT_EQ(w->count(), 1500);
  auto r = open_imu_csv(path("a.csv"));
  const ImuHeader& h = r->header();
  EXPECT_EQ(h.format, "csv");
  EXPECT_EQ(h.dt, 0.01);
  ASSERT_TRUE(h.site);
  EXPECT_NEAR(h.site->lat, 34.0 * units::deg, 1e-16);
  EXPECT_NEAR(h.site->h, 412.5, 0.0);
  ASSERT_TRUE(h.att0);
  EXPECT_NEAR(h.att0->z(), heading_to_yaw(30 * units::deg), 1e-16);
  EXPECT_EQ(h.scheme, "fan48");
  EXPECT_TRUE(h.has_gimbal);
  imu::ImuSample s;
  for (const auto& e : v) {
    ASSERT_TRUE(r->next(s));
    ASSERT_EQ(s.index, e.index);
    ASSERT_EQ(s.t, e.t);
    ASSERT_EQ(s.dtheta, e.dtheta);  // shortest round-trip text: bit-exact
    ASSERT_EQ(s.dv, e.dv);
    ASSERT_EQ(s.inner, e.inner);
    ASSERT_EQ(s.outer, e.outer);
  }
  EXPECT_FALSE(r->next(s));
  EXPECT_EQ(files(), std::vector<std::string>{"a.csv"});
}

TEST_F(ImuFile, BinRoundTripWithSidecarIsExact) {
  const auto v = samples(20000);  // more than one read chunk
  auto w = create_imu_log(path("a.bin"), header(false));
  for (const auto& s : v) w->write(s);
  w->commit();
  EXPECT_EQ(fs::file_size(path("a.bin")), 20000u * 56u);
  EXPECT_EQ(files(), (std::vector<std::string>{"a.bin", "a.bin.json"}));
  EXPECT_EQ(nlohmann::json::parse(read_text(path("a.bin.json")))["columns"],
            nlohmann::json({"t [s]", "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]", "dv_x [m/s]", "dv_y [m/s]",
                            "dv_z [m/s]"}));
  auto r = open_imu_bin(path("a.bin"));
  EXPECT_FALSE(r->header().has_gimbal);
  EXPECT_EQ(r->header().dt, 0.01);
  ASSERT_TRUE(r->header().site);
  EXPECT_NEAR(r->header().site->lon, 108.9 * units::deg, 1e-16);
  EXPECT_EQ(r->header().scheme, "fan48");
  imu::ImuSample s;
  for (const auto& e : v) {
    ASSERT_TRUE(r->next(s));
    ASSERT_EQ(s.index, e.index);
    ASSERT_EQ(s.t, e.t);
    ASSERT_EQ(s.dtheta, e.dtheta);
    ASSERT_EQ(s.dv, e.dv);
    ASSERT_FALSE(s.has_gimbal());
  }
  EXPECT_FALSE(r->next(s));
}

TEST_F(ImuFile, BinWithoutSidecarInfersOrTakesDt) {
  const auto v = samples(100);
  auto w = create_imu_bin(path("b.bin"), header(false));
  for (const auto& s : v) w->write(s);
  w->commit();
  fs::remove(path("b.bin.json"));
  auto r = open_imu_bin(path("b.bin"));
  EXPECT_NEAR(r->header().dt, 0.01, 1e-17);
  EXPECT_FALSE(r->header().site);
  imu::ImuSample s;
  int n = 0;
  while (r->next(s)) ++n;
  EXPECT_EQ(n, 100);
  BinReadOptions opt;
  opt.dt = 0.005;  // wrong: the stamps step 0.01 s
  // t0 defaults to t1 − dt, so the first record passes and the second one fails.
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("b.bin"), opt); }),
              HasSubstr("b.bin:2: field 'record 2': the sampling interval 0.01 s disagrees with dt = 0.005 s"));
  opt.require_sidecar = true;
  EXPECT_THROW(open_imu_bin(path("b.bin"), opt), InputError);
}

TEST_F(ImuFile, BinDtThatDisagreesWithStampsNamesTheRecord) {
  const auto v = samples(10);
  auto w = create_imu_bin(path("c.bin"), header(false));
  for (const auto& s : v) w->write(s);
  w->commit();
  fs::remove(path("c.bin.json"));
  BinReadOptions opt;
  opt.dt = 0.02;
  opt.t0 = 0.0;
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("c.bin"), opt); }),
              HasSubstr("c.bin:1: field 'record 1': the first time stamp is 0.01 s, but t0 + dt = 0.02 s"));
  opt.t0 = -0.01;  // first record passes, the second steps 0.01 s instead of 0.02 s
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("c.bin"), opt); }),
              HasSubstr("c.bin:2: field 'record 2': the sampling interval 0.01 s disagrees with dt = 0.02 s"));
}

// A log without a sidecar takes its start from the first stamp: a NaN there, or a stamp one
// dt before which overflows, is refused by name, not passed on as a header with no finite t0
// (fuzz findings, fuzz/regressions/imu_bin/).
TEST_F(ImuFile, BinWithoutSidecarRefusesAStartThatIsNotFinite) {
  auto write_raw = [&](std::initializer_list<double> stamps) {
    std::ofstream f(path("n.bin"), std::ios::binary | std::ios::trunc);
    for (double t : stamps) {
      const double rec[7] = {t, 0, 0, 0, 0, 0, 0};
      f.write(reinterpret_cast<const char*>(rec), sizeof rec);
    }
  };
  write_raw({std::numeric_limits<double>::quiet_NaN()});
  BinReadOptions opt;
  opt.dt = 0.01;
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("n.bin"), opt); }),
              HasSubstr("n.bin:1: field 'record 1': t is nan: time stamps must be finite"));
  write_raw({-1.7e308, 0.0});
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("n.bin")); }),
              HasSubstr("n.bin:1: field 'record 1': the log's start, one dt before its first time stamp (-1.7e+308 s - 1.7e+308 s), is not a finite time"));
}

TEST_F(ImuFile, BinBadInput) {
  const auto v = samples(10);
  auto w = create_imu_bin(path("d.bin"), header(false));
  for (const auto& s : v) w->write(s);
  w->commit();
  // Truncated: cut the last record short.
  fs::resize_file(path("d.bin"), 10 * 56 - 8);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin:10: field 'record 10': truncated: 552 bytes is not a whole number of 56-byte records"));
  // A whole record missing from the end: the sidecar's count disagrees.
  fs::resize_file(path("d.bin"), 9 * 56);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("truncated: the sidecar says 10 records, the file holds 9"));
  // A NaN and a time stamp that goes backwards.
  auto patch = [&](int record, int column, double value) {
    std::fstream f(path("d.bin"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((record - 1) * 56 + column * 8);
    f.write(reinterpret_cast<const char*>(&value), 8);
  };
  fs::remove(path("d.bin.json"));
  patch(4, 5, std::nan(""));
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin:4: field 'record 4': dv_y [m/s] is nan: values must be finite"));
  patch(4, 5, 0.0);
  patch(6, 0, 0.03);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin:6: field 'record 6': time goes backwards or repeats: 0.03 s after 0.05 s"));
  patch(6, 0, 0.09);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin:6: field 'record 6': time jumps by 0.04"));
  // A sidecar whose column units are wrong.
  patch(6, 0, 0.06);
  write_text(path("d.bin.json"),
             R"({"format": "rinskit-imu-bin", "columns": ["t [s]", "dtheta_x [deg]", "dtheta_y [rad]", "dtheta_z [rad]",
                 "dv_x [m/s]", "dv_y [m/s]", "dv_z [m/s]"], "dt_s": 0.01})");
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin.json: field 'columns[1]': expected 'dtheta_x [rad]'"));
  write_text(path("d.bin.json"), R"({"format": "rinskit-imu-bin", "columns": [], "dt_s": 0.01, "speed": 1})");
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }), HasSubstr("field 'speed': unknown key"));
  write_text(path("d.bin.json"), R"({"format": "rinskit-imu-bin", "columns": ["t [s]", "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]",
                 "dv_x [m/s]", "dv_y [m/s]", "dv_z [m/s]"], "dt_s": 0.01, "latitude_deg": -90.5,
                                     "longitude_deg": 0, "height_m": 0})");
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
              HasSubstr("d.bin.json: field 'latitude_deg': latitude -90.5 deg is outside [-90, 90] deg"));
  // A record count that is no whole number an int64 holds (it was cast unchecked).
  for (const char* bad : {"1e300", "-1", "2.5"}) {
    write_text(path("d.bin.json"),
               std::string(R"({"format": "rinskit-imu-bin", "columns": ["t [s]", "dtheta_x [rad]", "dtheta_y [rad]",
                 "dtheta_z [rad]", "dv_x [m/s]", "dv_y [m/s]", "dv_z [m/s]"], "dt_s": 0.01, "records": )") + bad + "}");
    EXPECT_THAT(read_error([&] { return open_imu_bin(path("d.bin")); }),
                HasSubstr("d.bin.json: field 'records': expected a whole number of records, got"))
        << bad;
  }
}

TEST_F(ImuFile, BinWithGimbalAnglesRoundTripIsExact) {
  // A header with gimbal angles: 9 float64 per record, the encoder angles last, as in the CSV.
  const auto v = samples(20000);  // more than one read chunk
  ASSERT_TRUE(v[100].has_gimbal());
  auto w = create_imu_log(path("g.bin"), header());
  for (const auto& s : v) w->write(s);
  w->commit();
  EXPECT_EQ(fs::file_size(path("g.bin")), 20000u * 72u);
  const auto side = nlohmann::json::parse(read_text(path("g.bin.json")));
  EXPECT_EQ(side["columns"], nlohmann::json({"t [s]", "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]", "dv_x [m/s]",
                                              "dv_y [m/s]", "dv_z [m/s]", "inner [rad]", "outer [rad]"}));
  EXPECT_EQ(side["records"], 20000);
  auto r = open_imu_bin(path("g.bin"));
  EXPECT_TRUE(r->header().has_gimbal);
  EXPECT_EQ(r->header().dt, 0.01);
  EXPECT_EQ(r->header().scheme, "fan48");
  imu::ImuSample s;
  for (const auto& e : v) {
    ASSERT_TRUE(r->next(s));
    ASSERT_EQ(s.index, e.index);
    ASSERT_EQ(s.t, e.t);
    ASSERT_EQ(s.dtheta, e.dtheta);
    ASSERT_EQ(s.dv, e.dv);
    ASSERT_EQ(s.inner, e.inner);  // bit-exact float64
    ASSERT_EQ(s.outer, e.outer);
  }
  EXPECT_FALSE(r->next(s));
  // The sidecar's t0 left out: it comes from the first 9-column record.
  auto j = side;
  j.erase("t0_s");
  write_text(path("g.bin.json"), j.dump());
  r = open_imu_bin(path("g.bin"));
  EXPECT_NEAR(r->header().t0, 0.0, 1e-15);
  int n = 0;
  while (r->next(s)) ++n;
  EXPECT_EQ(n, 20000);
}

TEST_F(ImuFile, BinWithGimbalAnglesBadInput) {
  const auto v = samples(10);
  auto w = create_imu_bin(path("e.bin"), header());
  for (const auto& s : v) w->write(s);
  w->commit();
  const std::string good = read_text(path("e.bin.json"));
  auto columns = [&](const nlohmann::json& c) {
    auto j = nlohmann::json::parse(good);
    j["columns"] = c;
    write_text(path("e.bin.json"), j.dump());
  };
  const nlohmann::json seven = {"t [s]",      "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]",
                                "dv_x [m/s]", "dv_y [m/s]",     "dv_z [m/s]"};
  // 8 columns: neither form.
  auto eight = seven;
  eight.push_back("inner [rad]");
  columns(eight);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin.json: field 'columns': expected the 7 column names with units (t, dtheta_xyz, dv_xyz) "
                        "or 9 (with 'inner [rad]', 'outer [rad]'), got 8 names"));
  // A wrong 9th name (the unit counts).
  auto nine = eight;
  nine.push_back("outer [deg]");
  columns(nine);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin.json: field 'columns[8]': expected 'outer [rad]' (name and unit), got \"outer [deg]\""));
  nine[7] = "outer [rad]";
  nine[8] = "inner [rad]";
  columns(nine);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin.json: field 'columns[7]': expected 'inner [rad]' (name and unit), got \"outer [rad]\""));
  // The 9-column records read as 7: 720 bytes are not whole 56-byte records.
  columns(seven);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin:13: field 'record 13': truncated: 720 bytes is not a whole number of 56-byte records "
                        "(7 float64)"));
  // Truncation in units of the file's own 72-byte records.
  write_text(path("e.bin.json"), good);
  EXPECT_EQ(read_error([&] { return open_imu_bin(path("e.bin")); }), "(no error)");
  fs::resize_file(path("e.bin"), 10 * 72 - 8);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin:10: field 'record 10': truncated: 712 bytes is not a whole number of 72-byte records "
                        "(9 float64)"));
  fs::resize_file(path("e.bin"), 9 * 72);
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin:10: field 'record 10': truncated: the sidecar says 10 records, the file holds 9"));
  // A non-finite gimbal angle names the record and the column.
  w = create_imu_bin(path("e.bin"), header());
  for (const auto& s : v) w->write(s);
  w->commit();
  auto patch = [&](int record, int column, double value) {
    std::fstream f(path("e.bin"), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((record - 1) * 72 + column * 8);
    f.write(reinterpret_cast<const char*>(&value), 8);
  };
  patch(4, 7, std::nan(""));
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin:4: field 'record 4': inner [rad] is nan: values must be finite"));
  patch(4, 7, 0.0);
  patch(7, 8, -std::numeric_limits<double>::infinity());
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("e.bin")); }),
              HasSubstr("e.bin:7: field 'record 7': outer [rad] is -inf: values must be finite"));
  // A gimbal header whose samples lack the angles writes NaN, which the reader refuses (as the CSV's).
  w = create_imu_bin(path("f.bin"), header());
  imu::ImuSample s = v[0];
  s.inner = s.outer = std::numeric_limits<double>::quiet_NaN();
  w->write(s);
  w->commit();
  EXPECT_THAT(read_error([&] { return open_imu_bin(path("f.bin")); }),
              HasSubstr("f.bin:1: field 'record 1': inner [rad] is nan: values must be finite"));
}

TEST_F(ImuFile, RejectedBinaryLogsLeaveNoFileOpen) {
  // Fuzz finding: the reader held its FILE* raw, and a constructor that throws runs no
  // destructor, so every rejected binary log leaked a descriptor until "Too many open files".
  auto w = create_imu_bin(path("d.bin"), header());
  for (const auto& s : samples(3)) w->write(s);
  w->commit();
  auto open_files = [] {
    long n = 0;
    for (const auto& e : fs::directory_iterator("/proc/self/fd")) n += !e.path().empty();
    return n;
  };
  std::ofstream(path("d.bin.json")) << "{ not json";
  const long before = open_files();
  for (int i = 0; i < 50; ++i) EXPECT_THROW(open_imu_bin(path("d.bin")), InputError);
  fs::remove(path("d.bin.json"));
  BinReadOptions need;
  need.require_sidecar = true;
  for (int i = 0; i < 50; ++i) EXPECT_THROW(open_imu_bin(path("d.bin"), need), InputError);
  EXPECT_EQ(open_files(), before);
}

TEST_F(ImuFile, CsvBadInputNamesFileLineAndRecord) {
  const std::string r1 = "0.01,0,0,0,0,0,0.098\n", r2 = "0.02,0,0,0,0,0,0.098\n";
  EXPECT_EQ(csv_error(std::string(kGoodHead) + r1 + r2), "(no error)");
  // Truncated: the last line has no end of line.
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + "0.02,0,0,0,0,0,0.09"),
              HasSubstr("bad.csv:6: field 'record 2': the last line has no end of line: the file is truncated"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + "0.02,0,0,0\n"),
              HasSubstr("bad.csv:6: field 'record 2': expected 7 fields, got 4"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + "0.02,0,x1,0,0,0,0\n"),
              HasSubstr("bad.csv:6: field 'record 2': field 3 'x1' is not a number"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + "0.02,0,nan,0,0,0,0\n"),
              HasSubstr("bad.csv:6: field 'record 2': field 3 is nan: values must be finite"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r2 + r1),
              HasSubstr("bad.csv:5: field 'record 1': the first time stamp is 0.02 s, but t0 + dt = 0.01 s"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + r2 + r1),
              HasSubstr("bad.csv:7: field 'record 3': time goes backwards or repeats: 0.01 s after 0.02 s"));
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + r2 + "0.06,0,0,0,0,0,0\n"),
              HasSubstr("bad.csv:7: field 'record 3': time jumps by 0.04 s from 0.02 s (about 3 records missing"));
  // A jump beyond any integer number of records (fuzz finding: the count overflowed).
  EXPECT_THAT(csv_error(std::string(kGoodHead) + r1 + r2 + "1e300,0,0,0,0,0,0\n"),
              HasSubstr("bad.csv:7: field 'record 3': time jumps by 1e+300 s from 0.02 s (about 1e+302 records missing"));
  // A header dt that disagrees with the time stamps (they step 0.01 s).
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.005 s\n# t0 = 0.005 s\n"
                        "t [s],dtheta_x [rad],dtheta_y [rad],dtheta_z [rad],dv_x [m/s],dv_y [m/s],dv_z [m/s]\n" +
                        r1 + r2),
              HasSubstr("bad.csv:6: field 'record 2': the sampling interval 0.01 s disagrees with dt = 0.005 s"));
  // Header units missing or wrong.
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01\n"), HasSubstr("bad.csv:2: field 'dt': '0.01' has no unit"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 m\n"), HasSubstr("bad.csv:2: field 'dt': unit 'm'"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 s\n# latitude = 34\n"),
              HasSubstr("bad.csv:3: field 'latitude': '34' has no unit"));
  // A site beyond the poles (fuzz/regressions/imu_csv/): accepted before, a NaN later.
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 s\n# latitude = 96 deg\n"),
              HasSubstr("bad.csv:3: field 'latitude': latitude 96 deg is outside [-90, 90] deg"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# t0 = 0 s\nt [s]\n"),
              HasSubstr("field 'dt': the header states no sampling"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 s\n"
                        "t [s],dtheta_x,dtheta_y [rad],dtheta_z [rad],dv_x [m/s],dv_y [m/s],dv_z [m/s]\n"),
              HasSubstr("bad.csv:3: field 'column 2': expected 'dtheta_x [rad]' (name and unit), got 'dtheta_x'"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 s\n"
                        "t [s],dtheta_x [rad],dtheta_y [rad],dtheta_z [rad],dv_x [m/s],dv_y [m/s],dv_z [m/s^2]\n"),
              HasSubstr("field 'column 7': expected 'dv_z [m/s]'"));
  EXPECT_THAT(csv_error("t,dtheta\n"), HasSubstr("bad.csv:1: not a rinskit IMU CSV log"));
  EXPECT_THAT(csv_error("# rinskit imu log 1\n# dt = 0.01 s\n"), HasSubstr("without a column line"));
  EXPECT_THAT(read_error([&] { return open_imu_csv(path("missing.csv")); }), HasSubstr("cannot open"));
}

TEST_F(ImuFile, CsvGimbalColumnsInDegrees) {
  const std::string text = std::string("# rinskit imu log 1\n# dt = 0.01 s\n") +
                           "t [s],dtheta_x [rad],dtheta_y [rad],dtheta_z [rad],dv_x [m/s],dv_y [m/s],dv_z [m/s],"
                           "inner [deg],outer [deg]\n0.01,0,0,0,0,0,0,90,-45\n";
  write_text(path("g.csv"), text);
  auto r = open_imu_csv(path("g.csv"));
  imu::ImuSample s;
  ASSERT_TRUE(r->next(s));
  EXPECT_NEAR(s.inner, units::pi / 2, 1e-16);
  EXPECT_NEAR(s.outer, -units::pi / 4, 1e-16);
}

TEST_F(ImuFile, UncommittedWritersLeaveNothing) {
  {
    auto w = create_imu_log(path("x.csv"), header());
    w->write(samples(1)[0]);
    auto b = create_imu_log(path("x.bin"), header());
    TruthWriter t(path("t.csv"), header(), 10);
    EXPECT_EQ(files().size(), 4u);  // the temporary files, hidden
  }                                 // destroyed without commit, as when a run fails
  EXPECT_TRUE(files().empty());
  EXPECT_THROW(create_imu_log(path("x.txt"), header()), InputError);
  EXPECT_THROW(create_imu_log((dir_ / "no-such-dir" / "x.csv").string(), header()), InputError);
}

TEST_F(ImuFile, TruthWriterDecimatesAndWritesQuaternions) {
  imu::BaseMotion b;
  b.position.lat = 34 * units::deg;
  b.heading = 30 * units::deg;
  const imu::RinsScenario sc(b, load_scheme("fan48"));
  TruthWriter t(path("t.csv"), header(), 100);
  int written = 0;
  for (std::int64_t k = 1; k <= 1000; ++k)
    if (t.wants(k)) {
      t.write(sc.at(k * 0.01));
      ++written;
    }
  t.commit();
  EXPECT_EQ(written, 10);
  const std::string text = read_text(path("t.csv"));
  EXPECT_THAT(text, HasSubstr("t [s],q_n_p_w,q_n_p_x,q_n_p_y,q_n_p_z,q_n_b_w"));
  EXPECT_THAT(text, HasSubstr("# every 100 samples"));
  // The line at t = 1 s: heading 30 deg, inner gimbal 5 deg into the first rotation (0.5·a·t²).
  const auto pos = text.find("\n1,");
  ASSERT_NE(pos, std::string::npos);
  std::stringstream line(text.substr(pos + 1, text.find('\n', pos + 1) - pos - 1));
  std::vector<double> v;
  for (std::string f; std::getline(line, f, ',');) v.push_back(std::stod(f));
  ASSERT_EQ(v.size(), 20u);
  EXPECT_NEAR(v[11], 30.0, 1e-12);  // body heading [deg]
  EXPECT_NEAR(v[18], 5.0, 1e-12);   // inner [deg]
  const Quat qp(v[1], v[2], v[3], v[4]);
  EXPECT_NEAR(qp.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace rinskit::io
