// The arm against itself and its cell (ivpf/world/self.hpp, kinematics::Model::self_pairs):
// - the self-pair table follows its rule over the joint ranges: every pair left out is in contact
//   at every sampled configuration (a joint's two sides) or never within 10 mm (after a local
//   search from the closest samples); no pair in the table is in contact everywhere;
// - the plane distance against geometry::distance to a thick box standing for the half-space;
// - nearest_self against the direct loop; ArmWorld refuses self-colliding configurations and
//   motions through them, and the cell switch works.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "ivpf/world/arm_world.hpp"
#include "ivpf/world/self.hpp"
#include "test_cell.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
using kinematics::Vec3;
namespace geo = ivpf::geometry;
namespace world = ivpf::world;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Under qemu-user (the aarch64 stage) the sampled checks draw a fifth of the configurations.
#ifdef IVPF_EMULATED_TARGET
constexpr int kScale = 5;
#else
constexpr int kScale = 1;
#endif

JointVector random_q(const kinematics::Model& m, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = m.limits[static_cast<std::size_t>(i)];
    const double lo = lim.continuous ? -std::numbers::pi : lim.lower;
    const double hi = lim.continuous ? std::numbers::pi : lim.upper;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

JointVector clamp_limits(const kinematics::Model& m, JointVector q) {
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = m.limits[static_cast<std::size_t>(i)];
    if (!lim.continuous) q[i] = std::clamp(q[i], lim.lower, lim.upper);
  }
  return q;
}

double pair_distance(const kinematics::Model& m, const JointVector& q, int a, int b) {
  const world::ArmBodies bodies = world::bodies_at(m, q);
  return geo::distance(bodies.shape[static_cast<std::size_t>(a)], bodies.shape[static_cast<std::size_t>(b)]).distance;
}

bool in_table(const kinematics::Model& m, int a, int b) {
  for (int i = 0; i < m.num_self_pairs; ++i) {
    const kinematics::SelfPair& p = m.self_pairs[static_cast<std::size_t>(i)];
    if ((p.a == a && p.b == b) || (p.a == b && p.b == a)) return true;
  }
  return false;
}

// Coordinate descent on the pair's distance from q (steps 0.1 rad down to 0.001 rad).
double local_minimum(const kinematics::Model& m, JointVector q, int a, int b) {
  double best = pair_distance(m, q, a, b);
  for (double step = 0.1; step >= 1e-3; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (int j = 0; j < kinematics::kDof; ++j) {
        for (const double s : {step, -step}) {
          JointVector t = q;
          t[j] += s;
          t = clamp_limits(m, t);
          const double d = pair_distance(m, t, a, b);
          if (d < best) {
            best = d;
            q = t;
            improved = true;
          }
        }
      }
    }
  }
  return best;
}

void check_table(kinematics::HandModel hand) {
  const kinematics::Model m = kinematics::j2n6s200(hand);
  std::mt19937_64 rng(0x5E1F);
  constexpr int kSamples = 3000 / kScale;
  std::vector<JointVector> qs;
  for (int k = 0; k < kSamples; ++k) qs.push_back(random_q(m, rng));
  for (int a = 0; a < m.num_bodies; ++a) {
    for (int b = a + 1; b < m.num_bodies; ++b) {
      if (m.bodies[static_cast<std::size_t>(a)].link == m.bodies[static_cast<std::size_t>(b)].link) {
        CHECK_FALSE(in_table(m, a, b));
        continue;
      }
      double lo = kInf;
      double hi = -kInf;
      JointVector arg = qs[0];
      for (const JointVector& q : qs) {
        const double d = pair_distance(m, q, a, b);
        if (d < lo) {
          lo = d;
          arg = q;
        }
        hi = std::max(hi, d);
      }
      if (in_table(m, a, b)) {
        // A checked pair is apart somewhere (else it would be a joint's two sides).
        CHECK_TEXT(hi > 0.0, m.bodies[static_cast<std::size_t>(a)].name);
      } else if (hi > 0.0) {
        // Left out and apart somewhere: never within 10 mm, even after a local search.
        const double found = std::min(lo, local_minimum(m, arg, a, b));
        CHECK_TEXT(found > 0.010, m.bodies[static_cast<std::size_t>(b)].name);
      }
    }
  }
}

JointVector home() {
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

}  // namespace

TEST_GROUP(SelfPairs){};

TEST(SelfPairs, TableFollowsItsRuleFineHand) { check_table(kinematics::HandModel::kFine); }
TEST(SelfPairs, CoarseHandKeepsTheFineHandsLinkPairs) {
  // The coarse capsule stands for the fine hand (it encloses it, below): it is checked against the
  // links the fine hand can meet, and only those (it touches the forearm where the hand cannot).
  const kinematics::Model fine = kinematics::j2n6s200(kinematics::HandModel::kFine);
  const kinematics::Model coarse = kinematics::j2n6s200(kinematics::HandModel::kCoarse);
  auto links = [](const kinematics::Model& m) {
    std::vector<std::pair<int, int>> out;
    for (int i = 0; i < m.num_self_pairs; ++i) {
      const kinematics::SelfPair& p = m.self_pairs[static_cast<std::size_t>(i)];
      out.emplace_back(m.bodies[static_cast<std::size_t>(p.a)].link, m.bodies[static_cast<std::size_t>(p.b)].link);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  CHECK(links(fine) == links(coarse));
  LONGS_EQUAL(10, static_cast<long>(links(fine).size()));
}

TEST(SelfPairs, TableSizes) {
  // Links (0,2) (0,4) (0,5) (0,6) (1,4) (1,5) (1,6) (2,4) (2,5) (2,6), three bodies on link 6
  // with the fine hand, one with the coarse.
  LONGS_EQUAL(16, kinematics::j2n6s200(kinematics::HandModel::kFine).num_self_pairs);
  LONGS_EQUAL(10, kinematics::j2n6s200(kinematics::HandModel::kCoarse).num_self_pairs);
}

TEST(SelfPairs, CoarseHandEnclosesTheFineOne) {
  // Every corner of the fine hand's boxes inside the coarse capsule at random configurations.
  const kinematics::Model fine = kinematics::j2n6s200(kinematics::HandModel::kFine);
  const kinematics::Model coarse = kinematics::j2n6s200(kinematics::HandModel::kCoarse);
  const kinematics::LinkBody& cap = coarse.bodies[static_cast<std::size_t>(coarse.num_bodies - 1)];
  CHECK(cap.shape == kinematics::BodyShape::kCapsule);
  for (int b = 0; b < fine.num_bodies; ++b) {
    const kinematics::LinkBody& box = fine.bodies[static_cast<std::size_t>(b)];
    if (box.link != 6) continue;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 s((corner & 1) != 0 ? 1.0 : -1.0, (corner & 2) != 0 ? 1.0 : -1.0, (corner & 4) != 0 ? 1.0 : -1.0);
      const Vec3 p = box.a + box.rotation * s.cwiseProduct(box.half_extents);
      const double t = std::clamp((p - cap.a).dot(cap.b - cap.a) / (cap.b - cap.a).squaredNorm(), 0.0, 1.0);
      CHECK((p - (cap.a + t * (cap.b - cap.a))).norm() <= cap.radius + 1e-12);
    }
  }
}

TEST_GROUP(MountingPlane){};

TEST(MountingPlane, AgainstAThickBox) {
  // The half-space z < z0 as a 200 m x 200 m x 100 m box with its top face at z0: the plane
  // distance of random capsules, boxes and spheres equals GJK's distance to it.
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double z0 = -0.05;
  const geo::Box slab{Vec3(0.0, 0.0, z0 - 50.0), kinematics::Mat3::Identity(), Vec3(100.0, 100.0, 50.0)};
  for (int k = 0; k < 300; ++k) {
    const Vec3 c(0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
    geo::Shape shape;
    switch (k % 3) {
      case 0: shape = geo::Capsule{c, c + 0.2 * Vec3(u(rng), u(rng), u(rng)), 0.01 + 0.05 * std::abs(u(rng))}; break;
      case 1: {
        const kinematics::Mat3 r =
            Eigen::AngleAxisd(3.0 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
        shape = geo::Box{c, r, Vec3(0.01 + 0.1 * std::abs(u(rng)), 0.02, 0.03 + 0.05 * std::abs(u(rng)))};
        break;
      }
      default: shape = geo::Sphere{c, 0.01 + 0.1 * std::abs(u(rng))}; break;
    }
    const geo::DistanceResult mine = world::plane_distance(shape, z0);
    const geo::DistanceResult gjk = geo::distance(shape, slab);
    DOUBLES_EQUAL(gjk.distance, mine.distance, 1e-7);
    DOUBLES_EQUAL(z0, mine.point_b.z(), 0.0);
    DOUBLES_EQUAL(-1.0, mine.normal.z(), 0.0);
    // The witness on the body is its lowest point: on the body's surface, at z0 + distance.
    DOUBLES_EQUAL(z0 + mine.distance, mine.point_a.z(), 1e-12);
  }
}

TEST(MountingPlane, BaseIsNotMeasuredTheOthersAre) {
  // The base's box reaches 2.1 mm below its foot (the fit's margin) but stands on the plane: at
  // home the nearest self or cell distance is positive, and it is not the base against the plane.
  const kinematics::Model m = kinematics::j2n6s200();
  const world::ArmBodies bodies = world::bodies_at(m, home());
  DOUBLES_EQUAL(-0.0021, world::plane_distance(bodies.shape[0], 0.0).distance, 1e-9);
  STRCMP_EQUAL("base", m.bodies[0].name);
  const world::SelfDistance s = world::nearest_self(m, world::Cell{}, bodies);
  CHECK(s.result.distance > 0.0);
  CHECK_FALSE(s.a == 0 && s.b == world::kPlane);
}

TEST_GROUP(NearestSelf){};

TEST(NearestSelf, EqualsTheDirectLoop) {
  const kinematics::Model m = kinematics::j2n6s200();
  std::mt19937_64 rng(4242);
  const world::Cell cell;
  for (int k = 0; k < 1000 / kScale; ++k) {
    const JointVector q = random_q(m, rng);
    const world::ArmBodies bodies = world::bodies_at(m, q);
    double direct = kInf;
    for (int i = 0; i < m.num_self_pairs; ++i) {
      direct = std::min(direct, world::self_pair_distance(m, bodies, i).result.distance);
    }
    for (int b = 0; b < m.num_bodies; ++b) {
      if (m.bodies[static_cast<std::size_t>(b)].link == 0) continue;
      direct = std::min(direct, world::plane_distance(bodies.shape[static_cast<std::size_t>(b)], 0.0).distance);
    }
    DOUBLES_EQUAL(direct, world::nearest_self(m, cell, bodies).result.distance, 0.0);
  }
}

TEST(NearestSelf, ArmWorldRefusesSelfCollisionAndMotionThroughIt) {
  const kinematics::Model m = kinematics::j2n6s200();
  world::ArmWorld w;
  w.set_robot(m);
  std::mt19937_64 rng(99);
  // A configuration in self-collision (drawn) and one well clear of itself and the plane.
  JointVector bad = home();
  JointVector good = home();
  bool found_bad = false;
  for (int k = 0; k < 20000 && !found_bad; ++k) {
    const JointVector q = random_q(m, rng);
    const world::SelfDistance s = world::nearest_self(m, world::Cell{}, world::bodies_at(m, q));
    if (s.result.distance < -0.01 && s.b != world::kPlane) {
      bad = q;
      found_bad = true;
    }
  }
  CHECK_TRUE(found_bad);
  CHECK(w.clearance(good) == kInf);  // no obstacles, clear of itself: +inf
  CHECK(w.last_self().result.distance > world::kSelfMargin);
  CHECK(w.clearance(bad) < 0.0);
  CHECK(w.last_self().result.distance < 0.0);
  CHECK_FALSE(w.motion_valid(good, bad, 0.01));
  // A motion that stays clear: valid; every state checked along it keeps the self margin.
  JointVector near = good;
  near[0] += 0.2;
  CHECK_TRUE(w.motion_valid(good, near, 0.01));
}

TEST(NearestSelf, PlaneSwitch) {
  // The tool pointed down at 2 cm below the plane's level: in contact with the plane when it is
  // on, clear when it is off.
  const kinematics::Model m = kinematics::j2n6s200();
  std::mt19937_64 rng(5);
  world::ArmWorld on;
  on.set_robot(m);
  world::ArmWorld off;
  off.set_robot(m);
  world::Cell none;
  none.mounting_plane = false;
  off.set_cell(none);
  int below = 0;
  for (int k = 0; k < 5000 / kScale; ++k) {
    const JointVector q = random_q(m, rng);
    const double c_on = on.clearance(q);
    const world::SelfDistance s = on.last_self();
    const double c_off = off.clearance(q);
    if (s.b == world::kPlane && s.result.distance < -0.01) {
      ++below;
      CHECK(c_on < 0.0);
      if (off.last_self().result.distance > world::kSelfMargin) CHECK(c_off == kInf);
    }
  }
  CHECK(below > 10 / kScale);
}


TEST_GROUP(CellElements){};

TEST(CellElements, OrderNamesAndKinds) {
  const world::Cell c = test_support::cluttered_cell();
  LONGS_EQUAL(6, world::cell_elements(c));
  LONGS_EQUAL(world::kPlane, world::cell_element(c, 0));
  CHECK_TRUE(world::is_cell_shape(world::cell_element(c, 1)));
  LONGS_EQUAL(2, world::cell_shape_index(world::cell_element(c, 3)));
  CHECK_TRUE(world::is_zone(world::cell_element(c, 4)));
  LONGS_EQUAL(1, world::zone_index(world::cell_element(c, 5)));
  STRCMP_EQUAL("mounting plane", world::cell_element_name(c, world::kPlane));
  STRCMP_EQUAL("post", world::cell_element_name(c, world::cell_element(c, 2)));
  STRCMP_EQUAL("fixture", world::cell_element_name(c, world::cell_element(c, 5)));
  CHECK_FALSE(world::is_cell_shape(world::kPlane) || world::is_zone(world::kPlane) || world::is_zone(3));
  world::Cell off = c;
  off.mounting_plane = false;
  LONGS_EQUAL(5, world::cell_elements(off));
  CHECK_TRUE(world::is_cell_shape(world::cell_element(off, 0)));
  CHECK(world::validate(c) == nullptr);
}

TEST(CellElements, ToolOnlyZonesKeepOutTheHandAlone) {
  const kinematics::Model m = kinematics::j2n6s200();
  const world::Cell c = test_support::cluttered_cell();
  const int tool_zone = world::zone(1);
  const int arm_zone = world::zone(0);
  int hand_bodies = 0;
  for (int b = 0; b < m.num_bodies; ++b) {
    const int link = m.bodies[static_cast<std::size_t>(b)].link;
    CHECK_EQUAL(link == kinematics::kDof, world::cell_applies(m, c, tool_zone, b));
    CHECK_EQUAL(link != 0, world::cell_applies(m, c, arm_zone, b));
    CHECK_EQUAL(link != 0, world::cell_applies(m, c, world::cell_shape(0), b));
    hand_bodies += link == kinematics::kDof ? 1 : 0;
  }
  CHECK(hand_bodies >= 3);  // the palm and two fingers
}

TEST(CellElements, NearestSelfEqualsTheDirectLoopWithShapesAndZones) {
  // Against GJK called directly on every (body, element) the element applies to, and the culling
  // bound never above the distance it bounds.
  const kinematics::Model m = kinematics::j2n6s200();
  const world::Cell c = test_support::cluttered_cell();
  std::mt19937_64 rng(777);
  int nearest_is_cell = 0;
  for (int k = 0; k < 1000 / kScale; ++k) {
    const JointVector q = random_q(m, rng);
    const world::ArmBodies bodies = world::bodies_at(m, q);
    double direct = kInf;
    for (int i = 0; i < m.num_self_pairs; ++i) {
      direct = std::min(direct, world::self_pair_distance(m, bodies, i).result.distance);
    }
    for (int b = 0; b < m.num_bodies; ++b) {
      const geo::Shape& body = bodies.shape[static_cast<std::size_t>(b)];
      const int link = m.bodies[static_cast<std::size_t>(b)].link;
      if (link == 0) continue;
      direct = std::min(direct, world::plane_distance(body, 0.0).distance);
      for (int s = 0; s < c.num_shapes; ++s) {
        const double d = geo::distance(body, c.shapes[static_cast<std::size_t>(s)].shape).distance;
        CHECK(world::cell_gap_bound(c, world::cell_shape(s), bodies.bound[static_cast<std::size_t>(b)]) <= d + 1e-12);
        direct = std::min(direct, d);
      }
      for (int z = 0; z < c.num_zones; ++z) {
        if (c.zones[static_cast<std::size_t>(z)].tool_only && link != kinematics::kDof) continue;
        direct = std::min(direct, geo::distance(body, geo::Shape{c.zones[static_cast<std::size_t>(z)].box}).distance);
      }
    }
    const world::SelfDistance s = world::nearest_self(m, c, bodies);
    DOUBLES_EQUAL(direct, s.result.distance, 0.0);
    nearest_is_cell += (world::is_cell_shape(s.b) || world::is_zone(s.b)) ? 1 : 0;
  }
  CHECK(nearest_is_cell > 50 / kScale);  // the shapes and zones do decide often
}

TEST(CellElements, ArmWorldRefusesAConfigurationInAZone) {
  const kinematics::Model m = kinematics::j2n6s200();
  world::ArmWorld w;
  w.set_robot(m);
  w.set_cell(test_support::cluttered_cell());
  std::mt19937_64 rng(31);
  int in_zone = 0;
  for (int k = 0; k < 3000 / kScale; ++k) {
    const JointVector q = random_q(m, rng);
    const double clearance = w.clearance(q);
    const world::SelfDistance s = w.last_self();
    if (world::is_zone(s.b) && s.result.distance < -0.01) {
      ++in_zone;
      CHECK(clearance < 0.0);
    }
  }
  CHECK(in_zone > 5 / kScale);
}

TEST(CellElements, ValidationNamesWhatIsWrong) {
  world::Cell c = test_support::cluttered_cell();
  c.shapes[1].name[0] = '\0';
  STRCMP_CONTAINS("every shape needs a name", world::validate(c));
  c = test_support::cluttered_cell();
  std::get<geo::Sphere>(c.shapes[2].shape).radius = std::numeric_limits<double>::quiet_NaN();
  STRCMP_CONTAINS("cell.shapes", world::validate(c));
  c = test_support::cluttered_cell();
  c.zones[0].box.half_extents.y() = 0.0;
  STRCMP_CONTAINS("cell.zones", world::validate(c));
  c = test_support::cluttered_cell();
  c.num_zones = world::kMaxZones + 1;
  STRCMP_CONTAINS("at most 8 zones", world::validate(c));
}
