#include "rinskit/pipeline/navigation_errors.hpp"

#include <algorithm>
#include <cmath>

#include "rinskit/math/so3.hpp"

namespace rinskit::pipeline {

NavEpoch epoch_against(double t, const nav::NavState& state, const imu::TruthState& tr) {
  NavEpoch e;
  e.t = t;
  e.state = state;
  e.C_b_p = tr.C_b_p;
  e.dpos_enu = nav::position_error_enu(state.pos, tr.position);
  e.dv_n = state.v_n - tr.v_n;
  e.phi = nav::misalignment(q2m(state.q_n_p), tr.C_n_p);
  e.has_error = true;
  return e;
}

void ErrorStatistics::add(const Vec3& dpos_enu, const Vec3& dv_n, const Vec3& phi) {
  max_abs_dv = max_abs_dv.cwiseMax(dv_n.cwiseAbs());
  final_horizontal = std::hypot(dpos_enu.x(), dpos_enu.y());
  max_horizontal = std::max(max_horizontal, final_horizontal);
  max_att = std::max(max_att, phi.norm());
  max_abs_phi = max_abs_phi.cwiseMax(phi.cwiseAbs());
  ++compared;
}

}  // namespace rinskit::pipeline
