// ivpf::world's arm against obstacles (ivpf/world/bodies.hpp, arm_world.hpp): the clearance is
// the minimum of the direct loop over every body and obstacle, the nearest body is the direct
// loop's, and a certified motion never comes below `keep` on a densely sampled segment.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hal/base/splitmix.hpp"
#include "ivpf/world/arm_world.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
using kinematics::Vec3;
namespace geo = ivpf::geometry;
namespace world = ivpf::world;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

JointVector home() {
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

Vec3 tool(const kinematics::Model& m, const JointVector& q) {
  kinematics::Data kin;
  kinematics::forward_kinematics(m, q, kin);
  return kinematics::tool_pose(kin).translation();
}

// Spheres, a capsule and a rotated box around the tool at home.
struct Scene {
  kinematics::Model robot = kinematics::j2n6s200();
  std::array<geo::Shape, 4> obstacles{};
  world::ArmWorld w;
  Scene() {
    const Vec3 ee = tool(robot, home());
    obstacles[0] = geo::Sphere{ee + Vec3(0.12, 0.0, 0.0), 0.05};
    obstacles[1] = geo::Sphere{ee + Vec3(0.0, 0.15, -0.05), 0.04};
    obstacles[2] = geo::Capsule{ee + Vec3(-0.1, -0.1, -0.1), ee + Vec3(-0.1, 0.1, -0.1), 0.03};
    obstacles[3] = geo::Box{ee + Vec3(0.05, -0.15, 0.1),
                            Eigen::AngleAxisd(0.4, Vec3(1.0, 1.0, 0.0).normalized()).toRotationMatrix(),
                            Vec3(0.08, 0.01, 0.06)};
    w.set_robot(robot);
    for (const geo::Shape& o : obstacles) CHECK_TRUE(w.add_obstacle(o));
  }
  // Every body against every obstacle, no broad phase; a self or plane distance within the self
  // margin as that distance less the margin (arm_world.hpp).
  double direct_clearance(const JointVector& q) const {
    const world::ArmBodies bodies = world::bodies_at(robot, q);
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < robot.num_self_pairs; ++i) {
      const double d = world::self_pair_distance(robot, bodies, i).result.distance;
      if (d <= world::kSelfMargin) best = std::min(best, d - world::kSelfMargin);
    }
    for (int b = 1; b < bodies.count; ++b) {
      const double d = world::plane_distance(bodies.shape[static_cast<std::size_t>(b)], 0.0).distance;
      if (d <= world::kSelfMargin) best = std::min(best, d - world::kSelfMargin);
    }
    for (int b = 0; b < bodies.count; ++b) {
      for (const geo::Shape& o : obstacles) {
        best = std::min(best, geo::distance(bodies.shape[static_cast<std::size_t>(b)], o).distance);
      }
    }
    return best;
  }
  JointVector near_home(hal::SplitMix64& rng, double spread) const {
    JointVector q = home();
    for (int i = 0; i < kinematics::kDof; ++i) q[i] += rng.uniform(-spread, spread);
    return q;
  }
};

}  // namespace

TEST_GROUP(ArmWorld){};

TEST(ArmWorld, ClearanceIsTheDirectLoopsMinimum) {
  Scene s;
  hal::SplitMix64 rng(3);
  int close = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const JointVector q = s.near_home(rng, 0.6);
    const double direct = s.direct_clearance(q);
    DOUBLES_EQUAL(direct, s.w.clearance(q), 0.0);  // the broad phase skips only pairs that cannot lower it
    if (direct < 0.05) ++close;
  }
  CHECK(close > 20);  // the scene is crowded enough for the broad phase to matter
  CHECK_EQUAL(300U, s.w.checks());
}

TEST(ArmWorld, ClearanceWithoutObstaclesAndForBadInput) {
  Scene s;
  JointVector nan = home();
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(std::isinf(s.w.clearance(nan)) && s.w.clearance(nan) < 0.0);
  s.w.clear_obstacles();
  CHECK(std::isinf(s.w.clearance(home())) && s.w.clearance(home()) > 0.0);
  CHECK_FALSE(s.w.add_obstacle(geo::Sphere{Vec3::Zero(), -1.0}));  // not a valid shape: left out
  CHECK_EQUAL(0, s.w.obstacle_count());
}

TEST(ArmWorld, NearestBodyIsTheDirectLoops) {
  Scene s;
  hal::SplitMix64 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const world::ArmBodies bodies = world::bodies_at(s.robot, s.near_home(rng, 0.5));
    for (const geo::Shape& o : s.obstacles) {
      const world::Nearest n = world::nearest_body(bodies, o);
      CHECK(n.body >= 0);
      for (int b = 0; b < bodies.count; ++b) {
        const double d = geo::distance(bodies.shape[static_cast<std::size_t>(b)], o).distance;
        CHECK(n.result.distance <= d);
        if (b < n.body) CHECK(d > n.result.distance);  // the first of equal distances
      }
    }
  }
}

// Every accepted segment, sampled at 2000 points, keeps more than `keep` everywhere; a rejected
// one is safe up to last_valid.
TEST(ArmWorld, CertifiedMotionNeverBelowKeep) {
  Scene s;
  hal::SplitMix64 rng(11);
  int accepted = 0;
  int rejected = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const JointVector a = s.near_home(rng, 0.4);
    JointVector b = a;
    for (int i = 0; i < kinematics::kDof; ++i) b[i] += rng.uniform(-0.25, 0.25);
    world::MotionCheck c;
    c.required = 0.02;
    c.keep = 0.01;
    c.max_checks = 100000;
    const world::Motion m = s.w.motion(a, b, c);
    const double end = m.valid ? 1.0 : m.last_valid;
    double lowest = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 2000; ++k) {
      const double t = end * (k / 2000.0);
      lowest = std::min(lowest, s.direct_clearance(a + t * (b - a)));
    }
    if (m.valid) {
      ++accepted;
      CHECK(lowest > c.keep);
    } else {
      ++rejected;
      CHECK(m.last_valid >= 0.0 && m.last_valid <= 1.0);
      if (m.last_valid > 0.0) CHECK(lowest > c.keep);
    }
  }
  CHECK(accepted > 10);
  CHECK(rejected > 10);
}

TEST(ArmWorld, MotionValidIsMotionWithHalfTheRequiredKept) {
  Scene s;
  hal::SplitMix64 rng(13);
  for (int trial = 0; trial < 40; ++trial) {
    const JointVector a = s.near_home(rng, 0.4);
    const JointVector b = s.near_home(rng, 0.4);
    world::MotionCheck c;
    c.required = 0.03;
    c.keep = 0.015;
    CHECK_EQUAL(s.w.motion(a, b, c).valid, s.w.motion_valid(a, b, 0.03));
  }
}
