// Damped least squares with the dynamic damping factor: eqs. (24)-(26).
#include "ivpf/damped_least_squares.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace ivpf {

using kinematics::Jacobian;
using kinematics::JointVector;
using kinematics::Twist;

double damping_factor(double k_const, double d_threshold, double c) noexcept {
  const double x = d_threshold + (c > 0.0 ? c : 0.0);
  if (!(x < std::numbers::pi / 2.0)) {
    return 0.0;  // tan(d + c) has reached +infinity: no damping (eq. 24 becomes eq. 23)
  }
  return k_const / (std::tan(x) + k_const);  // eq. (25)
}

namespace {

DlsResult solve_twist(const Jacobian& jac, const Twist& xdot, double lambda, double c) noexcept {
  DlsResult r;
  r.c = c;
  r.lambda = lambda;
  if (lambda == 0.0) {
    r.qdot = jac.partialPivLu().solve(xdot);  // eq. (23)
  } else {
    Eigen::Matrix<double, 6, 6> a = jac.transpose() * jac;
    a.diagonal().array() += lambda * lambda;
    r.qdot = a.ldlt().solve(jac.transpose() * xdot);  // eq. (24)
  }
  return r;
}

// c of eq. (26) for the 3 x link linear point Jacobian: sqrt(det(J J^T)) when J has at least as
// many columns as rows, else sqrt(det(J^T J)) (the volume spanned by its columns).
double point_condition(const Eigen::Matrix<double, 3, 6>& jv, int link) noexcept {
  if (link >= 3) {
    const Eigen::Matrix3d m = jv * jv.transpose();
    return std::sqrt(std::max(0.0, m.determinant()));
  }
  if (link == 2) {
    const Eigen::Matrix2d m = jv.leftCols<2>().transpose() * jv.leftCols<2>();
    return std::sqrt(std::max(0.0, m.determinant()));
  }
  return link == 1 ? jv.col(0).norm() : 0.0;
}

DlsResult solve_point(const Jacobian& jac, int link, const Eigen::Vector3d& v, double lambda,
                      double c) noexcept {
  DlsResult r;
  r.c = c;
  r.lambda = lambda;
  if (link <= 0) {
    return r;
  }
  const Eigen::Matrix<double, 3, 6> jv = jac.topRows<3>();
  if (link >= 3) {
    // J^T (J J^T + lambda^2 I)^-1 v: the same as eq. (24) (push-through identity), and well posed
    // at lambda = 0 whenever J has full row rank.
    Eigen::Matrix3d m = jv * jv.transpose();
    m.diagonal().array() += lambda * lambda;
    r.qdot = jv.transpose() * m.ldlt().solve(v);
  } else {
    // Fewer columns than rows: eq. (24) in the space of the first `link` joints, the unused
    // joints decoupled with a unit diagonal so they stay exactly zero.
    Eigen::Matrix<double, 6, 6> a = jv.transpose() * jv;
    a.diagonal().array() += lambda * lambda;
    for (int k = link; k < 6; ++k) {
      a.row(k).setZero();
      a.col(k).setZero();
      a(k, k) = 1.0;
    }
    JointVector rhs = jv.transpose() * v;
    for (int k = link; k < 6; ++k) {
      rhs[k] = 0.0;
    }
    r.qdot = a.ldlt().solve(rhs);
  }
  for (int k = link; k < 6; ++k) {
    r.qdot[k] = 0.0;
  }
  return r;
}

}  // namespace

DlsResult dls_twist(const Parameters& p, const Jacobian& jac, const Twist& xdot) noexcept {
  const double c = std::abs(jac.determinant());  // eq. (26): sqrt(det(J J^T)) = |det J|
  return solve_twist(jac, xdot, damping_factor(p.k_const, p.d_threshold, c), c);
}

DlsResult dls_twist_fixed(const Jacobian& jac, const Twist& xdot, double lambda) noexcept {
  return solve_twist(jac, xdot, lambda, std::abs(jac.determinant()));
}

DlsResult dls_point(const Parameters& p, const Jacobian& jac, int link,
                    const Eigen::Vector3d& v) noexcept {
  const Eigen::Matrix<double, 3, 6> jv = jac.topRows<3>();
  const double c = point_condition(jv, link);
  return solve_point(jac, link, v, damping_factor(p.k_const, p.d_threshold_point, c), c);
}

DlsResult dls_point_fixed(const Jacobian& jac, int link, const Eigen::Vector3d& v,
                          double lambda) noexcept {
  const Eigen::Matrix<double, 3, 6> jv = jac.topRows<3>();
  return solve_point(jac, link, v, lambda, point_condition(jv, link));
}

}  // namespace ivpf
