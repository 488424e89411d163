// Attractive field: eqs. (9)-(11).
#include <cmath>

#include "ivpf/fields.hpp"
#include "kinematics/orientation.hpp"

namespace ivpf {

Vec3 attractive_linear_velocity(const Parameters& p, const Vec3& ee, const Vec3& target) noexcept {
  const Vec3 d = target - ee;
  const double rho_g = d.norm();
  if (rho_g < p.rho_g0) {
    return p.zeta * d;  // eq. (10), rho_g < rho_g0: magnitude zeta * rho_g
  }
  // eq. (10), rho_g >= rho_g0: constant magnitude zeta * s; s = rho_g0 keeps it continuous.
  const double s = p.s < 0.0 ? p.rho_g0 : p.s;
  return (p.zeta * s / rho_g) * d;
}

Vec3 attractive_angular_velocity(const Parameters& p, const Mat3& r_ee, const Vec3& actuator,
                                 const Vec3& aim, const Target& target) noexcept {
  Mat3 r_err;
  if (p.orientation == OrientationMode::kNone) {
    return Vec3::Zero();
  }
  if (p.orientation == OrientationMode::kFullOrientation && target.has_orientation) {
    // The rotation that takes the current tool orientation to the target's, in base axes.
    r_err = target.orientation.normalized().toRotationMatrix() * r_ee.transpose();
  } else {
    // Eq. (11): A = the hand's approach axis, B = the direction from the joint-6 actuator to the
    // aim point; B is A rotated about k by theta.
    const Vec3 a_dir = r_ee.col(2);
    const Vec3 b_dir = aim - actuator;
    const kinematics::AxisAngle kt = kinematics::rotation_between(a_dir, b_dir);
    r_err = Eigen::AngleAxisd(kt.angle, kt.axis).toRotationMatrix();
  }
  const Vec3 e = p.angular_law == AngularLaw::kEulerXyz ? kinematics::euler_xyz_from_matrix(r_err)
                                                         : kinematics::rotation_vector(r_err);
  Vec3 w = p.zeta_a * e;  // eq. (11)
  const double norm = w.norm();
  if (p.max_angular_speed > 0.0 && norm > p.max_angular_speed) {
    w *= p.max_angular_speed / norm;
  }
  return w;
}

}  // namespace ivpf
