// ivpf::world::check_goal (ivpf/world/goal_check.hpp): each rejection by name, with the value
// that caused it (the obstacle and its distance, the closest reachable pose), and the goals
// that pass with an IK solution that puts the tool on them.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "ivpf/world/goal_check.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "test_cell.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
using kinematics::Quat;
using kinematics::Vec3;
namespace geo = ivpf::geometry;
namespace world = ivpf::world;
using world::GoalRejection;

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

world::GoalPose at(const Vec3& p, double tolerance = 0.01) {
  world::GoalPose g;
  g.position = p;
  g.tolerance = tolerance;
  return g;
}

}  // namespace

TEST_GROUP(GoalCheck) {
  kinematics::Model robot = kinematics::j2n6s200();
};

TEST(GoalCheck, GivenAReachableGoal_ThenAcceptedWithASolutionOnIt) {
  const world::GoalCheck c = world::check_goal(robot, home(), at(Vec3(0.45, 0.0, 0.4)), {});
  CHECK(c.accepted());
  CHECK((tool(robot, c.q) - Vec3(0.45, 0.0, 0.4)).norm() < 1e-3);
  CHECK(kinematics::within_limits(robot, c.q, 0.0));
}

TEST(GoalCheck, GivenAnOrientedReachableGoal_ThenAccepted) {
  world::GoalPose g = at(Vec3(0.45, 0.0, 0.4));
  g.orientation = Quat(0.7071068, 0.0, 0.7071068, 0.0);
  g.has_orientation = true;
  CHECK(world::check_goal(robot, home(), g, {}).accepted());
}

TEST(GoalCheck, GivenAGoalBeyondTheReach_ThenUnreachableWithTheClosestPose) {
  // The case: 1.1 m from the base, the arm reaches 0.96 m from its shoulder.
  const Vec3 far(1.1, 0.0, 0.3);
  const world::GoalCheck c = world::check_goal(robot, home(), at(far), {});
  CHECK_EQUAL(static_cast<int>(GoalRejection::kUnreachable), static_cast<int>(c.rejection));
  STRCMP_EQUAL("unreachable", world::to_string(c.rejection));
  // The closest pose is the arm's own (its FK) and nearer to the goal than the start was.
  CHECK((tool(robot, c.q) - c.closest_position).norm() < 1e-9);
  DOUBLES_EQUAL((far - c.closest_position).norm(), c.closest_error_m, 1e-12);
  CHECK(c.closest_error_m > 0.05);
  CHECK(c.closest_error_m < (far - tool(robot, home())).norm() - 0.2);
  CHECK(kinematics::within_limits(robot, c.q, 0.0));
}

TEST(GoalCheck, GivenAGoalInsideOrNearAnObstacle_ThenRefusedNamingIt) {
  const std::vector<geo::Shape> obstacles = {geo::Sphere{Vec3(0.0, 0.5, 0.3), 0.05},
                                             geo::Sphere{Vec3(0.45, 0.1, 0.4), 0.08}};
  const world::GoalScene scene{obstacles, {}};
  // Inside the second sphere.
  world::GoalCheck c = world::check_goal(robot, home(), at(Vec3(0.45, 0.08, 0.4)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInObstacle), static_cast<int>(c.rejection));
  CHECK_EQUAL(1, c.index);
  DOUBLES_EQUAL(-0.06, c.distance_m, 1e-9);
  // 5 mm outside its surface with a tolerance of 1 cm: still refused.
  c = world::check_goal(robot, home(), at(Vec3(0.45, 0.1 - 0.085, 0.4)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInObstacle), static_cast<int>(c.rejection));
  DOUBLES_EQUAL(0.005, c.distance_m, 1e-9);
  // 2 cm outside: accepted.
  c = world::check_goal(robot, home(), at(Vec3(0.45, 0.1 - 0.1, 0.4)), scene);
  CHECK(c.accepted());
}

TEST(GoalCheck, GivenAGoalInAKeepOutZone_ThenRefusedByName) {
  const std::vector<geo::Shape> zones = {geo::Box{Vec3(0.45, 0.0, 0.4), kinematics::Mat3::Identity(), Vec3(0.1, 0.1, 0.1)}};
  const world::GoalCheck c = world::check_goal(robot, home(), at(Vec3(0.45, 0.0, 0.4)), world::GoalScene{{}, zones});
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInKeepOut), static_cast<int>(c.rejection));
  CHECK_EQUAL(0, c.index);
  STRCMP_EQUAL("in-keep-out", world::to_string(c.rejection));
}

TEST(GoalCheck, GivenTheCell_ThenTheMountingPlaneItsShapesAndItsZonesRefuseAGoalByTheElementsName) {
  const world::Cell cell = test_support::cluttered_cell();
  world::GoalScene scene;
  scene.cell = &cell;
  // Inside the wall (a box 4 cm thick at x = 0.45): in the cell, named.
  world::GoalCheck c = world::check_goal(robot, home(), at(Vec3(0.45, 0.0, 0.4)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInCell), static_cast<int>(c.rejection));
  CHECK_EQUAL(world::cell_shape(0), c.element);
  CHECK_EQUAL(-1, c.index);
  STRCMP_EQUAL("wall", world::cell_element_name(cell, c.element));
  DOUBLES_EQUAL(-0.02, c.distance_m, 1e-9);
  STRCMP_EQUAL("in-cell", world::to_string(c.rejection));
  // 5 mm over the mounting plane with a 1 cm tolerance: the plane.
  c = world::check_goal(robot, home(), at(Vec3(0.3, 0.2, 0.005)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInCell), static_cast<int>(c.rejection));
  CHECK_EQUAL(world::kPlane, c.element);
  DOUBLES_EQUAL(0.005, c.distance_m, 1e-12);
  // Inside the tool-only zone "fixture": keep-out, named.
  c = world::check_goal(robot, home(), at(Vec3(-0.35, -0.3, 0.3)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInKeepOut), static_cast<int>(c.rejection));
  CHECK_EQUAL(world::zone(1), c.element);
  STRCMP_EQUAL("fixture", world::cell_element_name(cell, c.element));
  // 5 mm in front of the whole-arm zone "operator" (y from -0.65 to -0.45).
  c = world::check_goal(robot, home(), at(Vec3(0.0, -0.445, 0.4)), scene);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kInKeepOut), static_cast<int>(c.rejection));
  CHECK_EQUAL(world::zone(0), c.element);
  DOUBLES_EQUAL(0.005, c.distance_m, 1e-9);
  // Clear of all of them (13 cm from the wall, 20 cm over the plane): accepted, with the plane off too.
  c = world::check_goal(robot, home(), at(Vec3(0.3, 0.3, 0.3)), scene);
  CHECK_TEXT(c.accepted(), world::to_string(c.rejection));
  world::Cell no_plane = cell;
  no_plane.mounting_plane = false;
  scene.cell = &no_plane;
  CHECK(world::check_goal(robot, home(), at(Vec3(0.3, 0.2, 0.005)), scene).rejection != GoalRejection::kInCell);
}

TEST(GoalCheck, GivenMalformedGoals_ThenEachIsRefusedByItsName) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  world::GoalPose g = at(Vec3(0.45, nan, 0.4));
  CHECK_EQUAL(static_cast<int>(GoalRejection::kNotFinite), static_cast<int>(world::check_goal(robot, home(), g, {}).rejection));
  g = at(Vec3(0.45, 0.0, 0.4));
  g.has_orientation = true;
  g.orientation = Quat(1.1, 0.0, 0.0, 0.0);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kOrientationNotUnit),
              static_cast<int>(world::check_goal(robot, home(), g, {}).rejection));
  g.orientation = Quat(std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0);
  CHECK_EQUAL(static_cast<int>(GoalRejection::kNotFinite), static_cast<int>(world::check_goal(robot, home(), g, {}).rejection));
  CHECK_EQUAL(static_cast<int>(GoalRejection::kBadTolerance),
              static_cast<int>(world::check_goal(robot, home(), at(Vec3(0.45, 0.0, 0.4), 0.0), {}).rejection));
  CHECK_EQUAL(static_cast<int>(GoalRejection::kBadTolerance),
              static_cast<int>(world::check_goal(robot, home(), at(Vec3(0.45, 0.0, 0.4), 0.5), {}).rejection));
  STRCMP_EQUAL("orientation-not-unit", world::to_string(GoalRejection::kOrientationNotUnit));
  STRCMP_EQUAL("not-finite", world::to_string(GoalRejection::kNotFinite));
}
