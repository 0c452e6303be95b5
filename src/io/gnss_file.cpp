#include "rinskit/io/gnss_file.hpp"

#include <fmt/format.h>
#include <iterator>

#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
std::string header_lines(const LogInfo& info) {
  std::string h;
  for (const auto& [k, v] : info) h += fmt::format("# {} = {}\n", k, v);
  return h;
}
}  // namespace

GnssWriter::GnssWriter(const std::string& path, const Vec3& l, const LogInfo& info) : file_(path) {
  std::string h = "# rinskit gnss 1\n";
  h += fmt::format("# lever_arm = {} {} {} m\n", l.x(), l.y(), l.z());
  h += "# lever_arm_frame = body (x right, y forward, z up), from the turntable centre to the antenna\n";
  h += header_lines(info);
  h += "t [s],lat [deg],lon [deg],h [m],v_E [m/s],v_N [m/s],v_U [m/s]\n";
  file_.write(h);
}

void GnssWriter::write(const traj::GnssFix& f) {
  fmt::format_to(std::back_inserter(buf_), "{},{},{},{},{},{},{}\n", f.t, f.position.lat / units::deg,
                 f.position.lon / units::deg, f.position.h, f.v_n.x(), f.v_n.y(), f.v_n.z());
  if (buf_.size() > (1u << 20)) {
    file_.write(buf_);
    buf_.clear();
  }
}

void GnssWriter::commit() {
  file_.write(buf_);
  buf_.clear();
  file_.commit();
}

VelocityLogWriter::VelocityLogWriter(const std::string& path, const LogInfo& info) : file_(path) {
  std::string h = "# rinskit velocity 1\n";
  h += "# frame = body (x right, y forward, z up), at the turntable centre\n";
  h += header_lines(info);
  h += "t [s],v_x [m/s],v_y [m/s],v_z [m/s]\n";
  file_.write(h);
}

void VelocityLogWriter::write(double t, const Vec3& v) {
  fmt::format_to(std::back_inserter(buf_), "{},{},{},{}\n", t, v.x(), v.y(), v.z());
  if (buf_.size() > (1u << 20)) {
    file_.write(buf_);
    buf_.clear();
  }
}

void VelocityLogWriter::commit() {
  file_.write(buf_);
  buf_.clear();
  file_.commit();
}

}  // namespace rinskit::io
