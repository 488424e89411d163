// Forward kinematics of the DH model against the independent URDF chain, evaluated by orocos-KDL.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <kdl/chainfksolverpos_recursive.hpp>

#include "kinematics/forward_kinematics.hpp"
#include "random_config.hpp"
#include "urdf_chain.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;
using namespace kinematics::test;

namespace {

constexpr int kSamples = 10000;
constexpr double kPositionTol = 1e-4;     // m: the xacro rounds 0.0741 * (sin 30, cos 30)
constexpr double kOrientationTol = 1e-9;  // the two chains agree in orientation exactly

double distance_to_line(const Vec3& p, const Vec3& point_on_line, const Vec3& unit_dir) {
  const Vec3 r = p - point_on_line;
  return (r - r.dot(unit_dir) * unit_dir).norm();
}

}  // namespace

TEST_GROUP(FkVsKdl) {
  Model model = j2n6s200();
};

// Given 10,000 seeded configurations within the limits, when both chains are evaluated, then the
// DH tool frame (DH frame 6) and the URDF end_effector frame agree: position within 0.1 mm,
// rotation matrix entries within 1e-9.
TEST(FkVsKdl, ToolFrameMatchesUrdfEndEffector) {
  const KDL::Chain chain = make_urdf_chain();
  CHECK_EQUAL(kUrdfSegments, chain.getNrOfSegments());
  CHECK_EQUAL(6U, chain.getNrOfJoints());
  KDL::ChainFkSolverPos_recursive fk(chain);
  RandomConfigs gen(model);
  Data data;
  double max_pos = 0.0;
  double max_rot = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, data);
    KDL::Frame ee;
    CHECK_EQUAL(0, fk.JntToCart(to_kdl(q), ee));
    const double pos = (tool_pose(data).translation() - to_eigen(ee.p)).norm();
    const double rot = (tool_pose(data).linear() - to_eigen(ee.M)).cwiseAbs().maxCoeff();
    max_pos = std::max(max_pos, pos);
    max_rot = std::max(max_rot, rot);
    // DH frame 6 is the tool frame.
    CHECK_TRUE(data.frames[kDof].isApprox(tool_pose(data), 0.0));
  }
  std::printf("\n  FK vs KDL over %d configurations: max position error %.3e m, max rotation "
              "entry error %.3e\n",
              kSamples, max_pos, max_rot);
  CHECK_TRUE(max_pos < kPositionTol);
  CHECK_TRUE(max_rot < kOrientationTol);
}

// Given the same configurations, the frames that can honestly be compared agree:
//  - DH frame 0 is the URDF base frame (identity);
//  - joint j turns about the same line in both chains: the URDF joint frame's z (its origin is the
//    actuator, not the DH origin) equals the DH axis (z_{j-1} times the angle mapping's sign), and
//    the DH origins o_{j-1} (and o_j when a_j = 0) lie on that line;
//  - link j's rotation in the URDF differs from DH frame j's by a constant rotation (both are
//    fixed to the same body).
TEST(FkVsKdl, JointAxesAndIntermediateFramesAgree) {
  const KDL::Chain chain = make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  RandomConfigs gen(model, 7);
  Data data;
  std::vector<KDL::Frame> frames(kUrdfSegments);
  std::array<Mat3, kDof> link_offset{};  // R_dh(j)^T R_urdf(link j), from the first sample
  double max_dir = 0.0;
  double max_line = 0.0;
  double max_link_rot = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, data);
    CHECK_EQUAL(0, fk.JntToCart(to_kdl(q), frames));
    // frames[k] is the pose after k + 1 segments.
    const KDL::Frame& base = frames[0];
    CHECK_TRUE((to_eigen(base.M) - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-15);
    CHECK_TRUE(to_eigen(base.p).norm() < 1e-15);
    CHECK_TRUE(data.frames[0].isApprox(Iso3::Identity(), 0.0));
    for (int j = 1; j <= kDof; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const KDL::Frame& joint = frames[static_cast<std::size_t>(urdf_joint_origin_segments(j) - 1)];
      const Vec3 axis_u = to_eigen(joint.M.UnitZ());
      const Vec3 point_u = to_eigen(joint.p);
      max_dir = std::max(max_dir, (axis_u - data.axis_world[ju - 1]).norm());
      max_line = std::max(max_line, distance_to_line(data.frames[ju - 1].translation(), point_u, axis_u));
      if (model.dh[ju - 1].a == 0.0) {
        max_line = std::max(max_line, distance_to_line(data.frames[ju].translation(), point_u, axis_u));
      }
      const KDL::Frame& link = frames[static_cast<std::size_t>(urdf_link_segments(j) - 1)];
      const Mat3 offset = data.frames[ju].linear().transpose() * to_eigen(link.M);
      if (s == 0) {
        link_offset[ju - 1] = offset;
      }
      max_link_rot = std::max(max_link_rot, (offset - link_offset[ju - 1]).cwiseAbs().maxCoeff());
    }
  }
  std::printf("\n  joint axes vs KDL: max direction error %.3e, max distance of DH origins from the "
              "URDF axis lines %.3e m, max drift of link rotation offsets %.3e\n",
              max_dir, max_line, max_link_rot);
  CHECK_TRUE(max_dir < kOrientationTol);
  CHECK_TRUE(max_line < kPositionTol);
  CHECK_TRUE(max_link_rot < kOrientationTol);
}
