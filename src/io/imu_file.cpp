#include "rinskit/io/imu_file.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/io/scheme_file.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::io {
namespace {

constexpr const char* kCsvMagic = "# rinskit imu log 1";
constexpr const char* kTruthMagic = "# rinskit truth 1";
constexpr const char* kBinFormat = "rinskit-imu-bin";
// The columns of both logs: 7, then optionally the gimbal (encoder) angles. The binary log's
// records are 7 float64 (kBaseColumns) or 9 (kGimbalLogColumns, as its sidecar's columns say).
constexpr int kBaseColumns = 7;
constexpr int kGimbalLogColumns = 9;
const char* const kColumns[] = {"t [s]",      "dtheta_x [rad]", "dtheta_y [rad]", "dtheta_z [rad]",
                                "dv_x [m/s]", "dv_y [m/s]",     "dv_z [m/s]"};
const char* const kGimbalColumns[] = {"inner [rad]", "outer [rad]"};
// Name with unit of column i (0-based) of a 9-column record.
const char* column_name(int i) { return i < kBaseColumns ? kColumns[i] : kGimbalColumns[i - kBaseColumns]; }

std::string num(double v) { return fmt::format("{}", v); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Header lines shared by the IMU and truth CSVs.
std::string csv_header(const char* magic, const ImuHeader& h, const LogInfo& info) {
  std::string out = std::string(magic) + "\n";
  out += fmt::format("# dt = {} s\n", num(h.dt));
  out += fmt::format("# t0 = {} s\n", num(h.t0));
  if (h.site) {
    out += fmt::format("# latitude = {} deg\n", num(h.site->lat / units::deg));
    out += fmt::format("# longitude = {} deg\n", num(h.site->lon / units::deg));
    out += fmt::format("# height = {} m\n", num(h.site->h));
  }
  if (h.att0) {
    out += fmt::format("# pitch = {} deg\n", num(h.att0->x() / units::deg));
    out += fmt::format("# roll = {} deg\n", num(h.att0->y() / units::deg));
    out += fmt::format("# heading = {} deg\n", num(yaw_to_heading(h.att0->z()) / units::deg));
  }
  if (!h.scheme.empty()) out += fmt::format("# scheme = {}\n", h.scheme);
  for (const auto& [k, v] : info) out += fmt::format("# {} = {}\n", k, v);
  return out;
}

// ---------------------------------------------------------------------------------------
// Writers

class CsvWriter final : public ImuWriter {
 public:
  CsvWriter(const std::string& path, const ImuHeader& h, const LogInfo& info) : file_(path), gimbal_(h.has_gimbal) {
    std::string head = csv_header(kCsvMagic, h, info);
    head += "# records: increments over (t - dt, t] in the IMU frame p; gimbal angles at t (encoder)\n";
    for (int i = 0; i < kBaseColumns; ++i) head += std::string(i ? "," : "") + kColumns[i];
    if (gimbal_) head += fmt::format(",{},{}", kGimbalColumns[0], kGimbalColumns[1]);
    head += "\n";
    file_.write(head);
    buf_.reserve(kFlush + 512);
  }
  void write(const imu::ImuSample& s) override {
    auto it = std::back_inserter(buf_);
    fmt::format_to(it, "{},{},{},{},{},{},{}", s.t, s.dtheta.x(), s.dtheta.y(), s.dtheta.z(), s.dv.x(), s.dv.y(),
                   s.dv.z());
    if (gimbal_) fmt::format_to(it, ",{},{}", s.inner, s.outer);
    buf_ += '\n';
    ++n_;
    if (buf_.size() > kFlush) flush();
  }
  void commit() override {
    flush();
    file_.commit();
  }
  std::int64_t count() const override { return n_; }

 private:
  static constexpr std::size_t kFlush = 1 << 20;
  void flush() {
    file_.write(buf_);
    buf_.clear();
  }
  AtomicFile file_;
  bool gimbal_;
  std::string buf_;
  std::int64_t n_ = 0;
};

double to_little_endian(double v) {
  if constexpr (std::endian::native == std::endian::big)
    return std::bit_cast<double>(__builtin_bswap64(std::bit_cast<std::uint64_t>(v)));
  return v;
}

class BinWriter final : public ImuWriter {
 public:
  BinWriter(const std::string& path, const ImuHeader& h, const LogInfo& info)
      : file_(path),
        sidecar_(path + ".json"),
        header_(h),
        info_(info),
        ncols_(h.has_gimbal ? kGimbalLogColumns : kBaseColumns) {
    buf_.reserve(kChunk * ncols_);
  }
  void write(const imu::ImuSample& s) override {
    // The gimbal angles at t (encoder) follow the increments when the header has them, as in the CSV.
    const double rec[kGimbalLogColumns] = {s.t,      s.dtheta.x(), s.dtheta.y(), s.dtheta.z(), s.dv.x(),
                                           s.dv.y(), s.dv.z(),     s.inner,      s.outer};
    for (std::size_t i = 0; i < ncols_; ++i) buf_.push_back(to_little_endian(rec[i]));
    ++n_;
    if (buf_.size() >= kChunk * ncols_) flush();
  }
  void commit() override {
    flush();
    nlohmann::ordered_json j;
    j["format"] = kBinFormat;
    j["version"] = 1;
    j["byte_order"] = "little-endian";
    std::vector<std::string> columns;  // exactly what each record holds
    for (std::size_t i = 0; i < ncols_; ++i) columns.emplace_back(column_name(static_cast<int>(i)));
    j["columns"] = columns;
    j["records"] = n_;
    j["dt_s"] = header_.dt;
    j["t0_s"] = header_.t0;
    if (header_.site) {
      j["latitude_deg"] = header_.site->lat / units::deg;
      j["longitude_deg"] = header_.site->lon / units::deg;
      j["height_m"] = header_.site->h;
    }
    if (header_.att0) {
      j["pitch_deg"] = header_.att0->x() / units::deg;
      j["roll_deg"] = header_.att0->y() / units::deg;
      j["heading_deg"] = yaw_to_heading(header_.att0->z()) / units::deg;
    }
    if (!header_.scheme.empty()) j["scheme"] = header_.scheme;
    nlohmann::ordered_json inf = nlohmann::ordered_json::object();
    for (const auto& [k, v] : info_) inf[k] = v;
    j["info"] = inf;
    sidecar_.write(j.dump(2) + "\n");
    file_.commit();
    sidecar_.commit();
  }
  std::int64_t count() const override { return n_; }

 private:
  static constexpr std::size_t kChunk = 8192;
  void flush() {
    file_.write(buf_.data(), buf_.size() * sizeof(double));
    buf_.clear();
  }
  AtomicFile file_, sidecar_;
  ImuHeader header_;
  LogInfo info_;
  std::size_t ncols_;  // 7, or 9 with the gimbal angles
  std::vector<double> buf_;
  std::int64_t n_ = 0;
};

// ---------------------------------------------------------------------------------------
// Readers

// Lines of a text file, with their numbers, and whether each ended with a newline.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path) {
    f_ = std::fopen(path.c_str(), "rb");
    if (f_ == nullptr) throw InputError(path, 0, "", "cannot open the file for reading");
    buf_.resize(1 << 16);  // 64 KB, doubled for longer lines: fread in 64 KB chunks is as fast as larger
  }
  ~LineReader() {
    if (f_) std::fclose(f_);
  }
  /// Next line without its '\n'; false at the end.
  bool next(std::string_view* line, bool* terminated) {
    for (;;) {
      const char* b = buf_.data() + pos_;
      const void* nl = std::memchr(b, '\n', end_ - pos_);
      if (nl) {
        const std::size_t len = static_cast<const char*>(nl) - b;
        *line = std::string_view(b, len);
        *terminated = true;
        pos_ += len + 1;
        ++line_no_;
        return true;
      }
      if (eof_) {
        if (pos_ == end_) return false;
        *line = std::string_view(b, end_ - pos_);
        *terminated = false;
        pos_ = end_;
        ++line_no_;
        return true;
      }
      // Move the partial line to the front and read more.
      std::memmove(buf_.data(), b, end_ - pos_);
      end_ -= pos_;
      pos_ = 0;
      if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
      const std::size_t got = std::fread(buf_.data() + end_, 1, buf_.size() - end_, f_);
      if (got == 0) {
        if (std::ferror(f_)) throw InputError(path_, line_no_ + 1, "", "read error");
        eof_ = true;
      }
      end_ += got;
    }
  }
  int line() const { return line_no_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
  int line_no_ = 0;
};

// Records missing in a time jump, as text: the ratio may be beyond any integer (llround then
// gives LLONG_MIN, and subtracting 1 from it overflowed: fuzz finding).
std::string missing_records(double step, double dt) {
  const double n = std::round(step / dt) - 1.0;
  return n < 9e15 ? fmt::format("{:.0f}", n) : fmt::format("{:.3g}", n);
}

// Checks that record k's time stamp is t0 + k·dt within tol·dt, and says what is wrong if not.
class TimeCheck {
 public:
  TimeCheck(std::string path, double dt, double t0, double tol) : path_(std::move(path)), dt_(dt), t0_(t0), tol_(tol) {}
  /// Index of the record with time stamp t (its 1-based record number is `record`).
  std::int64_t check(double t, std::int64_t record, int line) {
    const std::int64_t k = prev_k_ + 1;
    const double expect = t0_ + static_cast<double>(k) * dt_;
    if (std::abs(t - expect) > tol_ * dt_) {
      std::string why;
      if (record == 1) {
        why = fmt::format("the first time stamp is {} s, but t0 + dt = {} s", num(t), num(expect));
      } else {
        const double step = t - prev_t_;
        if (step <= 0)
          why = fmt::format("time goes backwards or repeats: {} s after {} s", num(t), num(prev_t_));
        else if (step > 1.5 * dt_ && record > 2)
          why = fmt::format("time jumps by {:.9g} s from {} s (about {} records missing; dt = {} s)", step,
                            num(prev_t_), missing_records(step, dt_), num(dt_));
        else
          why = fmt::format("the sampling interval {:.9g} s disagrees with dt = {} s (time stamp {} s, expected {} s)",
                            step, num(dt_), num(t), num(expect));
      }
      throw InputError(path_, line, fmt::format("record {}", record), why);
    }
    prev_k_ = k;
    prev_t_ = t;
    return k;
  }

 private:
  std::string path_;
  double dt_, t0_, tol_;
  std::int64_t prev_k_ = 0;
  double prev_t_ = 0.0;
};

bool parse_double(std::string_view s, double* v) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && p == s.data() + s.size() && !s.empty();
}

class CsvReader final : public ImuReader {
 public:
  CsvReader(const std::string& path, const ImuReadOptions& opt) : path_(path), lines_(path), opt_(opt) {
    header_.format = "csv";
    std::string_view line;
    bool term = false;
    if (!lines_.next(&line, &term) || trim(line) != kCsvMagic)
      throw InputError(path_, 1, "", fmt::format("not a rinskit IMU CSV log: the first line must be '{}'", kCsvMagic));
    std::optional<double> dt, t0;
    std::optional<double> lat, lon, h, pitch, roll, heading;
    for (;;) {
      if (!lines_.next(&line, &term))
        throw InputError(path_, lines_.line(), "", "the header ends without a column line (truncated file?)");
      if (!line.starts_with("#")) break;
      const std::string_view body = trim(line.substr(1));
      const auto eq = body.find('=');
      if (eq == std::string_view::npos) continue;  // a comment
      const std::string key(trim(body.substr(0, eq)));
      const std::string_view value = trim(body.substr(eq + 1));
      auto quantity = [&](Dimension dim) {
        try {
          return parse_quantity(value, dim);
        } catch (const QuantityError& e) {
          throw InputError(path_, lines_.line(), key, e.what());
        }
      };
      if (key == "dt")
        dt = quantity(Dimension::kTime);
      else if (key == "t0")
        t0 = quantity(Dimension::kTime);
      else if (key == "latitude") {
        lat = quantity(Dimension::kAngle);
        if (!(std::abs(*lat) <= 90.0 * units::deg))  // a site beyond the poles (fuzz finding)
          throw InputError(path_, lines_.line(), key,
                           fmt::format("latitude {} deg is outside [-90, 90] deg", num(*lat / units::deg)));
      }
      else if (key == "longitude")
        lon = quantity(Dimension::kAngle);
      else if (key == "height")
        h = quantity(Dimension::kLength);
      else if (key == "pitch")
        pitch = quantity(Dimension::kAngle);
      else if (key == "roll")
        roll = quantity(Dimension::kAngle);
      else if (key == "heading")
        heading = quantity(Dimension::kAngle);
      else if (key == "scheme")
        header_.scheme = std::string(value);
      // Other keys (errors, seed, ...) are information for people.
    }
    if (!dt) throw InputError(path_, lines_.line(), "dt", "the header states no sampling interval ('# dt = 0.01 s')");
    if (!(*dt > 0)) throw InputError(path_, lines_.line(), "dt", "the sampling interval must be positive");
    header_.dt = *dt;
    header_.t0 = t0.value_or(0.0);
    if (lat || lon || h) {
      if (!lat || !lon || !h)
        throw InputError(path_, lines_.line(), "latitude", "the site needs latitude, longitude and height together");
      header_.site = earth::Geodetic{*lat, *lon, *h};
    }
    if (pitch || roll || heading)
      header_.att0 = Vec3(pitch.value_or(0.0), roll.value_or(0.0), heading_to_yaw(heading.value_or(0.0)));
    // The column line, with units.
    std::vector<std::string_view> cols;
    split(line, &cols);
    if (cols.size() != 7 && cols.size() != 9)
      throw InputError(
          path_, lines_.line(), "columns",
          fmt::format("expected 7 columns (t, dtheta_xyz, dv_xyz) or 9 (with inner, outer), got {}", cols.size()));
    for (int i = 0; i < 7; ++i)
      if (trim(cols[i]) != kColumns[i])
        throw InputError(path_, lines_.line(), fmt::format("column {}", i + 1),
                         fmt::format("expected '{}' (name and unit), got '{}'", kColumns[i], trim(cols[i])));
    if (cols.size() == 9) {
      for (int i = 0; i < 2; ++i) {
        const std::string_view c = trim(cols[7 + i]);
        const std::string name = i == 0 ? "inner" : "outer";
        if (c == name + " [rad]")
          gimbal_scale_[i] = 1.0;
        else if (c == name + " [deg]")
          gimbal_scale_[i] = units::deg;
        else
          throw InputError(path_, lines_.line(), fmt::format("column {}", 8 + i),
                           fmt::format("expected '{0} [rad]' or '{0} [deg]', got '{1}'", name, c));
      }
      header_.has_gimbal = true;
    }
    ncols_ = cols.size();
    times_.emplace(path_, header_.dt, header_.t0, opt_.time_tolerance);
  }

  const ImuHeader& header() const override { return header_; }

  bool next(imu::ImuSample& out) override {
    std::string_view line;
    bool term = false;
    for (;;) {
      if (!lines_.next(&line, &term)) return false;
      if (!trim(line).empty()) break;
    }
    ++record_;
    const int ln = lines_.line();
    // The field name of a message about this record (built only when there is one).
    auto rec = [&] { return fmt::format("record {}", record_); };
    if (!term) throw InputError(path_, ln, rec(), "the last line has no end of line: the file is truncated");
    cols_.clear();
    split(line, &cols_);
    if (cols_.size() != ncols_)
      throw InputError(path_, ln, rec(), fmt::format("expected {} fields, got {}", ncols_, cols_.size()));
    double v[9];
    for (std::size_t i = 0; i < ncols_; ++i) {
      if (!parse_double(cols_[i], &v[i]))
        throw InputError(path_, ln, rec(), fmt::format("field {} '{}' is not a number", i + 1, trim(cols_[i])));
      if (!std::isfinite(v[i]))
        throw InputError(path_, ln, rec(),
                         fmt::format("field {} is {}: values must be finite", i + 1, trim(cols_[i])));
    }
    out.index = times_->check(v[0], record_, ln);
    out.t = v[0];
    out.dtheta = Vec3(v[1], v[2], v[3]);
    out.dv = Vec3(v[4], v[5], v[6]);
    if (ncols_ == 9) {
      out.inner = v[7] * gimbal_scale_[0];
      out.outer = v[8] * gimbal_scale_[1];
    } else {
      out.inner = out.outer = std::numeric_limits<double>::quiet_NaN();
    }
    return true;
  }

 private:
  static void split(std::string_view line, std::vector<std::string_view>* out) {
    std::size_t b = 0;
    for (;;) {
      const std::size_t c = line.find(',', b);
      out->push_back(line.substr(b, c == std::string_view::npos ? std::string_view::npos : c - b));
      if (c == std::string_view::npos) break;
      b = c + 1;
    }
  }
  std::string path_;
  LineReader lines_;
  ImuReadOptions opt_;
  ImuHeader header_;
  std::size_t ncols_ = 7;
  double gimbal_scale_[2] = {1.0, 1.0};
  std::optional<TimeCheck> times_;
  std::vector<std::string_view> cols_;
  std::int64_t record_ = 0;
};

class BinReader final : public ImuReader {
 public:
  BinReader(const std::string& path, const BinReadOptions& opt) : path_(path) {
    header_.format = "bin";
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw InputError(path, 0, "", "cannot open the file for reading");
    const auto size = static_cast<std::uint64_t>(st.st_size);
    // The sidecar first: its columns say the record size (7 or 9 float64; 7 without a sidecar).
    // It holds no resource, so a throw here leaks nothing.
    std::optional<double> dt = opt.dt, t0 = opt.t0;
    const std::string side = path + ".json";
    if (std::filesystem::exists(side)) {
      read_sidecar(side, &dt, &t0, opt);
    } else if (opt.require_sidecar) {
      throw InputError(side, 0, "", "the binary log's sidecar is missing");
    }
    header_.has_gimbal = ncols_ == kGimbalLogColumns;
    const std::uint64_t record_bytes = ncols_ * sizeof(double);
    records_ = static_cast<std::int64_t>(size / record_bytes);
    if (size % record_bytes != 0)
      throw InputError(path, static_cast<int>(records_ + 1), fmt::format("record {}", records_ + 1),
                       fmt::format("truncated: {} bytes is not a whole number of {}-byte records ({} float64)", size,
                                   record_bytes, ncols_));
    if (side_records_ && static_cast<std::int64_t>(*side_records_) != records_)
      throw InputError(path_, static_cast<int>(records_ + 1), fmt::format("record {}", records_ + 1),
                       fmt::format("truncated: the sidecar says {} records, the file holds {}", *side_records_,
                                   records_));
    // Owned at once: every check below may throw, and a constructor that throws runs no
    // destructor (a FILE* held raw leaked one descriptor per rejected file: fuzz finding).
    f_.reset(std::fopen(path.c_str(), "rb"));
    if (!f_) throw InputError(path, 0, "", "cannot open the file for reading");
    if (opt.site) header_.site = opt.site;
    // Without a stated dt, take it from the first two time stamps.
    buf_.resize(kChunk * ncols_);
    if (!dt || !t0) {
      if (records_ < 2 && !dt)
        throw InputError(path, 0, "dt", "no sidecar states dt, and fewer than two records to infer it from");
      double first[2 * kGimbalLogColumns];
      const std::size_t n = std::fread(first, sizeof(double), 2 * ncols_, f_.get());
      std::rewind(f_.get());
      // No record at all (dt given): t0 = 0, not a value read from nowhere.
      const double ta = n >= ncols_ ? from_le(first[0]) : *dt;
      if (!dt) {
        if (n < 2 * ncols_) throw InputError(path, 0, "dt", "cannot read the first two records");
        dt = from_le(first[ncols_]) - ta;
      }
      // The start from the first time stamp: a NaN there, or a stamp so large that one dt
      // before it overflows, made a header with no finite start (fuzz findings, imu_bin/).
      if (!std::isfinite(ta))
        throw InputError(path, 1, "record 1", fmt::format("t is {}: time stamps must be finite", num(ta)));
      if (!t0) t0 = ta - *dt;
      if (!std::isfinite(*t0))
        throw InputError(path, 1, "record 1",
                         fmt::format("the log's start, one dt before its first time stamp ({} s - {} s), is not a "
                                     "finite time",
                                     num(ta), num(*dt)));
    }
    if (!std::isfinite(*dt) || !(*dt > 0))
      throw InputError(path, 1, "dt", fmt::format("the sampling interval must be positive, got {} s", num(*dt)));
    header_.dt = *dt;
    header_.t0 = *t0;
    times_.emplace(path_, header_.dt, header_.t0, opt.read.time_tolerance);
  }
  const ImuHeader& header() const override { return header_; }

  std::optional<std::int64_t> records() const override { return records_; }

  bool next(imu::ImuSample& out) override {
    if (pos_ == have_) {
      if (record_ >= records_) return false;
      have_ = std::fread(buf_.data(), ncols_ * sizeof(double), kChunk, f_.get());
      pos_ = 0;
      if (have_ == 0)
        throw InputError(path_, static_cast<int>(record_ + 1), fmt::format("record {}", record_ + 1),
                         "read error (the file changed while reading?)");
    }
    const double* r = buf_.data() + pos_ * ncols_;
    ++pos_;
    ++record_;
    double v[kGimbalLogColumns];
    for (std::size_t i = 0; i < ncols_; ++i) {
      v[i] = from_le(r[i]);
      if (!std::isfinite(v[i]))
        throw InputError(path_, static_cast<int>(record_), fmt::format("record {}", record_),
                         fmt::format("{} is {}: values must be finite", column_name(static_cast<int>(i)), num(v[i])));
    }
    out.index = times_->check(v[0], record_, static_cast<int>(record_));
    out.t = v[0];
    out.dtheta = Vec3(v[1], v[2], v[3]);
    out.dv = Vec3(v[4], v[5], v[6]);
    if (ncols_ == kGimbalLogColumns) {
      out.inner = v[7];
      out.outer = v[8];
    } else {
      out.inner = out.outer = std::numeric_limits<double>::quiet_NaN();
    }
    return true;
  }

 private:
  static double from_le(double v) { return to_little_endian(v); }

  void read_sidecar(const std::string& side, std::optional<double>* dt, std::optional<double>* t0,
                    const BinReadOptions& opt) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text_file(side));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(side, 0, "", fmt::format("not valid JSON: {}", e.what()));
    }
    if (!j.is_object()) throw InputError(side, 0, "", "expected a JSON object");
    static const char* const kKeys[] = {"format",    "version",  "byte_order",   "columns",       "records",
                                        "dt_s",      "t0_s",     "latitude_deg", "longitude_deg", "height_m",
                                        "pitch_deg", "roll_deg", "heading_deg",  "scheme",        "info"};
    for (const auto& [k, v] : j.items()) {
      bool ok = false;
      for (const char* a : kKeys) ok = ok || k == a;
      if (!ok) throw InputError(side, 0, k, "unknown key");
    }
    auto number = [&](const char* key) -> std::optional<double> {
      if (!j.contains(key)) return std::nullopt;
      if (!j[key].is_number()) throw InputError(side, 0, key, "expected a number");
      const double v = j[key].get<double>();
      if (!std::isfinite(v)) throw InputError(side, 0, key, "expected a finite number");
      return v;
    };
    if (j.value("format", "") != kBinFormat)
      throw InputError(side, 0, "format", fmt::format("expected \"{}\"", kBinFormat));
    if (j.value("byte_order", "little-endian") != "little-endian")
      throw InputError(side, 0, "byte_order", "only \"little-endian\" is supported");
    if (!j.contains("columns") || !j["columns"].is_array() ||
        (j["columns"].size() != kBaseColumns && j["columns"].size() != kGimbalLogColumns))
      throw InputError(side, 0, "columns",
                       fmt::format("expected the 7 column names with units (t, dtheta_xyz, dv_xyz) or 9 (with "
                                   "'inner [rad]', 'outer [rad]'), got {}",
                                   j.contains("columns") && j["columns"].is_array()
                                       ? fmt::format("{} names", j["columns"].size())
                                       : std::string("no list of names")));
    const nlohmann::json& cols = j["columns"];
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const char* want = column_name(static_cast<int>(i));
      if (!cols[i].is_string() || cols[i].get<std::string>() != want)
        throw InputError(side, 0, fmt::format("columns[{}]", i),
                         fmt::format("expected '{}' (name and unit), got {}", want, cols[i].dump()));
    }
    ncols_ = cols.size();
    side_records_ = number("records");  // checked against the file's size by the caller
    // A whole number an int64 holds exactly (a larger double cast to int64 is undefined).
    if (side_records_ && !(*side_records_ >= 0.0 && *side_records_ <= 9.0e15 && std::floor(*side_records_) == *side_records_))
      throw InputError(side, 0, "records", fmt::format("expected a whole number of records, got {}", num(*side_records_)));
    const auto side_dt = number("dt_s");
    if (!side_dt) throw InputError(side, 0, "dt_s", "missing; the sampling interval in seconds");
    if (*dt && std::abs(**dt - *side_dt) > opt.read.time_tolerance * *side_dt)
      throw InputError(side, 0, "dt_s",
                       fmt::format("the sidecar's dt {} s disagrees with the given {} s", num(*side_dt), num(**dt)));
    if (!*dt) *dt = side_dt;
    if (!*t0) *t0 = number("t0_s");
    const auto lat = number("latitude_deg"), lon = number("longitude_deg"), h = number("height_m");
    if (lat && !(std::abs(*lat) <= 90.0))
      throw InputError(side, 0, "latitude_deg", fmt::format("latitude {} deg is outside [-90, 90] deg", num(*lat)));
    if (lat && lon && h) header_.site = earth::Geodetic{*lat * units::deg, *lon * units::deg, *h};
    const auto p = number("pitch_deg"), r = number("roll_deg"), hd = number("heading_deg");
    if (p || r || hd)
      header_.att0 =
          Vec3(p.value_or(0) * units::deg, r.value_or(0) * units::deg, heading_to_yaw(hd.value_or(0) * units::deg));
    if (j.contains("scheme") && j["scheme"].is_string()) header_.scheme = j["scheme"].get<std::string>();
  }

  static constexpr std::size_t kChunk = 8192;
  std::string path_;
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> f_;
  ImuHeader header_;
  std::size_t ncols_ = kBaseColumns;  // per record: 7, or 9 with the gimbal angles (the sidecar's columns)
  std::optional<double> side_records_;
  std::int64_t records_ = 0, record_ = 0;
  std::vector<double> buf_;
  std::size_t pos_ = 0, have_ = 0;
  std::optional<TimeCheck> times_;
};

std::string extension(const std::string& path) { return std::filesystem::path(path).extension().string(); }

}  // namespace

// ---------------------------------------------------------------------------------------


std::unique_ptr<ImuWriter> create_imu_csv(const std::string& path, const ImuHeader& header, const LogInfo& info) {
  return std::make_unique<CsvWriter>(path, header, info);
}

std::unique_ptr<ImuWriter> create_imu_bin(const std::string& path, const ImuHeader& header, const LogInfo& info) {
  return std::make_unique<BinWriter>(path, header, info);
}

std::unique_ptr<ImuWriter> create_imu_log(const std::string& path, const ImuHeader& header, const LogInfo& info) {
  const std::string ext = extension(path);
  if (ext == ".csv") return create_imu_csv(path, header, info);
  if (ext == ".bin") return create_imu_bin(path, header, info);
  throw InputError(path, 0, "", fmt::format("unknown IMU log extension '{}': use .csv or .bin", ext));
}

std::unique_ptr<ImuReader> open_imu_csv(const std::string& path, const ImuReadOptions& options) {
  return std::make_unique<CsvReader>(path, options);
}

std::unique_ptr<ImuReader> open_imu_bin(const std::string& path, const BinReadOptions& options) {
  return std::make_unique<BinReader>(path, options);
}

TruthWriter::TruthWriter(const std::string& path, const ImuHeader& header, std::int64_t decimation, const LogInfo& info)
    : file_(path), decimation_(decimation) {
  if (decimation < 1) throw InputError(path, 0, "decimation", "must be a whole number >= 1");
  std::string head = csv_header(kTruthMagic, header, info);
  head += fmt::format("# every {} samples; attitudes are q_n_p and q_n_b [w,x,y,z] (v_n = q v_p q*)\n", decimation);
  head +=
      "t [s],q_n_p_w,q_n_p_x,q_n_p_y,q_n_p_z,q_n_b_w,q_n_b_x,q_n_b_y,q_n_b_z,pitch [deg],roll [deg],heading [deg],"
      "v_E [m/s],v_N [m/s],v_U [m/s],lat [deg],lon [deg],h [m],inner [deg],outer [deg]\n";
  file_.write(head);
}

void TruthWriter::write(const imu::TruthState& s) {
  const Quat qp = m2q(s.C_n_p), qb = m2q(s.C_n_b);
  const Vec3 att = m2a(s.C_n_b);
  fmt::format_to(std::back_inserter(buf_), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.t, qp.w(),
                 qp.x(), qp.y(), qp.z(), qb.w(), qb.x(), qb.y(), qb.z(), att.x() / units::deg, att.y() / units::deg,
                 yaw_to_heading(att.z()) / units::deg, s.v_n.x(), s.v_n.y(), s.v_n.z(), s.position.lat / units::deg,
                 s.position.lon / units::deg, s.position.h, s.inner / units::deg, s.outer / units::deg);
  if (buf_.size() > (1u << 20)) {
    file_.write(buf_);
    buf_.clear();
  }
}

void TruthWriter::commit() {
  file_.write(buf_);
  buf_.clear();
  file_.commit();
}

}  // namespace rinskit::io
