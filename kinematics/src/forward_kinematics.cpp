#include "kinematics/forward_kinematics.hpp"

#include <cmath>

namespace kinematics {

void forward_kinematics(const Model& model, const JointVector& q, Data& data) noexcept {
  data.q = q;
  data.frames[0] = Iso3::Identity();
  for (int i = 0; i < kDof; ++i) {
    const DhRow& row = model.dh[static_cast<std::size_t>(i)];
    const double theta = row.theta_sign * q[i] + row.theta_offset;
    const double ct = std::cos(theta);
    const double st = std::sin(theta);
    const double ca = std::cos(row.alpha);
    const double sa = std::sin(row.alpha);
    // A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), written out.
    Iso3 a_i;
    a_i.matrix() << ct, -st * ca, st * sa, row.a * ct,  //
        st, ct * ca, -ct * sa, row.a * st,              //
        0.0, sa, ca, row.d,                             //
        0.0, 0.0, 0.0, 1.0;
    const Iso3& prev = data.frames[static_cast<std::size_t>(i)];
    data.axis_world[static_cast<std::size_t>(i)] = row.theta_sign * prev.linear().col(2);
    data.axis_origin[static_cast<std::size_t>(i)] = prev.translation();
    data.frames[static_cast<std::size_t>(i + 1)] = prev * a_i;
  }
  data.frames[kToolFrame] = data.frames[kDof] * model.tool;
}

void point_jacobian(const Data& data, int link, const Vec3& p, Jacobian& jac) noexcept {
  jac.setZero();
  const int n = link < 0 ? 0 : (link > kDof ? kDof : link);
  for (int j = 0; j < n; ++j) {
    const Vec3& z = data.axis_world[static_cast<std::size_t>(j)];
    jac.col(j).head<3>() = z.cross(p - data.axis_origin[static_cast<std::size_t>(j)]);
    jac.col(j).tail<3>() = z;
  }
}

void tool_jacobian(const Data& data, Jacobian& jac) noexcept {
  point_jacobian(data, kDof, data.frames[kToolFrame].translation(), jac);
}

}  // namespace kinematics
