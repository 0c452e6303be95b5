#include "rinskit/math/euler_kinematics.hpp"

#include <cmath>

namespace rinskit {

void euler_body_rate(const Vec3& att, const Vec3& datt, const Vec3& ddatt, Vec3* w_nb_b, Vec3* dw_nb_b) {
  const double st = std::sin(att.x()), ct = std::cos(att.x());
  const double sg = std::sin(att.y()), cg = std::cos(att.y());
  const double th_d = datt.x(), ga_d = datt.y(), ps_d = datt.z();
  const double th_dd = ddatt.x(), ga_dd = ddatt.y(), ps_dd = ddatt.z();
  *w_nb_b = Vec3(cg * th_d - sg * ct * ps_d, ga_d + st * ps_d, sg * th_d + cg * ct * ps_d);
  *dw_nb_b = Vec3(-sg * ga_d * th_d + cg * th_dd - (cg * ga_d * ct * ps_d - sg * st * th_d * ps_d + sg * ct * ps_dd),
                  ga_dd + ct * th_d * ps_d + st * ps_dd,
                  cg * ga_d * th_d + sg * th_dd + (-sg * ga_d * ct * ps_d - cg * st * th_d * ps_d + cg * ct * ps_dd));
}

}  // namespace rinskit
