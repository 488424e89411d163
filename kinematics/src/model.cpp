#include "kinematics/model.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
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
LinkBody capsule(const char* name, int link, const Vec3& a, const Vec3& b, double r) {
  return LinkBody{name, link, BodyShape::kCapsule, a, b, r, Mat3::Identity(), Vec3::Zero()};
}

// A box: centre, axes (the columns of `rotation`), half extents.
LinkBody box(const char* name, int link, const Vec3& centre, const Mat3& rotation, const Vec3& half) {
  return LinkBody{name, link, BodyShape::kBox, centre, centre, 0.0, rotation, half};
}

// A rotation given by its rows, as ivpf-fit-bodies prints it.
Mat3 rows(double r00, double r01, double r02, double r10, double r11, double r12, double r20, double r21,
          double r22) {
  Mat3 r;
  r << r00, r01, r02, r10, r11, r12, r20, r21, r22;
  return r;
}

// The coarse hand: one capsule along z6 (through the tool point) holding every corner of the given
// boxes, so it encloses whatever they enclose.
LinkBody enclosing_capsule(const char* name, std::initializer_list<const LinkBody*> boxes) {
  double radius = 0.0;
  double z_lo = 0.0;
  double z_hi = 0.0;
  bool first = true;
  for (const LinkBody* b : boxes) {
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 sign((corner & 1) != 0 ? 1.0 : -1.0, (corner & 2) != 0 ? 1.0 : -1.0, (corner & 4) != 0 ? 1.0 : -1.0);
      const Vec3 p = b->a + b->rotation * sign.cwiseProduct(b->half_extents);
      radius = std::max(radius, std::hypot(p.x(), p.y()));
      z_lo = first ? p.z() : std::min(z_lo, p.z());
      z_hi = first ? p.z() : std::max(z_hi, p.z());
      first = false;
    }
  }
  // The cylinder between the corners' lowest and highest z of that radius holds every corner, so
  // (being convex) every box; the capsule holds the cylinder.
  return capsule(name, 6, Vec3(0.0, 0.0, z_lo), Vec3(0.0, 0.0, z_hi), radius);
}

}  // namespace

Model j2n6s200(HandModel hand, Fingers fingers) noexcept {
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

  // Collision geometry: the bodies ivpf-fit-bodies fitted to Kinova's meshes (kinematics/meshes,
  // its README has the fit and the measures): every point of every link's mesh inside its own
  // link's bodies by >= 2 mm, the fingers over their whole travel (0 .. 1.51 rad) or closed (the
  // fit that follows the opening, placed at 80 deg). Coordinates in the DH link frames, m.
  int n = 0;
  auto add = [&m, &n](const LinkBody& b) { m.bodies[static_cast<std::size_t>(n++)] = b; };
  // Link 0, the base (fixed): from the mounting plane to the top of the base (0.15675 m).
  add(box("base", 0, Vec3(0.0, 0.0, 0.0784), Mat3::Identity(), Vec3(0.0434, 0.0434, 0.0805)));
  // Link 1: the shoulder housing, from the base's top up the joint-1 axis to joint 2.
  add(capsule("shoulder", 1, Vec3(0.0, -0.1197, 0.0), Vec3(0.0, -0.0022, 0.0122), 0.0476));
  // Link 2: the upper arm with the joint-2 and joint-3 housings.
  add(box("upper_arm", 2, Vec3(-0.2067, 0.0, 0.0174), Mat3::Identity(), Vec3(0.2501, 0.0466, 0.0294)));
  // Link 3: the forearm with the joint-3 housing, up to the joint-4 housing.
  add(box("forearm", 3, Vec3(0.0, -0.0001, -0.0813), Mat3::Identity(), Vec3(0.0466, 0.0336, 0.128)));
  // Links 4 and 5: the wrist housings (the same part twice).
  add(capsule("wrist_1", 4, Vec3(0.0, 0.0341, 0.0197), Vec3(0.0, 0.0, -0.0253), 0.0381));
  add(capsule("wrist_2", 5, Vec3(0.0, 0.0341, 0.0197), Vec3(0.0, 0.0, -0.0253), 0.0381));
  // Link 6: in DH frame 6 the tool point (between the fingers) is the origin, +z6 the approach
  // direction, x6 the fingers' spread, the joint-6 actuator at z = -D6.
  const LinkBody palm = box("hand", 6, Vec3(-0.0006, -0.0002, -0.1047),
                            rows(-0.000000003, 0.963881648, -0.266330940, -0.000000002, 0.266330940, 0.963881648,
                                 1.000000000, 0.000000004, 0.000000001),
                            Vec3(0.0672, 0.0556, 0.0361));
  const bool travel = fingers == Fingers::kTravel;
  const LinkBody finger_1 =
      travel ? box("finger_1", 6, Vec3(0.0408, -0.0025, 0.0055),
                   rows(0.646873935, -0.762596952, 0.000000000, -0.000000000, -0.000000000, 1.000000000,
                        -0.762596952, -0.646873935, -0.000000000),
                   Vec3(0.056, 0.0498, 0.0136))
             : box("finger_1", 6, Vec3(0.021868, -0.0025, -0.005185),
                   rows(-0.406965416, -0.000000008, -0.913443568, -0.000000002, 1.000000000, -0.000000009,
                        0.913443568, -0.000000001, -0.406965416),
                   Vec3(0.0497, 0.0136, 0.0153));
  const LinkBody finger_2 =
      travel ? box("finger_2", 6, Vec3(-0.0399, -0.0024, 0.0054),
                   rows(0.662166898, -0.749356188, 0.000549810, 0.001332303, 0.000443578, -0.999999014,
                        0.749355206, 0.662166978, 0.001292093),
                   Vec3(0.0561, 0.0498, 0.0136))
             : box("finger_2", 6, Vec3(-0.021791, -0.0025, -0.005185),
                   rows(0.406965416, 0.000000008, 0.913443568, 0.000000002, -1.000000000, 0.000000009,
                        0.913443568, -0.000000001, -0.406965416),
                   Vec3(0.0497, 0.0136, 0.0153));
  if (hand == HandModel::kFine) {
    add(palm);
    add(finger_1);
    add(finger_2);
  } else {
    add(enclosing_capsule("hand", {&palm, &finger_1, &finger_2}));
  }
  m.num_bodies = n;
  // Self pairs: every body of one link against every body of the other, for these link pairs
  // (docs/kinematics.md, "Self pairs": measured over the joint ranges, the other pairs of links are
  // either in contact everywhere, a joint's two sides, or never closer than 14 mm).
  static constexpr std::array<std::array<int, 2>, 10> kSelfLinks = {{
      {0, 2}, {0, 4}, {0, 5}, {0, 6}, {1, 4}, {1, 5}, {1, 6}, {2, 4}, {2, 5}, {2, 6}}};
  m.num_self_pairs = 0;
  for (const auto& links : kSelfLinks) {
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (m.bodies[static_cast<std::size_t>(a)].link != links[0] ||
            m.bodies[static_cast<std::size_t>(b)].link != links[1] || m.num_self_pairs >= kMaxSelfPairs) {
          continue;
        }
        m.self_pairs[static_cast<std::size_t>(m.num_self_pairs++)] = {a, b};
      }
    }
  }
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
