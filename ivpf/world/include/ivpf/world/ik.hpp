#pragma once
// Inverse kinematics: a damped-least-squares descent (position, optionally orientation) and a
// null-space clearance refinement for position-only targets (what the goal search of
// goal_search.hpp runs from every seed). Fixed size, no heap, noexcept, no clock.
#include <algorithm>
#include <cstddef>
#include <limits>

#include "kinematics/forward_kinematics.hpp"

namespace ivpf::world {

// One damped-least-squares IK descent from q (in place): position, and orientation when
// `orientation` is not null, at most `iterations` steps. Returns the final position error [m];
// `orientation_error` the angle left [rad].
double ik_descent(const kinematics::Model& m, const kinematics::Vec3& position, const kinematics::Quat* orientation,
                  kinematics::Data& kin, kinematics::JointVector& q, double& orientation_error,
                  int iterations = 300) noexcept;

// Null-space clearance refinement of a position-only IK solution (in place): the redundant
// degrees of freedom (mostly the hand's orientation) climb the central-difference gradient of
// min(clearance(q), wanted) while the primary task holds the tool point on `position`; at most
// `iterations` steps, the gradient step 0.05 rad shrinking by 3 % a step. `clearance` is any
// callable JointVector -> double (the smallest link-obstacle distance). Returns the final
// position error [m]. Used where a solution reaches the target but touches an obstacle, e.g. the
// hand between two spheres it fits only edge-on.
template <typename Clearance>
double ik_refine_clearance(const kinematics::Model& m, const kinematics::Vec3& position, double wanted, Clearance&& clearance,
                           kinematics::Data& kin, kinematics::JointVector& q, int iterations = 150) noexcept {
  constexpr double kLambda = 0.02;
  constexpr double kH = 1e-4;          // rad, central differences
  constexpr double kStepDecay = 0.97;  // the gradient step shrinks: min() makes it oscillate
  constexpr double kMargin = 1e-3;     // rad inside the position limits
  constexpr int n = kinematics::kDof;
  double step = 0.05;
  const auto capped = [&](const kinematics::JointVector& x) { return std::min(clearance(x), wanted); };
  kinematics::Jacobian jac;
  double err = std::numeric_limits<double>::infinity();
  for (int it = 0; it < iterations; ++it) {
    kinematics::forward_kinematics(m, q, kin);
    const kinematics::Vec3 e = position - kinematics::tool_pose(kin).translation();
    err = e.norm();
    const double c = clearance(q);
    if (c >= wanted && err < 1e-6) break;
    kinematics::tool_jacobian(kin, jac);
    const Eigen::Matrix<double, 3, n> jp = jac.topRows<3>();
    const Eigen::Matrix<double, n, 3> jp_pinv =
        jp.transpose() * (jp * jp.transpose() + kLambda * kLambda * Eigen::Matrix3d::Identity()).inverse();
    kinematics::JointVector dq = jp_pinv * e;
    if (c < wanted) {
      kinematics::JointVector grad;
      for (int i = 0; i < n; ++i) {
        kinematics::JointVector qp = q;
        kinematics::JointVector qm = q;
        qp[i] += kH;
        qm[i] -= kH;
        grad[i] = (capped(qp) - capped(qm)) / (2.0 * kH);
      }
      const kinematics::JointVector g = (Eigen::Matrix<double, n, n>::Identity() - jp_pinv * jp) * grad;
      const double gn = g.norm();
      if (gn > 1e-12) dq += (step / gn) * g;
      step *= kStepDecay;
    }
    q += dq;
    for (int i = 0; i < n; ++i) {
      const kinematics::JointLimit& lim = m.limits[static_cast<std::size_t>(i)];
      if (!lim.continuous) q[i] = std::clamp(q[i], lim.lower + kMargin, lim.upper - kMargin);
    }
  }
  return err;
}

}  // namespace ivpf::world
