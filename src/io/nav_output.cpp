#include "rinskit/io/nav_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {

NavCsvWriter::NavCsvWriter(const std::string& path, NavFrame frame, bool with_errors, bool with_sigma)
    : file_(path), frame_(frame), with_errors_(with_errors), with_sigma_(with_sigma) {
  const bool ned = frame_ == NavFrame::kNed;
  std::string h =
      ned ? "t [s],lat [deg],lon [deg],h [m],vN [m/s],vE [m/s],vD [m/s],pitch [deg],roll [deg],heading [deg]"
          : "t [s],lat [deg],lon [deg],h [m],vE [m/s],vN [m/s],vU [m/s],pitch [deg],roll [deg],heading [deg]";
  if (with_errors_) {
    h += ned ? ",dN [m],dE [m],dD [m],dvN [m/s],dvE [m/s],dvD [m/s],attitude error [arcsec]"
             : ",dE [m],dN [m],dU [m],dvE [m/s],dvN [m/s],dvU [m/s],attitude error [arcsec]";
  }
  if (with_sigma_) {
    h += ned ? ",sigma_N [m],sigma_E [m],sigma_D [m],sigma_vN [m/s],sigma_vE [m/s],sigma_vD [m/s],"
               "sigma_phiN [arcsec],sigma_phiE [arcsec],sigma_phiD [arcsec]"
             : ",sigma_E [m],sigma_N [m],sigma_U [m],sigma_vE [m/s],sigma_vN [m/s],sigma_vU [m/s],"
               "sigma_phiE [arcsec],sigma_phiN [arcsec],sigma_phiU [arcsec]";
  }
  file_.write(h + "\n");
}

namespace {
Vec3 to_frame(const Vec3& enu, NavFrame f) {
  return f == NavFrame::kNed ? Vec3(enu.y(), enu.x(), -enu.z()) : enu;
}
}  // namespace

void NavCsvWriter::write(const NavRecord& r) {
  const Vec3 v = to_frame(r.v_n, frame_);
  std::string line = fmt::format("{:.3f},{:.10f},{:.10f},{:.4f},{:.6f},{:.6f},{:.6f},{:.8f},{:.8f},{:.8f}",
                                 r.t, r.pos.lat / units::deg, r.pos.lon / units::deg, r.pos.h, v.x(), v.y(),
                                 v.z(), r.att_b.x() / units::deg, r.att_b.y() / units::deg,
                                 yaw_to_heading(r.att_b.z()) / units::deg);
  if (with_errors_ && !r.has_error) {
    line += ",,,,,,,";  // no reference at this epoch
  } else if (with_errors_) {
    const Vec3 dp = to_frame(r.dpos_enu, frame_), dv = to_frame(r.dv_n, frame_);
    line += fmt::format(",{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}", dp.x(), dp.y(), dp.z(), dv.x(),
                        dv.y(), dv.z(), r.att_error / units::arcsec);
  }
  if (with_sigma_ && !r.has_sigma) {
    line += ",,,,,,,,,";
  } else if (with_sigma_) {
    // A standard deviation has no sign: NED only reorders the axes.
    const Vec3 sp = to_frame(r.sigma_pos_enu, frame_).cwiseAbs(), sv = to_frame(r.sigma_v_n, frame_).cwiseAbs(),
               sa = to_frame(r.sigma_phi, frame_).cwiseAbs() / units::arcsec;
    line += fmt::format(",{:.4e},{:.4e},{:.4e},{:.4e},{:.4e},{:.4e},{:.4e},{:.4e},{:.4e}", sp.x(), sp.y(), sp.z(),
                        sv.x(), sv.y(), sv.z(), sa.x(), sa.y(), sa.z());
  }
  line += '\n';
  file_.write(line);
}

// ---------------------------------------------------------------------------------------------
// Truth CSV

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  size_t i = 0;
  while (true) {
    const size_t j = line.find(',', i);
    out.push_back(trim(line.substr(i, j == std::string::npos ? std::string::npos : j - i)));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return out;
}
enum Col {
  kT,
  kLat,
  kLon,
  kH,
  kVe,
  kVn,
  kVu,
  kPitch,
  kRoll,
  kYaw,
  kHeading,
  kQw,
  kQx,
  kQy,
  kQz,
  kPitchP,
  kRollP,
  kYawP,
  kQbw,
  kQbx,
  kQby,
  kQbz,
  kNumCols
};
}  // namespace

struct TruthCsvReader::Impl {
  std::string path;
  std::ifstream in;
  int line = 0;
  int idx[kNumCols];
  double scale[kNumCols];
  std::string text;
};

TruthCsvReader::TruthCsvReader(const std::string& path) : impl_(new Impl) {
  Impl& m = *impl_;
  m.path = path;
  m.in.open(path);
  if (!m.in) {
    delete impl_;
    throw InputError(path, 0, "", "cannot open the truth file for reading");
  }
  std::fill(std::begin(m.idx), std::end(m.idx), -1);
  std::fill(std::begin(m.scale), std::end(m.scale), 1.0);
  static const std::map<std::string, std::pair<Col, char>> kNames = {{"t", {kT, 't'}},
                                                                     {"time", {kT, 't'}},
                                                                     {"lat", {kLat, 'a'}},
                                                                     {"latitude", {kLat, 'a'}},
                                                                     {"lon", {kLon, 'a'}},
                                                                     {"longitude", {kLon, 'a'}},
                                                                     {"h", {kH, 'l'}},
                                                                     {"height", {kH, 'l'}},
                                                                     {"ve", {kVe, 'v'}},
                                                                     {"vn", {kVn, 'v'}},
                                                                     {"vu", {kVu, 'v'}},
                                                                     {"pitch", {kPitch, 'a'}},
                                                                     {"roll", {kRoll, 'a'}},
                                                                     {"yaw", {kYaw, 'a'}},
                                                                     {"heading", {kHeading, 'a'}},
                                                                     {"q_n_p_w", {kQw, '1'}},
                                                                     {"q_n_p_x", {kQx, '1'}},
                                                                     {"q_n_p_y", {kQy, '1'}},
                                                                     {"q_n_p_z", {kQz, '1'}},
                                                                     {"pitch_p", {kPitchP, 'a'}},
                                                                     {"roll_p", {kRollP, 'a'}},
                                                                     {"yaw_p", {kYawP, 'a'}},
                                                                     {"pitch_b", {kPitch, 'a'}},
                                                                     {"roll_b", {kRoll, 'a'}},
                                                                     {"yaw_b", {kYaw, 'a'}},
                                                                     {"heading_b", {kHeading, 'a'}},
                                                                     {"v_e", {kVe, 'v'}},
                                                                     {"v_n", {kVn, 'v'}},
                                                                     {"v_u", {kVu, 'v'}},
                                                                     {"q_n_b_w", {kQbw, '1'}},
                                                                     {"q_n_b_x", {kQbx, '1'}},
                                                                     {"q_n_b_y", {kQby, '1'}},
                                                                     {"q_n_b_z", {kQbz, '1'}}};
  try {
    while (std::getline(m.in, m.text)) {
      ++m.line;
      const std::string t = trim(m.text);
      if (t.empty() || t[0] == '#') continue;
      const auto cols = split_csv(t);
      for (size_t c = 0; c < cols.size(); ++c) {
        std::string name = cols[c], unit;
        const size_t b = name.find_first_of("[(");
        if (b != std::string::npos) {
          const size_t e = name.find_first_of("])", b);
          unit = lower(trim(name.substr(b + 1, e == std::string::npos ? std::string::npos : e - b - 1)));
          name = trim(name.substr(0, b));
        }
        const auto it = kNames.find(lower(name));
        if (it == kNames.end()) continue;
        const auto [col, dim] = it->second;
        double s = 1.0;
        bool ok = false;
        switch (dim) {
          case 't':
            ok = unit == "s";
            break;
          case 'a':
            ok = unit == "deg" || unit == "rad";
            s = unit == "deg" ? units::deg : 1.0;
            break;
          case 'l':
            ok = unit == "m";
            break;
          case 'v':
            ok = unit == "m/s";
            break;
          default:
            ok = unit.empty() || unit == "1" || unit == "-";
            break;
        }
        if (!ok)
          throw InputError(path, m.line, cols[c],
                           fmt::format("unit '[{}]' is missing or wrong for this column", unit));
        m.idx[col] = static_cast<int>(c);
        m.scale[col] = s;
      }
      if (m.idx[kT] < 0) throw InputError(path, m.line, "t", "no time column 't [s]' in the header line");
      return;
    }
  } catch (...) {
    delete impl_;
    throw;
  }
  delete impl_;
  throw InputError(path, 0, "", "the truth file has no header line");
}

TruthCsvReader::~TruthCsvReader() { delete impl_; }

bool TruthCsvReader::next(TruthRecord& out) {
  Impl& m = *impl_;
  while (std::getline(m.in, m.text)) {
    ++m.line;
    const std::string t = trim(m.text);
    if (t.empty() || t[0] == '#') continue;
    const auto cols = split_csv(t);
    auto get = [&](int c, double& v) -> bool {
      if (m.idx[c] < 0) return false;
      if (m.idx[c] >= static_cast<int>(cols.size()))
        throw InputError(m.path, m.line, "", fmt::format("row has {} columns, the header more", cols.size()));
      const std::string& s = cols[m.idx[c]];
      char* end = nullptr;
      v = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
        throw InputError(m.path, m.line, fmt::format("column {}", m.idx[c] + 1),
                         fmt::format("'{}' is not a finite number", s));
      v *= m.scale[c];
      return true;
    };
    out = TruthRecord{};
    get(kT, out.t);
    double a = 0, b = 0, c = 0, d = 0;
    if (get(kLat, a) && get(kLon, b) && get(kH, c)) {
      if (!(std::abs(a) <= 0.5 * M_PI))
        throw InputError(m.path, m.line, fmt::format("column {}", m.idx[kLat] + 1),
                         fmt::format("latitude {} deg is outside [-90, 90] deg", a / units::deg));
      out.pos = earth::Geodetic{a, b, c};
    }
    // A quaternion column must hold a unit quaternion (to 1e-3: files of other tools carry 6-7
    // digits); a zero one was normalised into the identity without a word (fuzz/regressions/truth_csv/).
    auto unit_quaternion = [&](int w, double qw, double qx, double qy, double qz) {
      const double norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
      if (!(std::abs(norm - 1.0) < 1e-3))
        throw InputError(m.path, m.line, fmt::format("column {}", m.idx[w] + 1),
                         fmt::format("the quaternion has norm {}, expected 1", norm));
      return Quat(qw, qx, qy, qz).normalized().toRotationMatrix();
    };
    if (get(kVe, a) && get(kVn, b) && get(kVu, c)) out.v_n = Vec3(a, b, c);
    if (get(kQbw, a) && get(kQbx, b) && get(kQby, c) && get(kQbz, d)) {
      out.C_n_b = unit_quaternion(kQbw, a, b, c, d);
    } else if (get(kPitch, a) && get(kRoll, b)) {
      if (get(kYaw, c))
        out.C_n_b = a2m(Vec3(a, b, c));
      else if (get(kHeading, c))
        out.C_n_b = a2m(Vec3(a, b, heading_to_yaw(c)));
    }
    if (get(kQw, a) && get(kQx, b) && get(kQy, c) && get(kQz, d))
      out.C_n_p = unit_quaternion(kQw, a, b, c, d);
    else if (get(kPitchP, a) && get(kRollP, b) && get(kYawP, c))
      out.C_n_p = a2m(Vec3(a, b, c));
    return true;
  }
  return false;
}

}  // namespace rinskit::io
