#include "rinskit/pipeline/navigation_errors.hpp"

#include <algorithm>
#include <cmath>

namespace rinskit::pipeline {

void ErrorStatistics::add(const Vec3& dpos_enu, const Vec3& dv_n, const Vec3& phi) {
  max_abs_dv = max_abs_dv.cwiseMax(dv_n.cwiseAbs());
  final_horizontal = std::hypot(dpos_enu.x(), dpos_enu.y());
  max_horizontal = std::max(max_horizontal, final_horizontal);
  max_att = std::max(max_att, phi.norm());
  max_abs_phi = max_abs_phi.cwiseMax(phi.cwiseAbs());
  ++compared;
}

}  // namespace rinskit::pipeline
