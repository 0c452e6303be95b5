#include "rinskit/io/imu_memory.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <utility>

#include "rinskit/io/errors.hpp"

namespace rinskit::io {
namespace {

class MemoryReader final : public ImuReader {
 public:
  MemoryReader(const ImuArrays& data, const ImuHeader& header) : data_(data), header_(header) {}
  const ImuHeader& header() const override { return header_; }
  bool next(imu::ImuSample& out) override {
    if (k_ >= data_.n) return false;
    const std::int64_t k = k_++;
    // As the .bin reader: the index counts from 1, the time stamp is the record's own.
    out.index = k + 1;
    out.t = data_.t[k];
    out.dtheta = Vec3(data_.dtheta[3 * k], data_.dtheta[3 * k + 1], data_.dtheta[3 * k + 2]);
    out.dv = Vec3(data_.dv[3 * k], data_.dv[3 * k + 1], data_.dv[3 * k + 2]);
    out.inner = out.outer = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  std::optional<std::int64_t> records() const override { return data_.n; }

 private:
  ImuArrays data_;
  ImuHeader header_;
  std::int64_t k_ = 0;
};

std::string num(double v) { return fmt::format("{}", v); }

}  // namespace

MemoryImuLog::MemoryImuLog(const ImuArrays& data, ImuHeader header, std::optional<double> dt, std::string origin,
                           double time_tolerance)
    : data_(data), header_(std::move(header)), origin_(std::move(origin)) {
  header_.format = "arrays";
  header_.has_gimbal = false;
  if (data_.n < 0 || (data_.n > 0 && (!data_.t || !data_.dtheta || !data_.dv)))
    throw InputError(origin_, 0, "t", "no samples");
  // Every value finite, before anything is read.
  for (std::int64_t k = 0; k < data_.n; ++k) {
    if (!std::isfinite(data_.t[k]))
      throw InputError(origin_, 0, "t", fmt::format("t[{}] is {}: values must be finite", k, num(data_.t[k])));
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(data_.dtheta[3 * k + i]))
        throw InputError(origin_, 0, "dtheta",
                         fmt::format("dtheta[{}, {}] is {}: values must be finite", k, i, num(data_.dtheta[3 * k + i])));
      if (!std::isfinite(data_.dv[3 * k + i]))
        throw InputError(origin_, 0, "dv",
                         fmt::format("dv[{}, {}] is {}: values must be finite", k, i, num(data_.dv[3 * k + i])));
    }
  }
  const char* dt_field = dt ? "rate" : "t";
  if (!dt) {
    if (data_.n < 2) throw InputError(origin_, 0, "t", "fewer than two samples to infer the rate from: give the rate");
    dt = data_.t[1] - data_.t[0];
  }
  if (!std::isfinite(*dt) || !(*dt > 0))
    throw InputError(origin_, 0, dt_field, fmt::format("the sampling interval must be positive, got {} s", num(*dt)));
  header_.dt = *dt;
  header_.t0 = data_.n > 0 ? data_.t[0] - *dt : 0.0;
  // Each time stamp t0 + k·dt within the tolerance (the readers' check).
  for (std::int64_t k = 0; k < data_.n; ++k) {
    const double expect = header_.t0 + static_cast<double>(k + 1) * header_.dt;
    if (std::abs(data_.t[k] - expect) <= time_tolerance * header_.dt) continue;
    const double step = data_.t[k] - data_.t[k - 1];  // k >= 1: sample 0 defines t0
    if (step <= 0)
      throw InputError(origin_, 0, "t",
                       fmt::format("time goes backwards or repeats at t[{}]: {} s after {} s", k, num(data_.t[k]),
                                   num(data_.t[k - 1])));
    throw InputError(origin_, 0, dt_field,
                     fmt::format("the time stamps disagree with the sampling interval {} s ({} Hz): t[{}] is {} s, "
                                 "expected {} s",
                                 num(header_.dt), num(1.0 / header_.dt), k, num(data_.t[k]), num(expect)));
  }
}

std::unique_ptr<ImuReader> MemoryImuLog::open() const { return std::make_unique<MemoryReader>(data_, header_); }

}  // namespace rinskit::io
