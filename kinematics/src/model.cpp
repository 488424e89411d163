#include "kinematics/model.hpp"

#include <cmath>
#include <numbers>

namespace kinematics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double deg(double d) { return d * kPi / 180.0; }

// Lengths (m), Kinova's DH for the JACO2 6-DOF non-spherical wrist (docs/kinematics.md).
constexpr double kD1 = 0.2755;
constexpr double kD2 = 0.41;
constexpr double kD3 = 0.2073;
constexpr double kD4 = 0.0741;
constexpr double kD5 = 0.0741;
constexpr double kD6 = 0.160;
constexpr double kE2 = 0.0098;
constexpr double kBaseTop = 0.15675;  // top of the base, where link 1 starts (URDF joint 1)

// Origin of DH frame i-1 expressed in DH frame i: A_i^-1 * 0 = (-a, -d sin(alpha), -d cos(alpha)),
// independent of theta.
Vec3 previous_origin_in(const DhRow& row) {
  return {-row.a, -row.d * std::sin(row.alpha), -row.d * std::cos(row.alpha)};
}

// A point given in DH frame i-1 that lies on joint i's axis (z_{i-1}), expressed in frame i.
Vec3 axis_point_in(const DhRow& row, double z_prev) {
  const Vec3 o = previous_origin_in(row);
  const Vec3 z_prev_axis(0.0, std::sin(row.alpha), std::cos(row.alpha));  // Rx(-alpha) * e_z
  return o + z_prev * z_prev_axis;
}

LinkBody capsule(const char* name, int link, const Vec3& a, const Vec3& b, double r) {
  return LinkBody{name, link, BodyShape::kCapsule, a, b, r, Mat3::Identity(), Vec3::Zero()};
}

LinkBody box(const char* name, int link, const Vec3& centre, const Vec3& half) {
  return LinkBody{name, link, BodyShape::kBox, centre, centre, 0.0, Mat3::Identity(), half};
}

}  // namespace

Model j2n6s200(HandModel hand) noexcept {
  const double aa = deg(30.0);
  const double sa_s2a = std::sin(aa) / std::sin(2.0 * aa);
  const double d4b = kD3 + sa_s2a * kD4;
  const double d5b = sa_s2a * (kD4 + kD5);
  const double d6b = sa_s2a * kD5 + kD6;

  Model m{};
  m.dh = {{
      {kPi / 2.0, 0.0, kD1, -1.0, 0.0},
      {kPi, kD2, 0.0, 1.0, -kPi / 2.0},
      {kPi / 2.0, 0.0, -kE2, 1.0, kPi / 2.0},
      {2.0 * aa, 0.0, -d4b, 1.0, 0.0},
      {2.0 * aa, 0.0, -d5b, 1.0, -kPi},
      {kPi, 0.0, -d6b, 1.0, kPi / 2.0},
  }};
  m.limits = {{
      {true, 0.0, 0.0, deg(36.0)},
      {false, deg(47.0), deg(313.0), deg(36.0)},
      {false, deg(19.0), deg(341.0), deg(36.0)},
      {true, 0.0, 0.0, deg(48.0)},
      {true, 0.0, 0.0, deg(48.0)},
      {true, 0.0, 0.0, deg(48.0)},
  }};
  m.tool = Iso3::Identity();  // the URDF end_effector frame is DH frame 6
  // Frame 1 is Rz(theta_1) Tz(d_1) Tx(0) Rx(alpha_1): its origin is (0, 0, d_1) for every q1.
  m.shoulder = Vec3(0.0, 0.0, m.dh[0].d);
  // The hand: the joint-6 actuator is D6 behind the tool point, on the approach axis.
  m.hand_length = kD6;

  // Collision geometry (radii from the kinova_description meshes, docs/kinematics.md).
  int n = 0;
  // Link 1: from the top of the base up the joint-1 axis to the shoulder point (0, 0, D1).
  m.bodies[static_cast<std::size_t>(n++)] =
      capsule("shoulder", 1, axis_point_in(m.dh[0], kBaseTop), axis_point_in(m.dh[0], kD1), 0.045);
  // Link 2: upper arm, shoulder point o1 to elbow o2.
  m.bodies[static_cast<std::size_t>(n++)] =
      capsule("upper_arm", 2, previous_origin_in(m.dh[1]), Vec3::Zero(), 0.045);
  // Link 3: forearm, elbow o2 to wrist point o4 = (0, 0, d4) in frame 3.
  m.bodies[static_cast<std::size_t>(n++)] =
      capsule("forearm", 3, previous_origin_in(m.dh[2]), Vec3(0.0, 0.0, m.dh[3].d), 0.045);
  // Link 4: first wrist segment, o4 to o5 = (0, 0, d5) in frame 4.
  m.bodies[static_cast<std::size_t>(n++)] =
      capsule("wrist_1", 4, Vec3::Zero(), Vec3(0.0, 0.0, m.dh[4].d), 0.035);
  // Link 5: second wrist segment, o5 to the joint-6 actuator, sa/s2a * D5 down -z5.
  m.bodies[static_cast<std::size_t>(n++)] =
      capsule("wrist_2", 5, Vec3::Zero(), Vec3(0.0, 0.0, -sa_s2a * kD5), 0.035);
  // Link 6: the hand. In DH frame 6 the joint-6 actuator is at z = -D6 and the tool point (between
  // the fingers) at the origin; +z6 is the approach direction, x6 the fingers' spread.
  if (hand == HandModel::kFine) {
    // Palm: 0.115 m from the joint-6 actuator to the finger bases, +-0.0543 x +-0.0315 m.
    m.bodies[static_cast<std::size_t>(n++)] =
        box("palm", 6, Vec3(0.0, 0.0, -kD6 + 0.0575), Vec3(0.0543, 0.0315, 0.0575));
    // Fingers: bases at the URDF's (-0.0025, +-0.03095, -0.11482) in link_6, which is
    // (+-0.03095, -0.0025, 0.11482 - D6) in DH frame 6; closing towards the tool point.
    const double finger_z = 0.11482 - kD6;
    m.bodies[static_cast<std::size_t>(n++)] = capsule(
        "finger_1", 6, Vec3(0.03095, -0.0025, finger_z), Vec3(0.012, -0.0025, 0.035), 0.010);
    m.bodies[static_cast<std::size_t>(n++)] = capsule(
        "finger_2", 6, Vec3(-0.03095, -0.0025, finger_z), Vec3(-0.012, -0.0025, 0.035), 0.010);
  } else {
    m.bodies[static_cast<std::size_t>(n++)] =
        capsule("hand", 6, Vec3(0.0, 0.0, -kD6), Vec3(0.0, 0.0, 0.04), 0.06);
  }
  m.num_bodies = n;
  return m;
}

double wrap_angle(double a) noexcept {
  const double two_pi = 2.0 * kPi;
  double w = std::fmod(a + kPi, two_pi);
  if (w < 0.0) {
    w += two_pi;
  }
  return w == 0.0 ? kPi : w - kPi;
}

bool within_limits(const Model& model, const JointVector& q, double margin) noexcept {
  for (int i = 0; i < kDof; ++i) {
    const auto& lim = model.limits[static_cast<std::size_t>(i)];
    if (!std::isfinite(q[i])) {
      return false;
    }
    if (!lim.continuous && (q[i] < lim.lower + margin || q[i] > lim.upper - margin)) {
      return false;
    }
  }
  return true;
}

}  // namespace kinematics
