#pragma once
// Test oracle: the J2N6S200 as an orocos-KDL chain built from the URDF joint origins
// (kinova_description/urdf/j2n6s200.xacro, table in docs/kinematics.md), independent of the DH
// model under test. Each URDF joint is a fixed KDL segment carrying origin(xyz, rpy), followed by
// a segment with a RotZ joint and no offset, so every URDF frame is reachable by segment count:
//
//   segments 1        base (fixed, identity)
//   segments 2j       joint j's origin frame, before its rotation (j = 1..6)
//   segments 2j + 1   link j's frame (after Rz(q_j))
//   segments 14       end_effector frame (fixed origin after joint 6)
//
// KDL joint value = URDF joint value = Kinova API angle (radians), per the reference.
#include <array>
#include <numbers>

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "kinematics/types.hpp"

namespace kinematics::test {

inline constexpr unsigned kUrdfSegments = 14;
inline constexpr int urdf_joint_origin_segments(int joint) { return 2 * joint; }
inline constexpr int urdf_link_segments(int link) { return 2 * link + 1; }

struct UrdfOrigin {
  double x, y, z, roll, pitch, yaw;
};

// The table of the reference, row by row: base, joints 1..6, end_effector.
inline std::array<UrdfOrigin, 8> urdf_origins() {
  constexpr double pi = std::numbers::pi;
  return {{
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {0.0, 0.0, 0.15675, 0.0, pi, 0.0},
      {0.0, 0.0016, -0.11875, -pi / 2.0, 0.0, pi},
      {0.0, -0.410, 0.0, 0.0, pi, 0.0},
      {0.0, 0.2073, -0.0114, -pi / 2.0, 0.0, pi},
      {0.0, -0.03703, -0.06414, pi / 3.0, 0.0, pi},
      {0.0, -0.03703, -0.06414, pi / 3.0, 0.0, pi},
      {0.0, 0.0, -0.1600, pi, 0.0, pi / 2.0},
  }};
}

inline KDL::Chain make_urdf_chain() {
  KDL::Chain chain;
  const auto origins = urdf_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const UrdfOrigin& o = origins[i];
    // URDF rpy is fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), which is KDL's RPY.
    chain.addSegment(KDL::Segment(
        KDL::Joint(KDL::Joint::None),
        KDL::Frame(KDL::Rotation::RPY(o.roll, o.pitch, o.yaw), KDL::Vector(o.x, o.y, o.z))));
    if (i >= 1 && i <= 6) {
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity()));
    }
  }
  return chain;
}

// Finger bases of the 2-finger hand in link_6 (kinova_finger_set.xacro): (-0.0025, +-0.03095, -0.11482).
inline Vec3 urdf_finger_base_in_link6(int finger) {
  return {-0.0025, finger == 1 ? 0.03095 : -0.03095, -0.11482};
}

inline Vec3 to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

inline Mat3 to_eigen(const KDL::Rotation& r) {
  Mat3 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m(i, j) = r(i, j);
    }
  }
  return m;
}

inline KDL::JntArray to_kdl(const JointVector& q) {
  KDL::JntArray j(kDof);
  for (int i = 0; i < kDof; ++i) {
    j(static_cast<unsigned>(i)) = q[i];
  }
  return j;
}

}  // namespace kinematics::test
