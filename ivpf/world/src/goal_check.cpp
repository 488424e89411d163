// The checks before a goal is accepted (see goal_check.hpp).
#include "ivpf/world/goal_check.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "hal/base/enum_names.hpp"
#include "ivpf/geometry/distance.hpp"
#include "ivpf/world/goal_search.hpp"
#include "ivpf/world/ik.hpp"

namespace ivpf::world {

const char* to_string(GoalRejection r) noexcept {
  static constexpr hal::EnumNames<GoalRejection::kUnreachable> kNames{
      "none", "not-finite", "bad-tolerance", "orientation-not-unit", "in-obstacle", "in-keep-out", "in-cell", "unreachable"};
  return kNames.name(r);
}

namespace {

bool finite(const GoalPose& g) noexcept {
  return g.position.allFinite() && std::isfinite(g.tolerance) &&
         (!g.has_orientation || g.orientation.coeffs().allFinite());
}

// The first shape of `shapes` whose distance to the point p is at most `tolerance`.
int nearest_within(std::span<const geometry::Shape> shapes, const kinematics::Vec3& p, double tolerance,
                   double& distance) noexcept {
  const geometry::Shape point = geometry::Sphere{p, 0.0};
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const double d = geometry::distance(point, shapes[i]).distance;
    // A shape the engine cannot measure (NaN) counts as touching: refused, not ignored.
    if (!(d > tolerance)) {
      distance = d;
      return static_cast<int>(i);
    }
  }
  return -1;
}

// The first element of the cell whose distance to the point p is at most `tolerance`: the plane
// and the shapes when `zones` is false, else the zones.
int cell_within(const Cell& cell, bool zones, const kinematics::Vec3& p, double tolerance, double& distance) noexcept {
  const geometry::Shape point = geometry::Sphere{p, 0.0};
  for (int i = 0; i < cell_elements(cell); ++i) {
    const int e = cell_element(cell, i);
    if (is_zone(e) != zones) continue;
    const double d = cell_distance(cell, e, point).distance;
    if (!(d > tolerance)) {  // NaN: refused, as above
      distance = d;
      return e;
    }
  }
  return 0;
}

}  // namespace

// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size Eigen and variant copies only.
GoalCheck check_goal(const kinematics::Model& robot, const kinematics::JointVector& start, const GoalPose& goal,
                     const GoalScene& scene, const GoalCheckOptions& o) noexcept {
  GoalCheck r;
  if (!finite(goal) || !start.allFinite()) {
    r.rejection = GoalRejection::kNotFinite;
    return r;
  }
  if (!(goal.tolerance > 0.0) || goal.tolerance > kMaxGoalTolerance) {
    r.rejection = GoalRejection::kBadTolerance;
    return r;
  }
  if (goal.has_orientation && std::abs(goal.orientation.norm() - 1.0) > kUnitTolerance) {
    r.rejection = GoalRejection::kOrientationNotUnit;
    return r;
  }
  if ((r.index = nearest_within(scene.obstacles, goal.position, goal.tolerance, r.distance_m)) >= 0) {
    r.rejection = GoalRejection::kInObstacle;
    return r;
  }
  if ((r.index = nearest_within(scene.keep_out, goal.position, goal.tolerance, r.distance_m)) >= 0) {
    r.rejection = GoalRejection::kInKeepOut;
    return r;
  }
  if (scene.cell != nullptr) {
    for (const bool zones : {false, true}) {
      if ((r.element = cell_within(*scene.cell, zones, goal.position, goal.tolerance, r.distance_m)) != 0) {
        r.rejection = zones ? GoalRejection::kInKeepOut : GoalRejection::kInCell;
        return r;
      }
    }
  }
  const kinematics::Quat unit = goal.orientation.normalized();
  const kinematics::Quat* orientation = goal.has_orientation ? &unit : nullptr;
  GoalSearchOptions search;
  search.attempts = std::max(1, o.attempts);
  search.iterations = o.iterations;
  search.uniform_every = 3;
  seed_window(robot, start, 0.0, search);
  search.position_tolerance = o.position_tolerance;
  search.orientation_tolerance = o.orientation_tolerance;
  search.max_goals = 1;
  EngineUnit<std::mt19937_64> draw(o.seed);
  const GoalSearchResult found = search_goals(robot, start, goal.position, orientation, search, draw, nullptr);
  if (found.count > 0) {
    r.q = found.goals[0].q;
    return r;
  }
  // The closest reachable pose: a position descent from the start, held inside the limits.
  r.rejection = GoalRejection::kUnreachable;
  kinematics::Data kin;
  kinematics::JointVector q = start;
  double rot_err = 0.0;
  ik_descent(robot, goal.position, nullptr, kin, q, rot_err, o.iterations);
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = robot.limits[static_cast<std::size_t>(i)];
    if (!lim.continuous) q[i] = std::clamp(q[i], lim.lower, lim.upper);
  }
  kinematics::forward_kinematics(robot, q, kin);
  const kinematics::Iso3& tool = kinematics::tool_pose(kin);
  r.q = q;
  r.closest_position = tool.translation();
  r.closest_orientation = kinematics::Quat(tool.rotation());
  r.closest_error_m = (goal.position - r.closest_position).norm();
  return r;
}

}  // namespace ivpf::world
