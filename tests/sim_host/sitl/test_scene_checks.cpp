// The checks of a scene before it runs (sim/sitl/scene_checks.hpp): a bad start names the
// obstacle and the link, a mover through the fixed shoulder is found, unreachable targets are warned
// about.
#include <string>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "sim/scenario.hpp"
#include "hal/base/splitmix.hpp"
#include "ivpf/world/self.hpp"
#include "sim/sitl/scene_checks.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

#include "scene_fixture.hpp"

namespace {

using sim_test::contains;
using sim_test::kHomeScene;
using sim_test::parse;
using sim_test::upper_arm_midpoint;

}  // namespace

TEST_GROUP(SceneChecks){};

// Given a sphere on the upper arm at t = 0, the start is rejected naming the obstacle and link 2.
TEST(SceneChecks, BadStartIsRejectedNamingObstacleAndLink) {
  CHECK(sim_test::yaml_warmed);
  sim::Scenario s = parse(kHomeScene);
  std::string err;
  CHECK_TEXT(passed(sim::sitl::check_start(s), err), err.c_str());
  s.obstacles[0].name = "crate";
  s.obstacles[0].position = upper_arm_midpoint(s);
  s.obstacles[0].radius = 0.01;
  CHECK_FALSE(passed(sim::sitl::check_start(s), err));
  CHECK_TEXT(contains(err, "obstacle 'crate'"), err.c_str());
  CHECK_TEXT(contains(err, "link 2 (upper_arm)"), err.c_str());
  const std::vector<sim::sitl::StartOverlap> o = sim::sitl::start_overlaps(s);
  LONGS_EQUAL(1, static_cast<long>(o.size()));
  CHECK(o[0].distance_m < -0.01);  // the sphere (1 cm) wholly inside the upper arm's box
}

// Given a start pose in contact with the arm itself or with the mounting plane, the start is
// refused naming which; the home pose is not.
TEST(SceneChecks, StartInSelfContactOrOnThePlaneIsRefused) {
  sim::Scenario s = parse(kHomeScene);
  s.obstacles.clear();
  std::string err;
  CHECK_TEXT(passed(sim::sitl::check_start(s), err), err.c_str());
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  hal::SplitMix64 rng(17);
  bool self_seen = false;
  bool plane_seen = false;
  for (int k = 0; k < 20000 && !(self_seen && plane_seen); ++k) {
    kinematics::JointVector q;
    for (int j = 0; j < kinematics::kDof; ++j) {
      const kinematics::JointLimit& lim = robot.limits[static_cast<std::size_t>(j)];
      q[j] = lim.continuous ? rng.uniform(-3.14, 3.14) : rng.uniform(lim.lower, lim.upper);
    }
    const ivpf::world::SelfDistance d = ivpf::world::nearest_self(robot, s.cell, ivpf::world::bodies_at(robot, q));
    if (d.result.distance > -0.005) continue;
    const bool plane = d.b == ivpf::world::kPlane;
    if ((plane && plane_seen) || (!plane && self_seen)) continue;
    s.start_q = q;
    CHECK_FALSE(passed(sim::sitl::check_start(s), err));
    CHECK_TEXT(contains(err, plane ? "in contact with the mounting plane" : "in contact with itself"), err.c_str());
    (plane ? plane_seen : self_seen) = true;
  }
  CHECK_TRUE(self_seen);
  CHECK_TRUE(plane_seen);
}

// The base (link 0) is the one body no joint moves, for both hands; a sphere sent through it is
// found (naming it and the time), one passing 10 cm beside it is not.
TEST(SceneChecks, MoverThroughTheFixedBaseIsFound) {
  for (const kinematics::HandModel hand : {kinematics::HandModel::kFine, kinematics::HandModel::kCoarse}) {
    const kinematics::Model robot = kinematics::j2n6s200(hand);
    const std::vector<int> fixed = sim::sitl::fixed_bodies(robot);
    LONGS_EQUAL(1, static_cast<long>(fixed.size()));
    STRCMP_EQUAL("base", robot.bodies[static_cast<std::size_t>(fixed[0])].name);
  }
  sim::Scenario s = parse(kHomeScene);
  s.duration = 4.0;
  // From 0.6 m out along -y at 0.2 m/s: the axis (x = y = 0) at t = 3 s, at z = 0.1 m (the base's
  // box runs from its foot to 0.159 m).
  s.obstacles[0].name = "ball";
  s.obstacles[0].radius = 0.03;
  s.obstacles[0].position = sim::Vec3(0.0, 0.6, 0.1);
  s.obstacles[0].waypoints = {sim::Waypoint{0.0, sim::Vec3(0.0, 0.6, 0.1)}, sim::Waypoint{6.0, sim::Vec3(0.0, -0.6, 0.1)}};
  std::string why;
  CHECK_TEXT(sim::sitl::mover_hits_fixed_body(s, 0.0, 0.005, why), "a sphere through the column");
  CHECK_TEXT(contains(why, "obstacle 'ball'") && contains(why, "base (link 0)"), why.c_str());
  // First touch when |y| = 0.0434 + 0.03: t = (0.6 - 0.0734) / 0.2 = 2.633 s.
  CHECK_TEXT(contains(why, "t = 2.6"), why.c_str());
  for (sim::Waypoint& w : s.obstacles[0].waypoints) w.position.x() = 0.1;
  s.obstacles[0].position.x() = 0.1;
  why.clear();
  CHECK_FALSE_TEXT(sim::sitl::mover_hits_fixed_body(s, 0.0, 0.005, why), why.c_str());
  // The same sphere held still on the axis is a static obstacle (and a bad start), not a mover.
  s.obstacles[0].waypoints.clear();
  s.obstacles[0].position = sim::Vec3(0.0, 0.0, 0.1);
  CHECK_FALSE(sim::sitl::mover_hits_fixed_body(s, 0.0, 0.005, why));
}

// Given a target beyond the arm's reach, or inside an obstacle, `run` warns; a normal one does not.
TEST(SceneChecks, WarningsOnTargetOutOfReachAndInsideAnObstacle) {
  sim::Scenario s = parse(kHomeScene);
  CHECK(sim::sitl::target_warnings(s).empty());
  s.target.position = sim::Vec3(1.4, 0.0, 0.3);
  std::vector<std::string> w = sim::sitl::target_warnings(s);
  LONGS_EQUAL(1, static_cast<long>(w.size()));
  CHECK_TEXT(contains(w[0], "out of the arm's reach"), w[0].c_str());
  s.target.position = s.obstacles[0].position + sim::Vec3(0.0, 0.0, 0.02);
  w = sim::sitl::target_warnings(s);
  LONGS_EQUAL(1, static_cast<long>(w.size()));
  CHECK_TEXT(contains(w[0], "inside obstacle 'A'"), w[0].c_str());
  // The reach bound: the sum of the link offsets (0.958 m for the J2N6S200).
  DOUBLES_EQUAL(0.958, sim::sitl::arm_reach_m(kinematics::j2n6s200()), 0.005);
}
