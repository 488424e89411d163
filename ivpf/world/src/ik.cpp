// Inverse kinematics (see ik.hpp).
#include "ivpf/world/ik.hpp"

#include <algorithm>
#include <cmath>

#include "joint_space.hpp"

namespace ivpf::world {

namespace {

using kinematics::Quat;
using kinematics::Vec3;

double inf_norm(const JointVector& v) noexcept { return v.cwiseAbs().maxCoeff(); }
}  // namespace

double ik_descent(const kinematics::Model& m, const Vec3& position, const Quat* orientation, kinematics::Data& kin,
                  JointVector& q, double& orientation_error, int iterations) noexcept {
  constexpr double kLambda = 0.02;
  constexpr double kMaxStep = 0.2;  // rad per iteration (infinity norm)
  constexpr double kMargin = 1e-3;  // rad inside the position limits
  kinematics::Jacobian jac;
  double err = kInf;
  orientation_error = 0.0;
  for (int it = 0; it < iterations; ++it) {
    kinematics::forward_kinematics(m, q, kin);
    const kinematics::Iso3& tool = kinematics::tool_pose(kin);
    const Vec3 e = position - tool.translation();
    err = e.norm();
    Vec3 e_rot = Vec3::Zero();
    if (orientation != nullptr) {
      const Eigen::AngleAxisd aa(orientation->normalized().toRotationMatrix() * tool.linear().transpose());
      e_rot = aa.angle() * aa.axis();
      orientation_error = aa.angle();
    }
    if (err < 1e-6 && orientation_error < 1e-5) break;
    kinematics::tool_jacobian(kin, jac);
    JointVector dq;
    if (orientation != nullptr) {
      kinematics::Twist xe;
      xe << e, e_rot;
      const Eigen::Matrix<double, 6, 6> a =
          jac * jac.transpose() + kLambda * kLambda * Eigen::Matrix<double, 6, 6>::Identity();
      dq = jac.transpose() * a.ldlt().solve(xe);
    } else {
      const Eigen::Matrix<double, 3, kDof> jp = jac.topRows<3>();
      const Eigen::Matrix3d a = jp * jp.transpose() + kLambda * kLambda * Eigen::Matrix3d::Identity();
      dq = jp.transpose() * a.ldlt().solve(e);
    }
    const double biggest = inf_norm(dq);
    if (!std::isfinite(biggest)) return kInf;
    if (biggest > kMaxStep) dq *= kMaxStep / biggest;
    q += dq;
    for (int i = 0; i < kDof; ++i) {
      const kinematics::JointLimit& lim = m.limits[at(i)];
      if (!lim.continuous) q[i] = std::clamp(q[i], lim.lower + kMargin, lim.upper - kMargin);
    }
  }
  return err;
}

}  // namespace ivpf::world
