#pragma once
// The J2N6S200 as kinova_description builds it (j2n6s200.xacro with kinova_common.xacro and
// kinova_finger_set.xacro, kinova-ros @ 924781d): every URDF link frame, where Kinova's meshes are
// given, at a configuration q and a finger opening. An oracle independent of the DH model; and the
// fixed transforms that carry each mesh into the DH link frame the collision bodies live in.
#include <array>
#include <string>

#include "kinematics/types.hpp"

namespace kinematics::meshes {

// URDF links that carry a mesh.
enum class UrdfLink : int {
  kBase = 0,  // link_base (= the root, = DH frame 0)
  k1, k2, k3, k4, k5, k6,
  kFinger1,     // link_finger_1 (proximal phalanx), turned by joint_finger_1
  kFingerTip1,  // link_finger_tip_1 (distal phalanx)
  kFinger2,
  kFingerTip2,
};
inline constexpr int kNumUrdfLinks = 11;

// The finger joint's travel in the xacro (0 = open, upper = 1.51 rad) and the driver's "closed"
// (6800 position units * 80 / 6800 deg = 80 deg, kinova_driver/src/kinova_arm.cpp).
inline constexpr double kFingerOpen = 0.0;
inline constexpr double kFingerMax = 1.51;
inline constexpr double kFingerDriverClosed = 80.0 * 3.14159265358979323846 / 180.0;

// URDF origin(xyz, rpy): Tr(xyz) * Rz(yaw) Ry(pitch) Rx(roll) (fixed-axis roll-pitch-yaw).
Iso3 urdf_origin(double x, double y, double z, double roll, double pitch, double yaw);

// Poses of every URDF link in the base (root) frame. finger[i] is joint_finger_{i+1}
// (0 .. kFingerMax). The distal joints (joint_finger_tip_*, revolute 0..2 in the xacro) are not
// actuated: kinova_driver publishes them as 0, and so are they here.
struct UrdfPoses {
  std::array<Iso3, kNumUrdfLinks> link;
  const Iso3& operator[](UrdfLink l) const { return link[static_cast<std::size_t>(l)]; }
};
UrdfPoses urdf_poses(const JointVector& q, const std::array<double, 2>& finger);

// The DH link (kinematics::Model bodies' `link`, 0 = base .. 6) that a URDF link belongs to
// (fingers: 6, the hand).
int dh_link_of(UrdfLink l);

// The fixed transform X_k with URDF frame link_k = DH frame k * X_k (k = 0..6), computed as
// (DH frame k)^-1 * link_k at q = 0. The rotation is exact for every q; the translation holds to
// < 1e-4 m (the xacro's roundings; tests/kinematics/meshes checks both at random q). Its value
// (rows of R | t, metres):
//   X_0 = identity                      (link_base is the base frame)
//   X_1 = [-1 0 0; 0 0 -1; 0 -1 0]     | (0, -0.11875, 0)     link_1 sits at the top of the base
//   X_2 = [0 -1 0; -1 0 0; 0 0 -1]     | (-0.41, 0, 0.0016)   link_2 at the shoulder (o1), the
//                                                             xacro's 1.6 mm offset along z2
//   X_3 = [1 0 0; 0 0 1; 0 -1 0]       | (0, 0.0114, 0)       link_3 at the elbow, 11.4 mm along y3
//   X_4 = [-1 0 0; 0 -.5 .866; 0 .866 .5] | (0, 0.03705, 0.02139)  link_4: joint-5 origin, while
//   X_5 = [-1 0 0; 0 -.5 .866; 0 .866 .5] | (0, 0.03707, 0.02142)  DH frames 4, 5 sit where the
//                                                             wrist axes cross (o4, o5)
//   X_6 = [0 1 0; 1 0 0; 0 0 -1]       | (0, 0, -0.16)        link_6 = joint-6 actuator, D6
//                                                             behind the tool point
Iso3 urdf_link_in_dh(int dh_link);

// A finger link's pose in DH frame 6 at a finger opening.
Iso3 finger_in_dh6(UrdfLink finger_link, double opening);

// One mesh file of the arm and the URDF link it is drawn on.
struct MeshPart {
  const char* file;  // in the meshes folder
  UrdfLink link;
};
inline constexpr std::array<MeshPart, 17> kMeshParts = {{
    {"base.STL", UrdfLink::kBase},
    {"shoulder.STL", UrdfLink::k1},          {"ring_big.STL", UrdfLink::k1},
    {"arm.STL", UrdfLink::k2},               {"ring_big.STL", UrdfLink::k2},
    {"forearm.STL", UrdfLink::k3},           {"ring_big.STL", UrdfLink::k3},
    {"wrist.STL", UrdfLink::k4},             {"ring_small.STL", UrdfLink::k4},
    {"wrist.STL", UrdfLink::k5},             {"ring_small.STL", UrdfLink::k5},
    {"hand_2finger.STL", UrdfLink::k6},      {"ring_small.STL", UrdfLink::k6},
    {"finger_proximal.STL", UrdfLink::kFinger1},
    {"finger_distal.STL", UrdfLink::kFingerTip1},
    {"finger_proximal.STL", UrdfLink::kFinger2},
    {"finger_distal.STL", UrdfLink::kFingerTip2},
}};

}  // namespace kinematics::meshes
