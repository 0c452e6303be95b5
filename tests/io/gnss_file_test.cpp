#include "rinskit/io/gnss_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/temp_dir.hpp"

namespace rinskit::io {
namespace {

std::string read(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(GnssFile, MagicHeaderColumnsAndRows) {
  test::TempDir dir("gnss_file");
  {
    GnssWriter w(dir / "g.csv", Vec3(0.0, 2.5, 12.0), {{"seed", "3"}});
    traj::GnssFix f;
    f.t = 1.0;
    f.position = {0.5, 2.0, 10.0};
    f.v_n = Vec3(1.0, 2.0, -0.5);
    w.write(f);
    EXPECT_FALSE(std::filesystem::exists(dir / "g.csv"));  // nothing before commit
    w.commit();
  }
  const std::string g = read(dir / "g.csv");
  EXPECT_EQ(g.rfind("# rinskit gnss 1\n# lever_arm = 0 2.5 12 m\n", 0), 0u) << g;
  EXPECT_NE(g.find("# seed = 3\n"), std::string::npos);
  EXPECT_NE(g.find("t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n1,28.64788975654116,"),
            std::string::npos)
      << g;
  {
    VelocityLogWriter v(dir / "v.csv", {});
    v.write(0.5, Vec3(0.0, 7.0, 0.01));
    v.commit();
  }
  const std::string s = read(dir / "v.csv");
  EXPECT_EQ(s.rfind("# rinskit velocity 1\n", 0), 0u);
  EXPECT_NE(s.find("t [s],v_x [m/s],v_y [m/s],v_z [m/s]\n0.5,0,7,0.01\n"), std::string::npos) << s;
}

}  // namespace
}  // namespace rinskit::io
