#pragma once
// The Kinova JACO2 6-DOF (J2N6S200) model: classic DH constants with the Kinova angle mapping,
// the tool frame, joint limits and the collision geometry of every link. Constants only; the
// per-cycle scratch lives in kinematics::Data (data.hpp).
#include <array>

#include "kinematics/types.hpp"

namespace kinematics {

// One row of the classic DH table: T_i = Rz(theta) * Tz(d) * Tx(a) * Rx(alpha), with
// theta = sign * q_i + offset mapping the actuator angle q_i (Kinova API angle, radians).
struct DhRow {
  double alpha;
  double a;
  double d;
  double theta_sign;
  double theta_offset;
};

struct JointLimit {
  bool continuous;   // true: no position limit
  double lower;      // rad (ignored when continuous)
  double upper;      // rad
  double max_speed;  // rad/s
};

// Collision geometry rigidly attached to link `link` (0: the base, fixed; 1..6: the body moved by
// joints 1..link).
// Capsule: segment a-b (in the link's DH frame) swept by `radius`. Box: centre `a`, axes given by
// the columns of `rotation`, half extents `half_extents` (all in the link's DH frame).
enum class BodyShape { kCapsule, kBox };

struct LinkBody {
  const char* name;
  int link;
  BodyShape shape;
  Vec3 a;
  Vec3 b;
  double radius;
  Mat3 rotation;
  Vec3 half_extents;
};

inline constexpr int kMaxBodies = 10;

// Two bodies (indices into Model::bodies, a < b) that can meet: the pairs the self-collision checks
// and dampers cover. Left out: bodies on one link, and pairs in contact wherever the joints are
// (a joint's two sides; docs/kinematics.md lists them and tests/kinematics checks the rule).
struct SelfPair {
  int a;
  int b;
};
inline constexpr int kMaxSelfPairs = 24;

struct Model {
  std::array<DhRow, kDof> dh;
  std::array<JointLimit, kDof> limits;
  Iso3 tool;  // tool (end-effector) frame relative to DH frame 6
  std::array<LinkBody, kMaxBodies> bodies;
  int num_bodies;
  std::array<SelfPair, kMaxSelfPairs> self_pairs;
  int num_self_pairs;
  // Points and lengths the controller takes from the arm (docs/kinematics.md):
  Vec3 shoulder;       // the shoulder point, origin of DH frame 1 on joint 2's axis: (0, 0, D1) in
                       // the base frame whatever q1 (the tangent points' reach is measured from it)
  double hand_length;  // tool point to the joint-6 actuator along -z6 (D6): where the angular
                       // attraction's direction B starts (docs/ivpf.md, eq. 11)
};

// The J2N6S200 as published (see docs/kinematics.md for every number and its source), with the
// collision bodies fitted to Kinova's meshes (kinematics/meshes).
// `hand` chooses the hand geometry: kFine is the palm's box and one box per finger; kCoarse one
// capsule holding those three boxes. `fingers` what the finger bodies hold: kTravel every opening
// of the finger's travel (0 .. 1.51 rad: no finger position needed, the default), kClosed the
// fingers closed (the driver's closed state, 80 deg, with nothing between them): a declaration
// that nothing opens the gripper while the controller runs, which leaves the hand 117 mm narrower
// across the fingers' spread (docs/kinematics.md).
enum class HandModel { kFine, kCoarse };
enum class Fingers { kTravel, kClosed };
Model j2n6s200(HandModel hand = HandModel::kFine, Fingers fingers = Fingers::kTravel) noexcept;

// Wrap an angle to (-pi, pi].
double wrap_angle(double a) noexcept;

// True when q is inside every position limit (continuous joints always are) and finite.
bool within_limits(const Model& model, const JointVector& q, double margin = 0.0) noexcept;

}  // namespace kinematics
