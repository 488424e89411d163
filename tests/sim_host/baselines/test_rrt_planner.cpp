// Informed RRT* baseline (sim_host/baselines/src/rrt_planner.cpp): the IK goal, the path's clearance
// against the static obstacles it was planned for (checked independently, densely), and the
// failure cases as clear errors.
#include <cmath>
#include <numbers>
#include <string>

#include "ivpf/controller.hpp"
#include "ivpf/geometry/distance.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/baselines/rrt_planner.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
using sim::Vec3;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

JointVector home() {
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

sim::ScenarioObstacle sphere(const char* name, const Vec3& c, double r) {
  sim::ScenarioObstacle o;
  o.name = name;
  o.type = hal::ObstacleShape::kSphere;
  o.position = c;
  o.radius = r;
  return o;
}

// The paper's static experiment I with a wider gap: two 8 cm spheres, the target between them,
// fingers closed. The paper's 4 cm gap is narrower than the real hand (docs/results.md, "The whole
// arm"): the spheres stand 3 cm further out each.
sim::Scenario static_one() {
  sim::Scenario s;
  s.name = "static_1";
  s.start_q = home();
  s.fingers = kinematics::Fingers::kClosed;
  s.target.position = Vec3(0.45, 0.0, 0.4);
  s.obstacles.push_back(sphere("A", Vec3(0.45, 0.13, 0.4), 0.08));
  s.obstacles.push_back(sphere("B", Vec3(0.45, -0.13, 0.4), 0.08));
  s.rrt_time = 2.0;
  s.rrt_seed = 7;
  return s;
}

// Independent of the planner's own world: the controller's link bodies + the distance engine.
double clearance(const sim::Scenario& s, const JointVector& q) {
  ivpf::Model m;
  m.robot = kinematics::j2n6s200(s.hand, s.fingers);
  ivpf::Data d;
  kinematics::forward_kinematics(m.robot, q, d.kin);
  ivpf::update_link_bodies(m, d);
  double best = 1e9;
  for (int b = 0; b < m.robot.num_bodies; ++b) {
    for (const sim::ScenarioObstacle& o : s.obstacles) {
      const ivpf::geometry::Sphere sph{o.position, o.radius};
      best = std::fmin(best,
                       ivpf::geometry::distance(d.arm.shape[static_cast<std::size_t>(b)], sph).distance);
    }
  }
  return best;
}

Vec3 tool_point(const JointVector& q) {
  kinematics::Data d;
  kinematics::forward_kinematics(kinematics::j2n6s200(), q, d);
  return kinematics::tool_pose(d).translation();
}

sim::baselines::RrtOptions quick() {
  sim::baselines::RrtOptions o;
  o.time_limit_s = 5.0;
  o.max_iterations = 1000;
  return o;
}

}  // namespace

// OMPL keeps some planner bookkeeping alive past a plan and frees it later (valgrind: "All heap
// blocks were freed -- no leaks are possible" for a whole planning run), which CppUTest's per-test
// leak check would report; the planning tests therefore opt out of it.
TEST_GROUP(RrtPlanner){};

TEST(RrtPlanner, IkGoalReachesTheTargetWithinOneMillimetreAndIsValid) {
  IGNORE_ALL_LEAKS_IN_TEST();
  const sim::Scenario s = static_one();
  JointVector goal;
  double err = 1.0;
  std::string error;
  const bool ok = passed(sim::baselines::solve_goal_ik(s, 48, goal, err), error);
  CHECK_TEXT(ok, error.c_str());
  CHECK((tool_point(goal) - s.target.position).norm() < 1e-3);
  CHECK(err < 1e-3);
  CHECK(kinematics::within_limits(kinematics::j2n6s200(), goal));
  CHECK(clearance(s, goal) > s.rrt_clearance);
  CHECK(sim::baselines::rrt_state_valid(s, goal));
}

TEST(RrtPlanner, PathIsCollisionFreeWhenCheckedDenselyAndEndsAtTheTarget) {
  IGNORE_ALL_LEAKS_IN_TEST();
  const sim::Scenario s = static_one();
  sim::JointPath path;
  sim::baselines::RrtReport report;
  std::string error;
  const bool ok = passed(sim::baselines::plan_rrt(s, quick(), path, report), error);
  CHECK_TEXT(ok, error.c_str());
  CHECK(path.waypoints.size() >= 2);
  CHECK((path.waypoints.front() - s.start_q).norm() < 1e-12);
  CHECK((tool_point(path.waypoints.back()) - s.target.position).norm() < 1e-3);
  CHECK(report.planning_time_s > 0.0);
  CHECK(report.iterations > 0);
  // Every segment sampled every 2 mrad (joint-space L2): at 1 m from an axis that is 2 mm.
  double worst = 1e9;
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    const JointVector& a = path.waypoints[i - 1];
    const JointVector& b = path.waypoints[i];
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.002)) + 1;
    for (int k = 0; k <= n; ++k) {
      const JointVector q = a + (static_cast<double>(k) / n) * (b - a);
      worst = std::fmin(worst, clearance(s, q));
      CHECK(kinematics::within_limits(kinematics::j2n6s200(), q));
    }
  }
  CHECK_TEXT(worst > 0.0, ("worst clearance " + std::to_string(worst)).c_str());
  // The certified motion check keeps at least half the planning clearance.
  CHECK(worst > 0.5 * s.rrt_clearance - 1e-9);
}

TEST(RrtPlanner, UnreachableTargetIsAClearErrorNotACrash) {
  IGNORE_ALL_LEAKS_IN_TEST();
  sim::Scenario s = static_one();
  s.target.position = Vec3(2.0, 0.0, 0.4);
  sim::JointPath path;
  sim::baselines::RrtReport report;
  std::string error;
  CHECK_FALSE(passed(sim::baselines::plan_rrt(s, quick(), path, report), error));
  CHECK(path.waypoints.empty());
  CHECK_TEXT(error.find("out of reach") != std::string::npos, error.c_str());
  double t = -1.0;
  CHECK_FALSE(passed(sim::baselines::plan_rrt(s, path, t), error));
}

TEST(RrtPlanner, StartInCollisionIsAClearError) {
  IGNORE_ALL_LEAKS_IN_TEST();
  sim::Scenario s = static_one();
  s.obstacles.push_back(sphere("C", tool_point(s.start_q), 0.05));
  sim::JointPath path;
  sim::baselines::RrtReport report;
  std::string error;
  CHECK_FALSE(passed(sim::baselines::plan_rrt(s, quick(), path, report), error));
  CHECK_TEXT(error.find("start configuration is in collision") != std::string::npos, error.c_str());
}

TEST(RrtPlanner, NoObstaclesPlansStraightToTheGoal) {
  IGNORE_ALL_LEAKS_IN_TEST();
  sim::Scenario s = static_one();
  s.obstacles.clear();
  sim::JointPath path;
  sim::baselines::RrtReport report;
  std::string error;
  const bool ok = passed(sim::baselines::plan_rrt(s, quick(), path, report), error);
  CHECK_TEXT(ok, error.c_str());
  DOUBLES_EQUAL((report.goal - s.start_q).norm(), report.path_cost, 1e-6);
}
