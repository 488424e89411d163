// Geometric Jacobians against KDL's ChainJntToJacSolver on the URDF chain.
//
// Conventions: KDL joint value = Kinova angle (URDF), so the columns need no sign change; KDL's
// Jacobian for segment count n is expressed in the base frame with the reference point at the tip
// of segment n (the URDF link frame's origin), rows [v; w] like ours. Jacobian::changeRefPoint moves
// it to the point under test.
#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>

#include "kinematics/forward_kinematics.hpp"
#include "link_points.hpp"
#include "random_config.hpp"
#include "urdf_chain.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;
using namespace kinematics::test;

namespace {

constexpr int kSamples = 10000;
// Linear rows: the chains' axis lines differ by up to ~6e-5 m (the xacro's rounding), so
// |z x (p - o)| differs by as much; angular rows are the joint axes, equal to rounding.
constexpr double kLinearTol = 1e-4;
constexpr double kAngularTol = 1e-9;

}  // namespace

TEST_GROUP(JacobianVsKdl) {
  Model model = j2n6s200();
};

// Given random configurations, when the Jacobian of points on each link is computed by both, then
// they agree (KDL's moved to the same base point), including the zero columns beyond the link.
TEST(JacobianVsKdl, LinkPoints) {
  const KDL::Chain chain = make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::Jacobian kdl_jac(kDof);
  RandomConfigs gen(model, 21);
  Data data;
  Jacobian ours;
  double max_lin = 0.0;
  double max_ang = 0.0;
  std::array<std::vector<Vec3>, kDof> points;
  for (int link = 1; link <= kDof; ++link) {
    points[static_cast<std::size_t>(link - 1)] = link_points_local(model, link);
  }
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    const KDL::JntArray kq = to_kdl(q);
    forward_kinematics(model, q, data);
    for (int link = 1; link <= kDof; ++link) {
      const int segments = urdf_link_segments(link);
      KDL::Frame tip;
      CHECK_EQUAL(0, fk.JntToCart(kq, tip, segments));
      CHECK_EQUAL(0, jac_solver.JntToJac(kq, kdl_jac, segments));
      const Iso3& frame = data.frames[static_cast<std::size_t>(link)];
      for (const Vec3& p_local : points[static_cast<std::size_t>(link - 1)]) {
        const Vec3 p = frame * p_local;
        point_jacobian(data, link, p, ours);
        KDL::Jacobian moved(kDof);
        const Vec3 d = p - to_eigen(tip.p);
        CHECK_TRUE(KDL::changeRefPoint(kdl_jac, KDL::Vector(d.x(), d.y(), d.z()), moved));
        const Jacobian theirs = moved.data;
        max_lin = std::max(max_lin, (ours.topRows<3>() - theirs.topRows<3>()).cwiseAbs().maxCoeff());
        max_ang = std::max(max_ang, (ours.bottomRows<3>() - theirs.bottomRows<3>()).cwiseAbs().maxCoeff());
        for (int j = link; j < kDof; ++j) {
          CHECK_TRUE(theirs.col(j).isZero(0.0));
        }
      }
    }
  }
  std::printf("\n  link-point Jacobians vs KDL: max linear entry error %.3e, max angular %.3e\n",
              max_lin, max_ang);
  CHECK_TRUE(max_lin < kLinearTol);
  CHECK_TRUE(max_ang < kAngularTol);
}

// Given random configurations, our tool Jacobian (at DH frame 6's origin) and KDL's for the whole
// chain (at the URDF end_effector origin, each at its own chain's point) agree.
TEST(JacobianVsKdl, Tool) {
  const KDL::Chain chain = make_urdf_chain();
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::Jacobian kdl_jac(kDof);
  RandomConfigs gen(model, 22);
  Data data;
  Jacobian ours;
  double max_lin = 0.0;
  double max_ang = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, data);
    tool_jacobian(data, ours);
    CHECK_EQUAL(0, jac_solver.JntToJac(to_kdl(q), kdl_jac));
    const Jacobian theirs = kdl_jac.data;
    max_lin = std::max(max_lin, (ours.topRows<3>() - theirs.topRows<3>()).cwiseAbs().maxCoeff());
    max_ang = std::max(max_ang, (ours.bottomRows<3>() - theirs.bottomRows<3>()).cwiseAbs().maxCoeff());
  }
  std::printf("\n  tool Jacobian vs KDL: max linear entry error %.3e, max angular %.3e\n", max_lin,
              max_ang);
  CHECK_TRUE(max_lin < kLinearTol);
  CHECK_TRUE(max_ang < kAngularTol);
}
