#include "kinematics/meshes/urdf.hpp"

#include <numbers>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/model.hpp"

namespace kinematics::meshes {
namespace {

constexpr double kPi = std::numbers::pi;

struct Origin {
  double x, y, z, roll, pitch, yaw;
};

// j2n6s200.xacro @ 924781d: joint_1 .. joint_6 (joint_base is the identity), then
// joint_end_effector (fixed).
constexpr std::array<Origin, 6> kJointOrigins = {{
    {0.0, 0.0, 0.15675, 0.0, kPi, 0.0},
    {0.0, 0.0016, -0.11875, -kPi / 2.0, 0.0, kPi},
    {0.0, -0.410, 0.0, 0.0, kPi, 0.0},
    {0.0, 0.2073, -0.0114, -kPi / 2.0, 0.0, kPi},
    {0.0, -0.03703, -0.06414, kPi / 3.0, 0.0, kPi},
    {0.0, -0.03703, -0.06414, kPi / 3.0, 0.0, kPi},
}};
constexpr Origin kEndEffector{0.0, 0.0, -0.1600, kPi, 0.0, kPi / 2.0};

// kinova_finger_set.xacro, kinova_2fingers: joint_finger_1 and _2 on link_6 (axis z). The rpy's
// roll is written -1.570796327 and the 52.8 deg pitch .649262481663582 in the file: kept as written.
constexpr std::array<Origin, 2> kFingerOrigins = {{
    {-0.0025, 0.03095, -0.11482, -1.570796327, 0.649262481663582, 1.57079632679490},
    {-0.0025, -0.03095, -0.11482, -1.570796327, 0.649262481663582, -1.57079632679490},
}};
// kinova_common.xacro, kinova_finger: joint_finger_tip_* origin in the proximal phalanx's frame.
constexpr Origin kFingerTip{0.044, -0.003, 0.0, 0.0, 0.0, 0.0};

Iso3 make(const Origin& o) { return urdf_origin(o.x, o.y, o.z, o.roll, o.pitch, o.yaw); }

Iso3 rot_z(double a) {
  Iso3 t = Iso3::Identity();
  t.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  return t;
}

}  // namespace

Iso3 urdf_origin(double x, double y, double z, double roll, double pitch, double yaw) {
  Iso3 t = Iso3::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                Eigen::AngleAxisd(roll, Vec3::UnitX()))
                   .toRotationMatrix();
  t.translation() = Vec3(x, y, z);
  return t;
}

UrdfPoses urdf_poses(const JointVector& q, const std::array<double, 2>& finger) {
  UrdfPoses p;
  p.link[0] = Iso3::Identity();
  for (std::size_t j = 0; j < kJointOrigins.size(); ++j) {
    p.link[j + 1] = p.link[j] * make(kJointOrigins[j]) * rot_z(q[static_cast<Eigen::Index>(j)]);
  }
  const Iso3& hand = p.link[static_cast<std::size_t>(UrdfLink::k6)];
  for (std::size_t f = 0; f < 2; ++f) {
    const Iso3 proximal = hand * make(kFingerOrigins[f]) * rot_z(finger[f]);
    const Iso3 distal = proximal * make(kFingerTip);  // tip joint at 0 (not actuated)
    const auto base = static_cast<std::size_t>(UrdfLink::kFinger1) + 2 * f;
    p.link[base] = proximal;
    p.link[base + 1] = distal;
  }
  return p;
}

int dh_link_of(UrdfLink l) {
  const int i = static_cast<int>(l);
  return i <= 6 ? i : 6;
}

Iso3 end_effector_in_link6() { return make(kEndEffector); }

Iso3 urdf_link_in_dh(int dh_link) {
  // X_k = (DH frame k)^-1 * (URDF link_k), evaluated at q = 0. The rotation is the same for every q
  // (the joint axes coincide, docs/kinematics.md); the translation differs by the xacro's roundings,
  // < 1e-4 m over the workspace (checked by tests/kinematics/meshes).
  const Model model = j2n6s200();
  Data data;
  const JointVector q = JointVector::Zero();
  forward_kinematics(model, q, data);
  const UrdfPoses u = urdf_poses(q, {0.0, 0.0});
  return data.frames[static_cast<std::size_t>(dh_link)].inverse() * u.link[static_cast<std::size_t>(dh_link)];
}

Iso3 finger_in_dh6(UrdfLink finger_link, double opening) {
  const UrdfPoses u = urdf_poses(JointVector::Zero(), {opening, opening});
  const Iso3& link6 = u[UrdfLink::k6];
  return urdf_link_in_dh(6) * (link6.inverse() * u[finger_link]);
}

}  // namespace kinematics::meshes
