// Damped least squares with the dynamic damping factor, eqs. (24)-(26), on the J2N6S200.
#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/SVD>

#include "ivpf/damped_least_squares.hpp"
#include "kinematics/forward_kinematics.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::Jacobian;
using kinematics::JointVector;
using kinematics::Twist;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

Jacobian tool_jacobian_at(const JointVector& q) {
  static const kinematics::Model model = kinematics::j2n6s200();
  kinematics::Data data;
  kinematics::forward_kinematics(model, q, data);
  Jacobian j;
  kinematics::tool_jacobian(data, j);
  return j;
}
}  // namespace

TEST_GROUP(DampingFactor){};

TEST(DampingFactor, Equation25AndItsWellDefinedContinuation) {
  const double k = 10.0;
  const double d = 1.5;
  DOUBLES_EQUAL(k / (std::tan(d) + k), ivpf::damping_factor(k, d, 0.0), 1e-15);
  DOUBLES_EQUAL(k / (std::tan(d + 0.05) + k), ivpf::damping_factor(k, d, 0.05), 1e-15);
  // Past pi/2 tan() turns negative and periodic: the damping is defined as zero there.
  DOUBLES_EQUAL(0.0, ivpf::damping_factor(k, d, std::numbers::pi / 2.0 - d), 0.0);
  DOUBLES_EQUAL(0.0, ivpf::damping_factor(k, d, 2.0), 0.0);
  DOUBLES_EQUAL(0.0, ivpf::damping_factor(k, d, 100.0), 0.0);
  // Monotone non-increasing in c, and c < 0 is treated as 0.
  double prev = ivpf::damping_factor(k, d, -1.0);
  DOUBLES_EQUAL(ivpf::damping_factor(k, d, 0.0), prev, 0.0);
  for (double c = 0.0; c < 0.2; c += 1e-4) {
    const double l = ivpf::damping_factor(k, d, c);
    CHECK(l <= prev);
    CHECK(l >= 0.0);
    prev = l;
  }
}

TEST_GROUP(Dls){};

TEST(Dls, NearTheElbowSingularityLambdaRisesAndSpeedsStayBounded) {
  const ivpf::Parameters p;
  Twist xdot;
  xdot << 0.0, 0.0, 0.1, 0.0, 0.0, 0.0;  // push straight along the stretched arm
  double prev_lambda = -1.0;
  double max_speed = 0.0;
  for (double eps_deg : {30.0, 10.0, 3.0, 1.0, 0.3, 0.1, 0.01, 0.0}) {
    JointVector q;
    q << 0.0, 180.0 * kDeg, (180.0 - eps_deg) * kDeg, 0.0, 180.0 * kDeg, 0.0;
    const ivpf::DlsResult r = ivpf::dls_twist(p, tool_jacobian_at(q), xdot);
    CHECK(r.qdot.allFinite());
    CHECK(r.lambda >= prev_lambda);
    prev_lambda = r.lambda;
    max_speed = std::max(max_speed, r.qdot.norm());
    if (r.lambda > 0.0) {
      // DLS bound: |qdot| <= |xdot| / (2 lambda).
      CHECK(r.qdot.norm() <= xdot.norm() / (2.0 * r.lambda) + 1e-12);
    }
  }
  CHECK(prev_lambda > 0.03);  // fully damped at the singularity
  CHECK(max_speed < 5.0);
  // The plain inverse blows up on the same path.
  JointVector q;
  q << 0.0, 180.0 * kDeg, (180.0 - 0.01) * kDeg, 0.0, 180.0 * kDeg, 0.0;
  const JointVector plain = tool_jacobian_at(q).inverse() * xdot;
  CHECK(!plain.allFinite() || plain.norm() > 10.0 * max_speed);
}

TEST(Dls, FarFromSingularitiesItIsThePlainInverse) {
  const ivpf::Parameters p;
  const kinematics::Model model = kinematics::j2n6s200();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int undamped = 0;
  for (int i = 0; i < 2000; ++i) {
    JointVector q;
    for (int k = 0; k < 6; ++k) {
      const auto& l = model.limits[static_cast<std::size_t>(k)];
      q[k] = l.continuous ? 2.0 * std::numbers::pi * u(rng) : l.lower + (l.upper - l.lower) * u(rng);
    }
    const Jacobian j = tool_jacobian_at(q);
    Twist xdot;
    for (int k = 0; k < 6; ++k) {
      xdot[k] = 2.0 * u(rng) - 1.0;
    }
    const ivpf::DlsResult r = ivpf::dls_twist(p, j, xdot);
    if (r.lambda != 0.0) {
      continue;
    }
    ++undamped;
    const JointVector plain = j.inverse() * xdot;
    CHECK((r.qdot - plain).norm() <= 1e-9 * std::max(1.0, plain.norm()));
  }
  CHECK(undamped > 1000);  // most of the workspace is far from singular
}

TEST(Dls, PointSolveOnlyMovesTheJointsBeforeTheLink) {
  const ivpf::Parameters p;
  const kinematics::Model model = kinematics::j2n6s200();
  kinematics::Data data;
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  kinematics::forward_kinematics(model, q, data);
  for (int link = 1; link <= 6; ++link) {
    const kinematics::Vec3 pt = data.frames[static_cast<std::size_t>(link)].translation() +
                                kinematics::Vec3(0.01, 0.02, -0.01);
    Jacobian j;
    kinematics::point_jacobian(data, link, pt, j);
    const Eigen::Vector3d v(0.05, -0.02, 0.03);
    const ivpf::DlsResult r = ivpf::dls_point(p, j, link, v);
    CHECK(r.qdot.allFinite());
    for (int k = link; k < 6; ++k) {
      DOUBLES_EQUAL(0.0, r.qdot[k], 0.0);
    }
    // Least squares: the achieved point velocity is the projection of v on the reachable space
    // (up to damping), so it never points against v.
    const Eigen::Vector3d achieved = j.topRows<3>() * r.qdot;
    CHECK(achieved.dot(v) >= 0.0);
    if (link >= 3 && r.lambda == 0.0) {
      CHECK((achieved - v).norm() < 1e-9);
    }
    // And the value itself, from an independent form: the SVD of the link's own columns,
    // qdot = sum_i sigma_i / (sigma_i^2 + lambda^2) v_i u_i^T v (eq. (24) in singular values).
    const Eigen::MatrixXd jl = j.topRows<3>().leftCols(link);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jl, Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::VectorXd expect = Eigen::VectorXd::Zero(link);
    for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i) {
      const double sg = svd.singularValues()[i];
      if (sg < 1e-12) continue;
      expect += sg / (sg * sg + r.lambda * r.lambda) * svd.matrixV().col(i) * svd.matrixU().col(i).dot(v);
    }
    CHECK_TEXT((r.qdot.head(link) - expect).norm() <= 1e-9 * std::max(1.0, expect.norm()),
               ("link " + std::to_string(link)).c_str());
    CHECK(r.qdot.head(link).norm() > 0.0);
  }
}

TEST(Dls, FixedDampingMatchesTheNormalEquations) {
  JointVector q;
  q << 10 * kDeg, 150 * kDeg, 60 * kDeg, 30 * kDeg, 100 * kDeg, 0.0;
  const Jacobian j = tool_jacobian_at(q);
  Twist xdot;
  xdot << 0.1, 0.0, -0.05, 0.1, 0.2, 0.0;
  const double lambda = 0.05;
  const ivpf::DlsResult r = ivpf::dls_twist_fixed(j, xdot, lambda);
  const Eigen::Matrix<double, 6, 6> a =
      j.transpose() * j + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
  const JointVector expected = a.inverse() * j.transpose() * xdot;
  CHECK((r.qdot - expected).norm() < 1e-10);
}

namespace {
// The point solve as it was written with Eigen expressions before the scalar form
// (damped_least_squares.cpp): J J^T (3 x 3) with an LDLT for links 3..6, the 6 x 6 normal
// equations padded with a unit diagonal for links 1 and 2.
ivpf::DlsResult point_solve_reference(const Jacobian& jac, int link, const Eigen::Vector3d& v,
                                      double lambda_fixed, const ivpf::Parameters* p) {
  const Eigen::Matrix<double, 3, 6> jv = jac.topRows<3>();
  double c = 0.0;
  if (link >= 3) {
    const Eigen::Matrix3d m = jv * jv.transpose();
    c = std::sqrt(std::max(0.0, m.determinant()));
  } else if (link == 2) {
    const Eigen::Matrix2d m = jv.leftCols<2>().transpose() * jv.leftCols<2>();
    c = std::sqrt(std::max(0.0, m.determinant()));
  } else if (link == 1) {
    c = jv.col(0).norm();
  }
  ivpf::DlsResult r;
  r.c = c;
  r.lambda = p != nullptr ? ivpf::damping_factor(p->k_const, p->d_threshold_point, c) : lambda_fixed;
  const double lambda = r.lambda;
  if (link >= 3) {
    Eigen::Matrix3d m = jv * jv.transpose();
    m.diagonal().array() += lambda * lambda;
    r.qdot = jv.transpose() * m.ldlt().solve(v);
  } else {
    Eigen::Matrix<double, 6, 6> a = jv.transpose() * jv;
    a.diagonal().array() += lambda * lambda;
    JointVector rhs = jv.transpose() * v;
    for (int k = link; k < 6; ++k) {
      a.row(k).setZero();
      a.col(k).setZero();
      a(k, k) = 1.0;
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

// The scalar point solve computes what the Eigen expressions computed, in the same order: on
// x86-64 (SSE2, no FMA contraction) to the bit; elsewhere within rounding.
TEST(Dls, PointSolveIsTheFormerEigenSolve) {
  const ivpf::Parameters p;
  const kinematics::Model model = kinematics::j2n6s200();
  kinematics::Data data;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int damped = 0;
  for (int t = 0; t < 20000; ++t) {
    JointVector q;
    for (int i = 0; i < 6; ++i) {
      q[i] = 3.2 * u(rng);
    }
    if (t % 5 == 0) {
      q[2] = std::numbers::pi + 1e-3 * u(rng);  // near the elbow singularity
    }
    kinematics::forward_kinematics(model, q, data);
    const int link = 1 + t % 6;
    const kinematics::Vec3 pt = data.frames[static_cast<std::size_t>(link)].translation() +
                                0.1 * kinematics::Vec3(u(rng), u(rng), u(rng));
    Jacobian j;
    kinematics::point_jacobian(data, link, pt, j);
    if (t % 3 == 0) {
      j *= std::exp(3.0 * u(rng));
    }
    const Eigen::Vector3d v = std::exp(4.0 * u(rng)) * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double lambda = t % 4 == 0 ? 0.0 : 0.1 * std::abs(u(rng));
    for (int fixed = 0; fixed < 2; ++fixed) {
      const ivpf::DlsResult got =
          fixed != 0 ? ivpf::dls_point_fixed(j, link, v, lambda) : ivpf::dls_point(p, j, link, v);
      const ivpf::DlsResult want = point_solve_reference(j, link, v, lambda, fixed != 0 ? nullptr : &p);
      damped += got.lambda > 0.0 ? 1 : 0;
#if defined(__x86_64__) && !defined(__FMA__)
      CHECK(got.c == want.c);
      CHECK(got.lambda == want.lambda);
      CHECK(got.qdot == want.qdot);  // (+0 and -0 compare equal: an on-axis point gives either)
#else
      // With fused multiply-adds (aarch64 contracts by default) the two solves round differently;
      // the difference grows with the condition number of the system solved (J J^T + lambda^2 I,
      // or J^T J for links 1-2), which near the elbow singularity with lambda = 0 is large.
      // c = sqrt(det G), G the Gram matrix: the determinant's cofactor products are as large as
      // the product of G's diagonal while det G can be far smaller (near a singularity, or with J
      // scaled by e^3), so its rounding is bounded by a few ulp of that product, and c's by that
      // over 2c (or its square root when c is as small).
      double gdiag = 1.0;
      for (int k = 0; k < std::min(link, 3); ++k) {
        gdiag *= link >= 3 ? j.row(k).head(link).squaredNorm() : j.topRows<3>().col(k).squaredNorm();
      }
      const double det_tol = 64.0 * std::numeric_limits<double>::epsilon() * gdiag;
      const double c_tol = 1e-13 * std::max(1.0, want.c) + det_tol / (want.c + std::sqrt(det_tol));
      DOUBLES_EQUAL(want.c, got.c, c_tol);
      // lambda of eq. (25) amplifies a rounding of c by |d lambda / dc| = k sec^2(x) / (tan(x) +
      // k)^2, x = d_threshold + c, which near x = pi/2 (d_threshold_point = 1.5628) is about 10.
      double lambda_tol = 1e-13;
      if (fixed == 0) {
        const double x = p.d_threshold_point + std::max(0.0, std::min(want.c, got.c));
        if (x < std::numbers::pi / 2.0) {
          const double tx = std::tan(x);
          lambda_tol += p.k_const * (1.0 + tx * tx) / ((tx + p.k_const) * (tx + p.k_const)) * c_tol;
        }
      }
      DOUBLES_EQUAL(want.lambda, got.lambda, lambda_tol);
      // The solve itself, against the reference with the same lambda (so that the lambda's own
      // rounding above does not count twice).
      const ivpf::DlsResult same = point_solve_reference(j, link, v, got.lambda, nullptr);
      const Eigen::MatrixXd jl = j.topRows<3>().leftCols(link);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jl);
      const double smax = svd.singularValues()(0);
      const double smin = svd.singularValues()(svd.singularValues().size() - 1);
      const double lam2 = got.lambda * got.lambda;
      const double kappa = (smax * smax + lam2) / std::max(smin * smin + lam2, 1e-300);
      CHECK((got.qdot - same.qdot).norm() <= 1e-14 * std::max(1.0, kappa) * std::max(1.0, same.qdot.norm()));
#endif
    }
  }
  CHECK(damped > 1000);
}
