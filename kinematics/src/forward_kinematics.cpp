#include "kinematics/forward_kinematics.hpp"

#include <cmath>

namespace kinematics {

// Frame i from frame i-1 (docs/kinematics.md): T_i = T_{i-1} A_i with A_i = Rz(theta) Tz(d)
// Tx(a) Rx(alpha), whose rotation columns are (ct, st, 0), (-st ca, ct ca, sa) and
// (st sa, -ct sa, ca) and whose translation is (a ct, a st, d). Written on the columns x, y, z of
// R_{i-1} as rotation + translation: the zero of A_i and the a = 0 rows cost nothing, one sincos
// per joint (GCC pairs the two calls), and sin/cos of alpha (constants) once per alpha value.
// Within 1e-15 of the 4x4 DH product it replaces (tests/kinematics/test_model.cpp).
void forward_kinematics(const Model& model, const JointVector& q, Data& data) noexcept {
  data.q = q;
  data.frames[0] = Iso3::Identity();
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const DhRow& row = model.dh[k];
    if (!(data.alpha[k] == row.alpha)) {  // a new model (or the first call): NaN never matches
      data.alpha[k] = row.alpha;
      data.cos_alpha[k] = std::cos(row.alpha);
      data.sin_alpha[k] = std::sin(row.alpha);
    }
    const double ca = data.cos_alpha[k];
    const double sa = data.sin_alpha[k];
    const double theta = row.theta_sign * q[i] + row.theta_offset;
    const double ct = std::cos(theta);  // one sincos (GCC pairs the two calls)
    const double st = std::sin(theta);
    const Iso3& prev = data.frames[k];
    const Mat3& r = prev.linear();
    const Vec3 x = r.col(0);
    const Vec3 y = r.col(1);
    const Vec3 z = r.col(2);
    data.axis_world[k] = row.theta_sign * z;
    data.axis_origin[k] = prev.translation();
    Iso3& next = data.frames[k + 1];
    const double a01 = -st * ca;
    const double a11 = ct * ca;
    const double a02 = st * sa;
    const double a12 = -ct * sa;
    next.linear().col(0) = x * ct + y * st;
    next.linear().col(1) = x * a01 + y * a11 + z * sa;
    next.linear().col(2) = x * a02 + y * a12 + z * ca;
    if (row.a != 0.0) {
      next.translation() = (x * (row.a * ct) + y * (row.a * st) + z * row.d) + prev.translation();
    } else {
      next.translation() = z * row.d + prev.translation();
    }
    next.makeAffine();
  }
  data.frames[kToolFrame] = data.frames[kDof] * model.tool;
}

void point_jacobian(const Data& data, int link, const Vec3& p, Jacobian& jac) noexcept {
  const int n = link < 0 ? 0 : (link > kDof ? kDof : link);
  for (int j = 0; j < n; ++j) {
    const Vec3& z = data.axis_world[static_cast<std::size_t>(j)];
    jac.col(j).head<3>() = z.cross(p - data.axis_origin[static_cast<std::size_t>(j)]);
    jac.col(j).tail<3>() = z;
  }
  for (int j = n; j < kDof; ++j) {
    jac.col(j).setZero();
  }
}

void tool_jacobian(const Data& data, Jacobian& jac) noexcept {
  point_jacobian(data, kDof, data.frames[kToolFrame].translation(), jac);
}

}  // namespace kinematics
