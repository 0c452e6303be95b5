#include "rinskit/io/imu_reader.hpp"

#include <filesystem>
#include <fstream>

#include "rinskit/imu/compensation.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/imu_file.hpp"
#include "rinskit/io/psins_imu.hpp"

namespace rinskit::io {
namespace {
// First non-blank byte of the file: '%' starts a PSINS .imu file, '#' or a letter a CSV log.
char first_char(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c))
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return c;
  return 0;
}

class CompensatedReader final : public ImuReader {
 public:
  CompensatedReader(std::unique_ptr<ImuReader> log, const imu::Compensator& comp)
      : log_(std::move(log)), comp_(comp) {}
  const ImuHeader& header() const override { return log_->header(); }
  bool next(imu::ImuSample& out) override {
    if (!log_->next(out)) return false;
    comp_.apply(&out);
    return true;
  }
  std::optional<std::int64_t> records() const override { return log_->records(); }

 private:
  std::unique_ptr<ImuReader> log_;
  imu::Compensator comp_;
};
}  // namespace

std::unique_ptr<ImuReader> compensated(std::unique_ptr<ImuReader> log, const imu::ImuErrorModel& calibration,
                                       const std::string& origin) {
  const double dt = log->header().dt;
  if (!(dt > 0)) throw InputError(origin, 0, "dt", "the log states no sampling interval to compensate with");
  try {
    const imu::Compensator comp(calibration, dt);
    return std::make_unique<CompensatedReader>(std::move(log), comp);
  } catch (const std::invalid_argument& e) {
    throw InputError(calibration.name, 0, "", e.what());
  }
}

std::unique_ptr<ImuReader> open_imu_log(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "", "no such file");
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".imu") return open_psins_imu(path);
  if (ext == ".csv") return open_imu_csv(path);
  if (ext == ".bin") return open_imu_bin(path);
  // No known extension: tell the text formats apart by their first character.
  const char c = first_char(path);
  if (c == '%') return open_psins_imu(path);
  if (c == '#') return open_imu_csv(path);
  throw InputError(path, 0, "",
                   "unknown IMU log type: expected .imu (PSINS text), .csv (rinskit CSV) or .bin (float64 "
                   "records t, dθ, dv [, inner, outer] with a .bin.json sidecar)");
}

}  // namespace rinskit::io
