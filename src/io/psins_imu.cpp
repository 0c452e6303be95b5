#include "rinskit/io/psins_imu.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ','; }

// Split a line into whitespace-separated tokens (commas accepted as separators too).
void split(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    if (j > i) out.emplace_back(line, i, j - i);
    i = j;
  }
}

class PsinsImuReader final : public ImuReader {
 public:
  explicit PsinsImuReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw InputError(path, 0, "", "cannot open the file for reading");
    header_.format = "psins-imu";
    static const char* kLine1[] = {"pitch [deg]", "roll [deg]", "yaw [deg]",
                                   "vE [m/s]",    "vN [m/s]",   "vU [m/s]"};
    static const char* kLine2[] = {"latitude [deg]", "longitude [deg]",        "height [m]",
                                   "t0 [s]",         "sampling interval [ms]", "g [m/s^2]"};
    static const char* kLine3[] = {"gyro x quantum [arcsec]", "gyro y quantum [arcsec]",
                                   "gyro z quantum [arcsec]", "accel x quantum [ug*s]",
                                   "accel y quantum [ug*s]",  "accel z quantum [ug*s]"};
    double a[6], b[6], c[6];
    header_line(kLine1, a);
    const int l2 = header_line(kLine2, b);
    const int l3 = header_line(kLine3, c);
    if (std::abs(b[0]) > 90.0) throw InputError(path_, l2, kLine2[0], "must be within [-90, 90] deg");
    if (!(b[4] > 0.0)) throw InputError(path_, l2, kLine2[4], "must be > 0 ms");
    if (!(b[5] > 0.0)) throw InputError(path_, l2, kLine2[5], "must be > 0 m/s^2");
    for (int i = 0; i < 6; ++i)
      if (!(c[i] > 0.0)) throw InputError(path_, l3, kLine3[i], "quantum must be > 0");
    header_.att0 = Vec3(a[0], a[1], a[2]) * units::deg;
    header_.vel0_n = Vec3(a[3], a[4], a[5]);
    header_.site = earth::Geodetic{b[0] * units::deg, b[1] * units::deg, b[2]};
    header_.t0 = b[3];
    header_.dt = b[4] * 1e-3;
    // Line 2's g is the unit of the µg·s quanta, not the site's gravity: PSINS's imufile writes
    // its glv.g0 (9.7803267715 m/s², gravity at the equator) whatever the site, so the header
    // states no gravity and the commands take normal gravity or --gravity.
    for (int i = 0; i < 3; ++i) {
      gyro_q_[i] = c[i] * units::arcsec;
      accel_q_[i] = c[3 + i] * 1e-6 * b[5];  // µg·s with the file's g
    }
  }

  const ImuHeader& header() const override { return header_; }

  bool next(imu::ImuSample& out) override {
    static const char* kField[] = {"gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z"};
    if (!next_data_line()) return false;
    if (tokens_.size() != 6) {
      throw InputError(path_, line_, "",
                       fmt::format("record has {} fields, expected 6 integers (gyro x y z, "
                                   "accel x y z counts){}",
                                   tokens_.size(), tokens_.size() < 6 ? " (truncated?)" : ""));
    }
    long long v[6];
    for (int i = 0; i < 6; ++i) {
      const std::string& t = tokens_[i];
      char* end = nullptr;
      errno = 0;
      v[i] = std::strtoll(t.c_str(), &end, 10);
      if (end == t.c_str() || *end != '\0' || errno == ERANGE)
        throw InputError(path_, line_, kField[i], fmt::format("'{}' is not an integer count", t));
    }
    ++index_;  // sample k = 1, 2, … covers (t0 + (k−1)·dt, t0 + k·dt] (docs/simulation.md)
    out.index = index_;
    out.t = header_.t0 + static_cast<double>(index_) * header_.dt;
    for (int i = 0; i < 3; ++i) {
      out.dtheta(i) = static_cast<double>(v[i]) * gyro_q_[i];
      out.dv(i) = static_cast<double>(v[3 + i]) * accel_q_[i];
    }
    // A huge quantum times a huge count overflows (fuzz/regressions/psins_imu/): an infinity is not an increment.
    for (int i = 0; i < 6; ++i)
      if (!std::isfinite(i < 3 ? out.dtheta(i) : out.dv(i - 3)))
        throw InputError(path_, line_, kField[i],
                         fmt::format("{} counts times the header's quantum is not a finite increment", v[i]));
    if (!std::isfinite(out.t))
      throw InputError(path_, line_, "", "the record's time t0 + k·dt is not finite (check t0 and the interval)");
    return true;
  }

 private:
  // Advance to the next line that is neither a comment nor blank; false at the end of file.
  bool next_data_line() {
    while (std::getline(in_, text_)) {
      ++line_;
      size_t i = 0;
      while (i < text_.size() && is_space(text_[i])) ++i;
      if (i == text_.size() || text_[i] == '%') continue;
      split(text_, tokens_);
      return true;
    }
    if (in_.bad()) throw InputError(path_, line_, "", "read error");
    return false;
  }

  // Read one header line of six finite numbers; returns its line number.
  int header_line(const char* const* names, double* out) {
    if (!next_data_line())
      throw InputError(path_, line_, names[0],
                       "missing header line (the file ends before its three header lines)");
    for (int i = 0; i < 6; ++i) {
      if (static_cast<int>(tokens_.size()) <= i)
        throw InputError(path_, line_, names[i], "missing header field (6 numbers expected on this line)");
      const std::string& t = tokens_[i];
      char* end = nullptr;
      out[i] = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0' || !std::isfinite(out[i]))
        throw InputError(path_, line_, names[i], fmt::format("'{}' is not a finite number", t));
    }
    if (tokens_.size() > 6)
      throw InputError(path_, line_, "",
                       fmt::format("header line has {} fields, expected 6", tokens_.size()));
    return line_;
  }

  std::string path_;
  std::ifstream in_;
  ImuHeader header_;
  double gyro_q_[3] = {0, 0, 0};
  double accel_q_[3] = {0, 0, 0};
  int line_ = 0;
  std::int64_t index_ = 0;
  std::string text_;
  std::vector<std::string> tokens_;
};

}  // namespace

std::unique_ptr<ImuReader> open_psins_imu(const std::string& path) {
  return std::make_unique<PsinsImuReader>(path);
}

}  // namespace rinskit::io
