// Geometric Jacobians against central finite differences of forward kinematics.
#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "link_points.hpp"
#include "random_config.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;
using namespace kinematics::test;

namespace {

constexpr int kSamples = 300;  // x 6 links x 4-6 points x 12 FK evaluations (slow under ASan)
constexpr double kStep = 1e-6;   // rad; central differences: O(h^2) truncation, ~1e-10 rounding
constexpr double kFdTol = 1e-7;

// Column j: linear part = (p(q + h e_j) - p(q - h e_j)) / 2h for the point p fixed in `frame`;
// angular part = log(R(q + h e_j) R(q - h e_j)^T) / 2h (Eigen's AngleAxis as the log map).
Jacobian fd_jacobian(const Model& model, const JointVector& q, int frame, const Vec3& p_local) {
  Jacobian jac;
  Data plus;
  Data minus;
  for (int j = 0; j < kDof; ++j) {
    JointVector qp = q;
    JointVector qm = q;
    qp[j] += kStep;
    qm[j] -= kStep;
    forward_kinematics(model, qp, plus);
    forward_kinematics(model, qm, minus);
    const Iso3& tp = plus.frames[static_cast<std::size_t>(frame)];
    const Iso3& tm = minus.frames[static_cast<std::size_t>(frame)];
    jac.col(j).head<3>() = (tp * p_local - tm * p_local) / (2.0 * kStep);
    const Eigen::AngleAxisd log(Mat3(tp.linear() * tm.linear().transpose()));
    jac.col(j).tail<3>() = log.axis() * log.angle() / (2.0 * kStep);
  }
  return jac;
}

}  // namespace

TEST_GROUP(JacobianFd) {
  Model model = j2n6s200();
};

// Given random configurations, when the Jacobian of points on each link 1..6 is computed, then it
// matches central differences of FK, and the columns of joints beyond the link are exactly zero.
TEST(JacobianFd, LinkPointsMatchCentralDifferences) {
  RandomConfigs gen(model, 11);
  Data data;
  Jacobian jac;
  double max_err = 0.0;
  std::array<std::vector<Vec3>, kDof> points;
  for (int link = 1; link <= kDof; ++link) {
    points[static_cast<std::size_t>(link - 1)] = link_points_local(model, link);
  }
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, data);
    for (int link = 1; link <= kDof; ++link) {
      const Iso3& frame = data.frames[static_cast<std::size_t>(link)];
      for (const Vec3& p_local : points[static_cast<std::size_t>(link - 1)]) {
        point_jacobian(data, link, frame * p_local, jac);
        const Jacobian fd = fd_jacobian(model, q, link, p_local);
        max_err = std::max(max_err, (jac - fd).cwiseAbs().maxCoeff());
        for (int j = link; j < kDof; ++j) {
          CHECK_TRUE(jac.col(j).isZero(0.0));
        }
      }
    }
  }
  std::printf("\n  link-point Jacobians vs central differences: max entry error %.3e\n", max_err);
  CHECK_TRUE(max_err < kFdTol);
}

// Given random configurations, the tool Jacobian matches central differences of the tool frame.
TEST(JacobianFd, ToolMatchesCentralDifferences) {
  RandomConfigs gen(model, 12);
  Data data;
  Jacobian jac;
  double max_err = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, data);
    tool_jacobian(data, jac);
    const Jacobian fd = fd_jacobian(model, q, kToolFrame, Vec3::Zero());
    max_err = std::max(max_err, (jac - fd).cwiseAbs().maxCoeff());
  }
  std::printf("\n  tool Jacobian vs central differences: max entry error %.3e\n", max_err);
  CHECK_TRUE(max_err < kFdTol);
}

// Given a link index out of range, point_jacobian clamps it: below 1 gives the zero matrix.
TEST(JacobianFd, OutOfRangeLinkIsClamped) {
  Data data;
  forward_kinematics(model, JointVector::Constant(3.0), data);
  Jacobian jac = Jacobian::Constant(1.0);
  point_jacobian(data, 0, Vec3(0.1, 0.2, 0.3), jac);
  CHECK_TRUE(jac.isZero(0.0));
  Jacobian j6;
  Jacobian j9;
  point_jacobian(data, 6, Vec3(0.1, 0.2, 0.3), j6);
  point_jacobian(data, 9, Vec3(0.1, 0.2, 0.3), j9);
  CHECK_TRUE(j6.isApprox(j9, 0.0));
}
