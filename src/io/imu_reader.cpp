#include "rinskit/io/imu_reader.hpp"

#include <filesystem>
#include <fstream>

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
}  // namespace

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
                   "records t, dθ, dv with a .bin.json sidecar)");
}

}  // namespace rinskit::io
