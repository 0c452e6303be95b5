#include "rinskit/io/psins_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "rinskit/io/errors.hpp"

namespace rinskit::io {

imu::ImuErrorModel load_psins_clbt_csv(const std::string& path, PsinsClbtKind kind) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the file");
  std::string line;
  if (!std::getline(in, line) || line.rfind("field,row,col,value_SI", 0) != 0)
    throw InputError(path, 1, "", "expected the header 'field,row,col,value_SI,...'");
  // Sizes of the fields (rows × columns).
  const std::map<std::string, std::pair<int, int>> shape = {{"Kg", {3, 3}},  {"Ka", {3, 3}}, {"eb", {3, 1}},
                                                           {"db", {3, 1}},  {"Ka2", {3, 1}}, {"rx", {3, 1}},
                                                           {"ry", {3, 1}},  {"rz", {3, 1}}, {"tGA", {1, 1}}};
  std::map<std::string, Eigen::Matrix3d> v;
  std::map<std::string, int> seen;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string f, r, c, x;
    std::getline(ss, f, ',');
    std::getline(ss, r, ',');
    std::getline(ss, c, ',');
    std::getline(ss, x, ',');
    const auto it = shape.find(f);
    if (it == shape.end())
      throw InputError(path, n, "field", fmt::format("unknown field '{}': expected Kg, Ka, eb, db, Ka2, rx, ry, rz, tGA", f));
    int i = 0, j = 0;
    double val = 0;
    try {
      size_t a = 0, b = 0, e = 0;
      i = std::stoi(r, &a) - 1;
      j = std::stoi(c, &b) - 1;
      val = std::stod(x, &e);
      if (a != r.size() || b != c.size() || e != x.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(path, n, f, "expected integers row and col and a number value_SI");
    }
    if (i < 0 || j < 0 || i >= it->second.first || j >= it->second.second || !std::isfinite(val))
      throw InputError(path, n, f, fmt::format("row {} col {} outside the {}x{} field, or a non-finite value", i + 1,
                                              j + 1, it->second.first, it->second.second));
    if (!v.count(f)) v[f] = Eigen::Matrix3d::Zero();
    v[f](i, j) = val;
    ++seen[f];
  }
  for (const auto& [f, s] : shape)
    if (seen[f] != s.first * s.second)
      throw InputError(path, 0, f, fmt::format("expected {} values of {}, found {}", s.first * s.second, f, seen[f]));
  const Mat3 Kg = v["Kg"], Ka = v["Ka"];
  const Vec3 eb = v["eb"].col(0), db = v["db"].col(0), ka2 = v["Ka2"].col(0);
  Mat3 r;
  r << v["rx"].col(0), v["ry"].col(0), v["rz"].col(0);
  const double tga = v["tGA"](0, 0);
  imu::ImuErrorModel m = imu::perfect_imu();
  m.name = kind == PsinsClbtKind::kAppliedErrors ? "psins-applied" : "psins-estimate";
  m.source = path;
  const Mat3 I = Mat3::Identity();
  if (kind == PsinsClbtKind::kAppliedErrors) {
    m.gyro.E = Kg - I;
    m.gyro.bias = -eb;
    m.accel.K = Ka - I;
    m.accel.bias = -db;
    m.accel.nonlinearity = -ka2;
    m.accel.lever_arm = -r;
    m.accel.time_offset = -tga;
  } else {
    if (std::abs(Kg.determinant()) < 1e-6 || std::abs(Ka.determinant()) < 1e-6)
      throw InputError(path, 0, "Kg", "Kg or Ka is singular");
    const Mat3 Gi = Kg.inverse(), Ai = Ka.inverse();
    m.gyro.E = Gi - I;
    m.gyro.bias = Gi * eb;
    m.accel.K = Ai - I;
    m.accel.bias = Ai * db;
    m.accel.nonlinearity = ka2;
    m.accel.lever_arm = r;
    m.accel.time_offset = tga;
  }
  return m;
}

}  // namespace rinskit::io
