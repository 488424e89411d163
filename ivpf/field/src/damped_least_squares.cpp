// Damped least squares with the dynamic damping factor: eqs. (24)-(26).
#include "ivpf/damped_least_squares.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "point_solve.hpp"

namespace ivpf {

using kinematics::Jacobian;
using kinematics::JointVector;
using kinematics::Twist;

double damping_factor(double k_const, double d_threshold, double c) noexcept {
  return point_solve::damping(k_const, d_threshold, c);
}

namespace {

// lu: the partial-pivoting LU of jac, which jac.determinant() computes for a 6 x 6 matrix anyway
// (Eigen 3.4), so c of eq. (26) and the undamped solve of eq. (23) share one factorisation.
DlsResult solve_twist(const Jacobian& jac, const Eigen::PartialPivLU<Jacobian>& lu, const Twist& xdot,
                      double lambda, double c) noexcept {
  DlsResult r;
  r.c = c;
  r.lambda = lambda;
  if (lambda == 0.0) {
    r.qdot = lu.solve(xdot);  // eq. (23)
  } else {
    Eigen::Matrix<double, 6, 6> a = jac.transpose() * jac;
    a.diagonal().array() += lambda * lambda;
    r.qdot = a.ldlt().solve(jac.transpose() * xdot);  // eq. (24)
  }
  return r;
}

}  // namespace

DlsResult dls_twist(const Parameters& p, const Jacobian& jac, const Twist& xdot) noexcept {
  const Eigen::PartialPivLU<Jacobian> lu(jac);
  const double c = std::abs(lu.determinant());  // eq. (26): sqrt(det(J J^T)) = |det J|
  return solve_twist(jac, lu, xdot, damping_factor(p.k_const, p.d_threshold, c), c);
}

DlsResult dls_twist_fixed(const Jacobian& jac, const Twist& xdot, double lambda) noexcept {
  const Eigen::PartialPivLU<Jacobian> lu(jac);
  return solve_twist(jac, lu, xdot, lambda, std::abs(lu.determinant()));
}

DlsResult dls_point(const Parameters& p, const Jacobian& jac, int link,
                    const Eigen::Vector3d& v) noexcept {
  return point_solve::adaptive(p, jac.topRows<3>(), link, v);
}

DlsResult dls_point_fixed(const Jacobian& jac, int link, const Eigen::Vector3d& v,
                          double lambda) noexcept {
  return point_solve::fixed(jac.topRows<3>(), link, v, lambda);
}

DlsResult dls_point_linear(const Parameters& p, const PointJacobian& jv, int link,
                           const Eigen::Vector3d& v) noexcept {
  return point_solve::adaptive(p, jv, link, v);
}

DlsResult dls_point_linear_fixed(const PointJacobian& jv, int link, const Eigen::Vector3d& v,
                                 double lambda) noexcept {
  return point_solve::fixed(jv, link, v, lambda);
}

}  // namespace ivpf
