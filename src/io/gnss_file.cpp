#include "rinskit/io/gnss_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <span>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "rinskit/io/errors.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {
std::string header_lines(const LogInfo& info) {
  std::string h;
  for (const auto& [k, v] : info) h += fmt::format("# {} = {}\n", k, v);
  return h;
}

// ---------------------------------------------------------------------------------------
// Reading: what the GNSS and velocity readers share (the style of the IMU CSV reader).

constexpr std::string_view kGnssPrefix = "# rinskit gnss";
constexpr std::string_view kVelocityPrefix = "# rinskit velocity";
constexpr const char* kGnssColumns[] = {"t [s]",     "lat [deg]", "lon [deg]", "h [m]",
                                        "v_E [m/s]", "v_N [m/s]", "v_U [m/s]"};
constexpr const char* kVelocityColumns[] = {"t [s]", "v_x [m/s]", "v_y [m/s]", "v_z [m/s]"};
constexpr double kMaxSpeed = 1000.0;  // [m/s]: above it, not a velocity log in m/s

std::string num(double v) { return fmt::format("{}", v); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Text of the input quoted in a message: trimmed, at most 60 characters.
std::string shown(std::string_view s) {
  s = trim(s);
  if (s.size() > 60) return std::string(s.substr(0, 57)) + "...";
  return std::string(s);
}

bool parse_double(std::string_view s, double* v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

void split(std::string_view line, char sep, std::vector<std::string_view>* out) {
  std::size_t b = 0;
  for (;;) {
    const std::size_t c = line.find(sep, b);
    out->push_back(line.substr(b, c == std::string_view::npos ? std::string_view::npos : c - b));
    if (c == std::string_view::npos) break;
    b = c + 1;
  }
}

// Words separated by blanks.
std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

// A column's name and unit: "lat [deg]" -> "lat", "deg"; no brackets -> the name, "".
std::pair<std::string_view, std::string_view> name_unit(std::string_view c) {
  c = trim(c);
  const std::size_t b = c.find('[');
  if (b == std::string_view::npos || c.back() != ']') return {c, {}};
  return {trim(c.substr(0, b)), c.substr(b + 1, c.size() - b - 2)};
}

std::string column_list(std::span<const char* const> cols) {
  std::string s;
  for (const char* c : cols) {
    if (!s.empty()) s += ',';
    s += c;
  }
  return s;
}

void check_time_span(double t_begin, double t_end) {
  if (std::isnan(t_begin) || std::isnan(t_end) || t_begin > t_end)
    throw std::invalid_argument(
        fmt::format("the IMU record's time span {}..{} s is not an interval", num(t_begin), num(t_end)));
}

// A rinskit CSV log of the GNSS family: a magic line, `# key = value` header lines, a column
// line, then rows of numbers whose first column is a time that increases strictly.
class TextLog {
 public:
  TextLog(const std::string& path, double t_begin, double t_end)
      : path_(path), in_(path, std::ios::binary), t_begin_(t_begin), t_end_(t_end) {
    if (!in_) throw InputError(path_, 0, "", "cannot open the file for reading");
  }

  const std::string& path() const { return path_; }
  int line() const { return line_; }
  std::int64_t record() const { return record_; }
  std::string record_name() const { return fmt::format("record {}", record_); }
  const LogInfo& info() const { return info_; }

  /// Line 1 must be `PREFIX 1` (`what` names the format in messages).
  void expect_magic(std::string_view prefix, std::string_view what) {
    const std::string magic = std::string(prefix) + " 1";
    std::string_view line;
    bool term = false;
    if (!next_line(&line, &term))
      throw InputError(path_, 1, "", fmt::format("the file is empty: the first line must be '{}'", magic));
    const std::string_view l = trim(line);
    if (l == magic) return;
    if (l.size() > prefix.size() && l.starts_with(prefix) && l[prefix.size()] == ' ')
      throw InputError(
          path_, 1, "",
          fmt::format("version '{}' of the rinskit {} format is not supported: this reader reads "
                      "version 1 (the first line '{}')",
                      shown(l.substr(prefix.size())), what, magic));
    struct Other {
      std::string_view prefix, what;
    };
    static constexpr Other kOthers[] = {{kGnssPrefix, "GNSS fix file"},
                                        {kVelocityPrefix, "velocity log"},
                                        {"# rinskit imu log", "IMU log"},
                                        {"# rinskit truth", "truth file"}};
    for (const Other& o : kOthers)
      if (o.prefix != prefix && l.starts_with(o.prefix))
        throw InputError(
            path_, 1, "",
            fmt::format("this is a rinskit {}, not a {}: the first line must be '{}'", o.what, what, magic));
    throw InputError(
        path_, 1, "",
        fmt::format("not a rinskit {}: the first line must be '{}', got '{}'", what, magic, shown(l)));
  }

  /// The `# key = value` lines up to the column line, which it returns (valid until the next
  /// read). handle(key, value) is false for a key it does not know: that goes to info().
  /// A '#' line without '=' is a comment.
  template <class Handle>
  std::string_view read_header(Handle handle) {
    std::string_view line;
    bool term = false;
    for (;;) {
      if (!next_line(&line, &term))
        throw InputError(path_, line_, "", "the header ends without a column line (truncated file?)");
      if (!line.starts_with("#")) return line;
      const std::string_view body = trim(line.substr(1));
      const auto eq = body.find('=');
      if (eq == std::string_view::npos) continue;
      const std::string key(trim(body.substr(0, eq)));
      const std::string_view value = trim(body.substr(eq + 1));
      if (key.empty()) continue;
      if (!handle(key, value)) info_.emplace_back(key, std::string(value));
    }
  }

  /// Checks the column line: exactly `expected`, or its first `fewest` columns. Names the first
  /// column that differs; hint(i, got) may explain a known mistake. Returns the column count.
  std::size_t check_columns(std::string_view line, std::span<const char* const> expected, std::size_t fewest,
                            std::string (*hint)(std::size_t, std::string_view)) {
    std::vector<std::string_view> cols;
    split(line, ',', &cols);
    const std::size_t n = cols.size();
    for (std::size_t i = 0; i < std::min(n, expected.size()); ++i) {
      const std::string_view got = trim(cols[i]);
      if (got == expected[i]) continue;
      std::string why = fmt::format("expected '{}' (name and unit), got '{}'", expected[i], shown(got));
      const auto [gname, gunit] = name_unit(got);
      const auto [ename, eunit] = name_unit(expected[i]);
      if (gname == ename && gunit != eunit)
        why += gunit.empty() ? fmt::format(": the unit [{}] is missing", eunit)
                             : fmt::format(": the unit must be [{}], not [{}]", eunit, shown(gunit));
      if (const std::string h = hint(i, got); !h.empty()) why += "; " + h;
      throw InputError(path_, line_, fmt::format("column {}", i + 1), why);
    }
    if (n == expected.size() || n == fewest) return n;
    const std::string wanted =
        fewest == expected.size() ? fmt::format("the {} columns '{}'", expected.size(), column_list(expected))
                                  : fmt::format("the columns '{}' or '{}'",
                                                column_list(expected.first(fewest)), column_list(expected));
    if (n > expected.size())
      throw InputError(path_, line_, fmt::format("column {}", expected.size() + 1),
                       fmt::format("expected {}, got {} columns: '{}' is one too many", wanted, n,
                                   shown(cols[expected.size()])));
    throw InputError(path_, line_, fmt::format("column {}", n + 1),
                     fmt::format("expected {}, got {}: '{}' is missing", wanted, n, expected[n]));
  }

  /// The next row as numbers v[0..names.size()), all finite, v[0] a time after the previous
  /// row's and within the IMU record's span; false at the end. Blank lines are skipped.
  /// `noun` names a row in messages ("fix").
  bool next_row(std::span<const char* const> names, double* v, std::string_view noun) {
    std::string_view line;
    bool term = false;
    for (;;) {
      if (!next_line(&line, &term)) return false;
      if (!trim(line).empty()) break;
    }
    ++record_;
    if (!term)
      throw InputError(path_, line_, record_name(),
                       "the last line has no end of line: the file is truncated");
    fields_.clear();
    split(line, ',', &fields_);
    if (fields_.size() != names.size())
      throw InputError(
          path_, line_, record_name(),
          fmt::format("expected {} fields ({}), got {}: {}", names.size(), column_list(names), fields_.size(),
                      fields_.size() < names.size() ? "a field is missing" : "there is an extra field"));
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!parse_double(fields_[i], &v[i]))
        throw InputError(path_, line_, names[i],
                         fmt::format("expected a number, got '{}' ({})", shown(fields_[i]), record_name()));
      if (!std::isfinite(v[i]))
        throw InputError(path_, line_, names[i],
                         fmt::format("'{}' is not allowed: values must be finite numbers ({})",
                                     shown(fields_[i]), record_name()));
    }
    const double t = v[0];
    if (record_ > 1 && !(t > prev_t_))
      throw InputError(
          path_, line_, names[0],
          fmt::format("time must increase strictly: {} s is not after the previous {} s (line {})", num(t),
                      num(prev_t_), prev_line_));
    if (t < t_begin_ || t > t_end_)
      throw InputError(path_, line_, names[0],
                       fmt::format("{} at t = {} s is outside the IMU record's time {}..{} s", noun, num(t),
                                   num(t_begin_), num(t_end_)));
    prev_t_ = t;
    prev_line_ = line_;
    return true;
  }

 private:
  // Next line without its '\n'; false at the end. *terminated: whether a '\n' ended it.
  bool next_line(std::string_view* line, bool* terminated) {
    if (!std::getline(in_, text_)) {
      if (in_.bad()) throw InputError(path_, line_ + 1, "", "read error");
      return false;
    }
    ++line_;
    *terminated = !in_.eof();
    *line = text_;
    return true;
  }

  std::string path_;
  std::ifstream in_;
  std::string text_;
  double t_begin_, t_end_;
  int line_ = 0;
  std::int64_t record_ = 0;
  double prev_t_ = 0.0;
  int prev_line_ = 0;
  LogInfo info_;
  std::vector<std::string_view> fields_;
};

// A header key that must appear at most once.
void once(const TextLog& log, const std::string& key, int* seen_on) {
  if (*seen_on > 0)
    throw InputError(log.path(), log.line(), key, fmt::format("stated twice (first on line {})", *seen_on));
  *seen_on = log.line();
}

// `# lever_arm = x y z m`.
Vec3 parse_lever_arm(const TextLog& log, std::string_view value) {
  auto bad = [&](const std::string& why) {
    return InputError(log.path(), log.line(), "lever_arm",
                      why +
                          "; expected 'x y z m' (antenna from the reference point, body frame, in metres), "
                          "e.g. '0 2 12 m'");
  };
  const auto w = words(value);
  double v[3];
  if (w.size() == 3 && parse_double(w[0], &v[0]) && parse_double(w[1], &v[1]) && parse_double(w[2], &v[2]))
    throw bad("the unit is missing");
  if (w.size() != 4) throw bad(fmt::format("got '{}'", shown(value)));
  if (w[3] != "m") throw bad(fmt::format("the unit must be m, got '{}'", shown(w[3])));
  for (int i = 0; i < 3; ++i) {
    if (!parse_double(w[i], &v[i])) throw bad(fmt::format("'{}' is not a number", shown(w[i])));
    if (!std::isfinite(v[i])) throw bad(fmt::format("'{}' is not a finite number", shown(w[i])));
  }
  return Vec3(v[0], v[1], v[2]);
}

std::string gnss_column_hint(std::size_t i, std::string_view got) {
  const auto name = name_unit(got).first;
  if (i >= 4 && (name == "v_x" || name == "v_y" || name == "v_z"))
    return "a GNSS file's velocity is ENU, v_E, v_N, v_U (a body-frame velocity belongs in a velocity log)";
  return {};
}

std::string velocity_column_hint(std::size_t i, std::string_view got) {
  const auto name = name_unit(got).first;
  if (i >= 1 &&
      (name == "v_E" || name == "v_N" || name == "v_U" || name == "vE" || name == "vN" || name == "vU"))
    return "the velocity log must be body-frame v_x, v_y, v_z (ENU velocities belong in a GNSS file)";
  return {};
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

// ---------------------------------------------------------------------------------------
// GnssReader

struct GnssReader::Impl {
  TextLog log;
  Vec3 lever_arm_b = Vec3::Zero();
  bool has_velocity = false;
  Impl(const std::string& path, double t_begin, double t_end) : log(path, t_begin, t_end) {}
};

GnssReader::GnssReader(const std::string& path, double t_begin, double t_end) {
  check_time_span(t_begin, t_end);
  impl_ = std::make_unique<Impl>(path, t_begin, t_end);
  TextLog& log = impl_->log;
  log.expect_magic(kGnssPrefix, "GNSS fix file");
  int lever_line = 0, frame_line = 0;
  const std::string_view columns = log.read_header([&](const std::string& key, std::string_view value) {
    if (key == "lever_arm") {
      once(log, key, &lever_line);
      impl_->lever_arm_b = parse_lever_arm(log, value);
      return true;
    }
    if (key == "lever_arm_frame") {
      once(log, key, &frame_line);
      if (!value.starts_with("body"))
        throw InputError(
            log.path(), log.line(), key,
            fmt::format("the lever arm must be in the body frame ('body (x right, y forward, z up)'), "
                        "got '{}'",
                        shown(value)));
      return true;
    }
    return false;
  });
  impl_->has_velocity = log.check_columns(columns, kGnssColumns, 4, gnss_column_hint) == 7;
}

GnssReader::~GnssReader() = default;
GnssReader::GnssReader(GnssReader&&) noexcept = default;
GnssReader& GnssReader::operator=(GnssReader&&) noexcept = default;

bool GnssReader::next(traj::GnssFix* f) {
  TextLog& log = impl_->log;
  const std::size_t n = impl_->has_velocity ? 7 : 4;
  double v[7];
  if (!log.next_row(std::span(kGnssColumns).first(n), v, "fix")) return false;
  if (std::abs(v[1]) > 90.0)
    throw InputError(log.path(), log.line(), kGnssColumns[1],
                     fmt::format("latitude {} deg is beyond the poles: expected -90..90 deg", num(v[1])));
  if (std::abs(v[2]) > 360.0)
    throw InputError(log.path(), log.line(), kGnssColumns[2],
                     fmt::format("longitude {} deg is outside the expected -360..360 deg", num(v[2])));
  if (!(v[3] >= -12000.0 && v[3] <= 1e6))
    throw InputError(log.path(), log.line(), kGnssColumns[3],
                     fmt::format("height {} m is outside the expected -12000..1e6 m", num(v[3])));
  f->t = v[0];
  f->position = earth::Geodetic{v[1] * units::deg, v[2] * units::deg, v[3]};
  f->v_n = impl_->has_velocity ? Vec3(v[4], v[5], v[6]) : Vec3::Zero();
  return true;
}

const Vec3& GnssReader::lever_arm_b() const { return impl_->lever_arm_b; }
bool GnssReader::has_velocity() const { return impl_->has_velocity; }
const LogInfo& GnssReader::info() const { return impl_->log.info(); }
const std::string& GnssReader::path() const { return impl_->log.path(); }

// ---------------------------------------------------------------------------------------
// VelocityLogReader

struct VelocityLogReader::Impl {
  TextLog log;
  Impl(const std::string& path, double t_begin, double t_end) : log(path, t_begin, t_end) {}
};

VelocityLogReader::VelocityLogReader(const std::string& path, double t_begin, double t_end) {
  check_time_span(t_begin, t_end);
  impl_ = std::make_unique<Impl>(path, t_begin, t_end);
  TextLog& log = impl_->log;
  log.expect_magic(kVelocityPrefix, "velocity log");
  int frame_line = 0;
  const std::string_view columns = log.read_header([&](const std::string& key, std::string_view value) {
    if (key != "frame") return false;
    once(log, key, &frame_line);
    if (!value.starts_with("body"))
      throw InputError(
          log.path(), log.line(), key,
          fmt::format("the velocity log must be in the body frame ('body (x right, y forward, z up)'), "
                      "got '{}'",
                      shown(value)));
    return true;
  });
  log.check_columns(columns, kVelocityColumns, 4, velocity_column_hint);
}

VelocityLogReader::~VelocityLogReader() = default;
VelocityLogReader::VelocityLogReader(VelocityLogReader&&) noexcept = default;
VelocityLogReader& VelocityLogReader::operator=(VelocityLogReader&&) noexcept = default;

bool VelocityLogReader::next(double* t, Vec3* v_b) {
  TextLog& log = impl_->log;
  double v[4];
  if (!log.next_row(kVelocityColumns, v, "sample")) return false;
  const Vec3 vb(v[1], v[2], v[3]);
  const double speed = vb.norm();
  if (!(speed <= kMaxSpeed))
    throw InputError(log.path(), log.line(), "speed",
                     fmt::format("{:.6g} m/s is above {} m/s: not a velocity log in m/s ({})", speed,
                                 num(kMaxSpeed), log.record_name()));
  *t = v[0];
  *v_b = vb;
  return true;
}

const LogInfo& VelocityLogReader::info() const { return impl_->log.info(); }
const std::string& VelocityLogReader::path() const { return impl_->log.path(); }

}  // namespace rinskit::io
