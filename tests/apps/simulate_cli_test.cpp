// rinskit simulate, run as a user runs it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rinskit/io/imu_file.hpp"
#include "support/cli.hpp"

namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Result {
  int code;
  std::string out, err;
};

class SimulateCli : public ::testing::Test {
 protected:
  std::string path(const std::string& n) const { return (dir_ / n).string(); }

  Result run(const std::string& args) const {
    const rinskit::test::CliResult r = rinskit::test::run_cli("simulate " + args);
    return Result{r.code, r.out, r.err};
  }
  static std::string read(const std::string& p) { return rinskit::test::read_file(p); }
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  rinskit::test::TempDir tmp_{"simulate_cli"};
  const fs::path& dir_ = tmp_.path();
};

TEST_F(SimulateCli, WritesLogTruthAndSummary) {
  const Result r =
      run("--duration 30s --out " + path("a.csv") + " --truth " + path("t.csv") + " --summary " + path("s.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("simulated 3000 samples"));
  auto reader = rinskit::io::open_imu_csv(path("a.csv"));
  EXPECT_EQ(reader->header().scheme, "fan48");
  ASSERT_TRUE(reader->header().site);
  EXPECT_NEAR(reader->header().site->lat, 34.0 * 3.14159265358979323846 / 180, 1e-15);
  rinskit::imu::ImuSample s;
  int n = 0;
  while (reader->next(s)) ++n;
  EXPECT_EQ(n, 3000);
  const auto j = nlohmann::json::parse(read(path("s.json")));
  EXPECT_EQ(j["samples"], 3000);
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["errors"], "fan2021-table6");
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(j["scheme_period_s"].get<double>(), 960.0);
  EXPECT_NE(std::find(j["error_terms"].begin(), j["error_terms"].end(), "gyro.angle_random_walk"),
            j["error_terms"].end());
  // The truth at 1 Hz plus the initial line: 31 records after the header.
  const std::string truth = read(path("t.csv"));
  int lines = 0;
  for (std::size_t p = 0; (p = truth.find('\n', p)) != std::string::npos; ++p) ++lines;
  int header = 0;
  for (std::size_t p = 0; p < truth.size() && (truth[p] == '#' || truth.compare(p, 5, "t [s]") == 0);
       p = truth.find('\n', p) + 1)
    ++header;
  EXPECT_EQ(lines - header, 31);
}

TEST_F(SimulateCli, SeedsReproduceAndDiffer) {
  ASSERT_EQ(run("--duration 5s --seed 7 --out " + path("a.bin")).code, 0);
  ASSERT_EQ(run("--duration 5s --seed 7 --out " + path("b.bin")).code, 0);
  ASSERT_EQ(run("--duration 5s --seed 8 --out " + path("c.bin")).code, 0);
  ASSERT_EQ(run("--duration 5s --seed 7 --noise off --out " + path("d.bin")).code, 0);
  EXPECT_EQ(read(path("a.bin")), read(path("b.bin")));
  EXPECT_NE(read(path("a.bin")), read(path("c.bin")));
  EXPECT_NE(read(path("a.bin")), read(path("d.bin")));
  EXPECT_TRUE(fs::exists(path("a.bin.json")));
  EXPECT_EQ(fs::file_size(path("a.bin")), 500u * 72u);  // 9 float64: the gimbal angles too
}

TEST_F(SimulateCli, BinLogCarriesTheGimbalAnglesAsTheCsvDoes) {
  // The same run to .bin and .csv: the binary log has the encoder angles too (9 columns), its
  // records are the CSV's numbers bit for bit, and a navigation of either gives the same summary.
  ASSERT_EQ(run("--scheme fan48 --duration 30s --out " + path("a.bin") + " --truth " + path("t.csv")).code, 0);
  ASSERT_EQ(run("--scheme fan48 --duration 30s --out " + path("a.csv")).code, 0);
  const auto side = nlohmann::json::parse(read(path("a.bin.json")));
  ASSERT_EQ(side["columns"].size(), 9u);
  EXPECT_EQ(side["columns"][7], "inner [rad]");
  EXPECT_EQ(side["columns"][8], "outer [rad]");
  auto b = rinskit::io::open_imu_bin(path("a.bin"));
  auto c = rinskit::io::open_imu_csv(path("a.csv"));
  EXPECT_TRUE(b->header().has_gimbal);
  rinskit::imu::ImuSample x, y;
  int n = 0, turned = 0;
  while (b->next(x)) {
    ASSERT_TRUE(c->next(y));
    ASSERT_EQ(x.t, y.t);
    ASSERT_EQ(x.dtheta, y.dtheta);
    ASSERT_EQ(x.dv, y.dv);
    ASSERT_EQ(x.inner, y.inner);
    ASSERT_EQ(x.outer, y.outer);
    turned += x.inner != 0.0 || x.outer != 0.0;
    ++n;
  }
  EXPECT_FALSE(c->next(y));
  EXPECT_EQ(n, 3000);
  EXPECT_GT(turned, 0);  // fan48 turns the IMU from the start: the angles are not all zero
  for (const char* log : {"a.bin", "a.csv"}) {
    const auto r = rinskit::test::run_cli("navigate " + path(log) + " --init truth --truth " + path("t.csv") +
                                          " --summary " + path(std::string("nav-") + log + ".json"));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  // The same numbers; only the record's name, and the request that names it, differ.
  nlohmann::json bin = nlohmann::json::parse(read(path("nav-a.bin.json"))),
                 csv = nlohmann::json::parse(read(path("nav-a.csv.json")));
  EXPECT_EQ(bin["record"], "a.bin");
  EXPECT_EQ(csv["record"], "a.csv");
  for (nlohmann::json* j : {&bin, &csv}) {
    j->erase("record");
    j->erase("request");
  }
  EXPECT_EQ(bin, csv);
}

TEST_F(SimulateCli, ConfigFileAndFlagsOverrideIt) {
  std::ofstream(path("run.toml"))
      << "scheme = \"yuan16\"\nerrors = \"perfect\"\nduration = \"10 s\"\n"
         "rate = \"50 Hz\"\nseed = 3\n[site]\nlatitude = \"45 deg\"\n"
         "[timing]\ndwell = \"20 s\"\n[sway]\npitch = { amplitude = \"2 deg\", period = \"9 s\" }\n";
  const Result r = run("--config " + path("run.toml") + " --rate 20 --summary " + path("s.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(read(path("s.json")));
  EXPECT_EQ(j["samples"], 200);  // 10 s from the file at 20 Hz from the flag
  EXPECT_EQ(j["scheme"], "yuan16");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_DOUBLE_EQ(j["latitude_deg"].get<double>(), 45.0);
  EXPECT_EQ(j["swaying"], true);
  EXPECT_TRUE(j["error_terms"].empty());  // the perfect IMU
  // yuan16: 16 rotations of 180° at 10°/s, 10°/s² (19 s each) with the file's 20 s dwell.
  EXPECT_NEAR(j["scheme_period_s"].get<double>(), 16 * (19.0 + 20.0), 1e-9);
}

TEST_F(SimulateCli, BadInputIsOneLineAndExitsOneWithNothingWritten) {
  const std::string out = " --out " + path("x.csv");
  Result r = run("--duration 5" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("rinskit: error: command line: field '--duration': '5' has no unit"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  r = run("--duration 5s --latitude 95" + out);  // a bare number is degrees, out of range here
  EXPECT_THAT(r.err, HasSubstr("field '--latitude'"));
  r = run("--duration 5s --latitude 34furlong" + out);
  EXPECT_THAT(r.err, HasSubstr("field '--latitude'"));
  r = run("--duration 5s --errors nonesuch" + out);
  EXPECT_THAT(r.err, HasSubstr("nonesuch: no such built-in error model or file"));
  r = run("--duration 5s --error-terms gyro.bias,gyro.bais" + out);
  EXPECT_THAT(r.err, HasSubstr("field '--error-terms'"));
  r = run("--duration 5s --noise maybe" + out);
  EXPECT_THAT(r.err, HasSubstr("field '--noise': expected on or off"));
  r = run("--duration 5s --sway-roll 3deg" + out);
  EXPECT_THAT(r.err, HasSubstr("field '--sway-roll': expected AMPLITUDE,PERIOD"));
  r = run("--duration 5s --turn-rate 0deg/s" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("command line: field '--turn-rate / timing.turn_rate': scheme fan48: expected a positive"));
  r = run("--duration 5s --out " + path("x.txt"));
  EXPECT_THAT(r.err, HasSubstr("unknown IMU log extension '.txt'"));
  std::ofstream(path("bad.toml")) << "duration = \"1 h\"\nsede = 4\n";
  r = run("--config " + path("bad.toml") + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("bad.toml:2: field 'sede': unknown key"));
  std::ofstream(path("bad2.toml")) << "[site]\nlatitude = 34\n";
  r = run("--config " + path("bad2.toml") + out);
  EXPECT_THAT(r.err, HasSubstr("bad2.toml:2: field 'site.latitude': a bare number has no unit"));
  EXPECT_EQ(files(), (std::vector<std::string>{"bad.toml", "bad2.toml"}));  // no output, no temporary file
}

TEST_F(SimulateCli, InterruptedRunLeavesNothing) {
  // A 3-day run, stopped by SIGINT once its temporary files exist (the handler is installed
  // before them; a fixed delay lost the signal when a slow start, under the sanitizers on a
  // loaded machine, had not installed it yet, and a background job ignores SIGINT until then):
  // exit 130, no file, no temporary file.
  const std::string cmd = "sh -c '" + std::string(RINSKIT_CLI) + " simulate --duration 3d --out " + path("long.bin") +
                          " --truth " + path("truth.csv") +
                          " 2>/dev/null & pid=$!; i=0; while [ -z \"$(ls -A " + dir_.string() +
                          ")\" ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done; sleep 0.2; kill -INT $pid; "
                          "wait $pid; echo $?'";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::array<char, 64> buf{};
  std::string out;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  ::pclose(p);
  EXPECT_EQ(out, "130\n");
  EXPECT_TRUE(files().empty());
}

}  // namespace
