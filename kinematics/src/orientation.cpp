#include "kinematics/orientation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kinematics {

Mat3 matrix_from_euler_xyz(const Vec3& abc) noexcept {
  return (Eigen::AngleAxisd(abc.x(), Vec3::UnitX()) * Eigen::AngleAxisd(abc.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(abc.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

Vec3 euler_xyz_from_matrix(const Mat3& r) noexcept {
  // R = Rx(a) Ry(b) Rz(c):
  //   R(0,2) = sin b, R(1,2) = -sin a cos b, R(2,2) = cos a cos b.
  // a comes from the last column; then M = Rx(a)^T R = Ry(b) Rz(c) has the well-conditioned row
  // M(1,:) = (sin c, cos c, 0) and M(2,2) = cos b >= 0. Taking c from M rather than from R(0,0),
  // R(0,1) (which carry the factor cos b) keeps R = Rx(a) Ry(b) Rz(c) to rounding even a hair away
  // from gimbal lock, where a and c individually are ill-conditioned.
  const double cb = std::hypot(r(1, 2), r(2, 2));
  const double sb = std::clamp(r(0, 2), -1.0, 1.0);
  if (cb > 1e-12) {
    const double a = std::atan2(-r(1, 2), r(2, 2));
    const double ca = std::cos(a);
    const double sa = std::sin(a);
    const double m10 = ca * r(1, 0) + sa * r(2, 0);
    const double m11 = ca * r(1, 1) + sa * r(2, 1);
    const double m22 = -sa * r(1, 2) + ca * r(2, 2);
    return {a, std::atan2(sb, m22), std::atan2(m10, m11)};
  }
  // Gimbal lock (b = +-pi/2): only a + c or a - c is defined. With c = 0, R = Rx(a) Ry(b) has
  // R(2,1) = sin a and R(1,1) = cos a.
  const double half_pi = std::numbers::pi / 2.0;
  return {std::atan2(r(2, 1), r(1, 1)), sb > 0.0 ? half_pi : -half_pi, 0.0};
}

Quat quaternion_from_euler_xyz(const Vec3& abc) noexcept {
  return Quat(Eigen::AngleAxisd(abc.x(), Vec3::UnitX()) * Eigen::AngleAxisd(abc.y(), Vec3::UnitY()) *
              Eigen::AngleAxisd(abc.z(), Vec3::UnitZ()));
}

Vec3 euler_xyz_from_quaternion(const Quat& q) noexcept {
  return euler_xyz_from_matrix(q.normalized().toRotationMatrix());
}

AxisAngle rotation_between(const Vec3& from, const Vec3& to) noexcept {
  const double nf = from.norm();
  const double nt = to.norm();
  if (!(nf > 1e-15) || !(nt > 1e-15) || !std::isfinite(nf) || !std::isfinite(nt)) {
    return {Vec3::UnitZ(), 0.0};
  }
  const Vec3 a = from / nf;
  const Vec3 b = to / nt;
  const Vec3 c = a.cross(b);
  const double s = c.norm();
  const double cosine = a.dot(b);
  const double angle = std::atan2(s, cosine);  // robust at both ends, in [0, pi]
  if (s > 1e-12) {
    // a x b is orthogonal to a only to absolute rounding (~1e-16), which is large relative to |c|
    // near antiparallel; project it out so that the rotation maps a onto b to rounding there too.
    const Vec3 k = c - c.dot(a) * a;
    return {k.normalized(), angle};
  }
  if (cosine > 0.0) {
    return {Vec3::UnitZ(), 0.0};
  }
  // Antiparallel: any axis orthogonal to a; take the one built from a's smallest component.
  Eigen::Index k = 0;
  a.cwiseAbs().minCoeff(&k);
  Vec3 e = Vec3::Zero();
  e[k] = 1.0;
  return {a.cross(e).normalized(), std::numbers::pi};
}

Vec3 rotation_vector(const Mat3& r) noexcept {
  const Eigen::AngleAxisd aa(r);
  double angle = aa.angle();
  Vec3 axis = aa.axis();
  if (angle > std::numbers::pi) {
    angle = 2.0 * std::numbers::pi - angle;
    axis = -axis;
  }
  return axis * angle;
}

}  // namespace kinematics
