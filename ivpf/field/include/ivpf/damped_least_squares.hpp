#pragma once
// Damped least squares with the dynamic damping factor, eqs. (24)-(26).
#include "ivpf/parameters.hpp"
#include "kinematics/types.hpp"

namespace ivpf {

struct DlsResult {
  kinematics::JointVector qdot = kinematics::JointVector::Zero();
  double c = 0.0;       // eq. (26), generalised to non-square Jacobians (docs/ivpf.md)
  double lambda = 0.0;  // eq. (25)
};

// Eq. (25), made well defined: lambda = k / (tan(d + c) + k) while d + c < pi/2, and 0 beyond
// (where tan(d + c) has passed +infinity). c < 0 is treated as 0.
double damping_factor(double k_const, double d_threshold, double c) noexcept;

// qdot = (J^T J + lambda^2 I)^-1 J^T xdot for the full 6x6 tool Jacobian and twist [v; w].
DlsResult dls_twist(const Parameters& p, const kinematics::Jacobian& jac,
                    const kinematics::Twist& xdot) noexcept;

// The same for a linear velocity of a point on link `link` (1..6): J is the 3 x link linear part
// of the point Jacobian (columns beyond `link` are zero and stay zero in qdot).
DlsResult dls_point(const Parameters& p, const kinematics::Jacobian& jac, int link,
                    const Eigen::Vector3d& v) noexcept;

// Fixed damping (for the plain VPF baseline, eqs. 7-8): lambda given, c still reported.
DlsResult dls_twist_fixed(const kinematics::Jacobian& jac, const kinematics::Twist& xdot,
                          double lambda) noexcept;
DlsResult dls_point_fixed(const kinematics::Jacobian& jac, int link, const Eigen::Vector3d& v,
                          double lambda) noexcept;

// The same two on the linear rows alone (the top 3 rows of the point Jacobian, columns beyond
// `link` zero), for a caller that forms only those: the same results as dls_point() and
// dls_point_fixed() given the full Jacobian.
using PointJacobian = Eigen::Matrix<double, 3, kinematics::kDof>;
DlsResult dls_point_linear(const Parameters& p, const PointJacobian& jv, int link,
                           const Eigen::Vector3d& v) noexcept;
DlsResult dls_point_linear_fixed(const PointJacobian& jv, int link, const Eigen::Vector3d& v,
                                 double lambda) noexcept;

}  // namespace ivpf
