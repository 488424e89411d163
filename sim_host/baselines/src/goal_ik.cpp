// Inverse kinematics for the informed RRT* baseline: the goal configuration for a scenario's
// target (sim::baselines::solve_goal_ik, sim/baselines/rrt_planner.hpp) and the approach chain out of
// a narrow passage at the goal (rrt_world.hpp): ivpf::world's goal search and IK descents in the
// planner's world.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ivpf/world/goal_search.hpp"
#include "ivpf/world/ik.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "rrt_world.hpp"
#include "sim/baselines/rrt_planner.hpp"

namespace sim::baselines {

using kinematics::JointVector;

namespace rrt {
namespace {

}  // namespace

std::vector<JointVector> retreat_chain(StaticWorld& world, const JointVector& goal, double room) {
  constexpr double kStep = 0.01;
  constexpr int kMaxSteps = 25;
  const kinematics::Model& m = world.robot();
  kinematics::Data kin;
  kinematics::forward_kinematics(m, goal, kin);
  const kinematics::Iso3 pose = kinematics::tool_pose(kin);
  const Quat orientation(pose.linear());
  const Vec3 approach = pose.linear().col(2);
  std::vector<JointVector> chain{goal};
  if (world.clearance(goal) >= room) {
    return chain;
  }
  JointVector q = goal;
  for (int k = 1; k <= kMaxSteps; ++k) {
    double rot_err = 0.0;
    const Vec3 p = pose.translation() - (kStep * k) * approach;
    const double err = ivpf::world::ik_descent(m, p, &orientation, kin, q, rot_err, kIkIterations);
    if (!(err < 1e-4) || rot_err > 1e-3 || !world.motion_valid(chain.back(), q)) {
      break;
    }
    chain.push_back(q);
    if (world.clearance(q) >= room) {
      break;
    }
  }
  return chain;
}

}  // namespace rrt

hal::Result<> solve_goal_ik(const Scenario& s, int attempts, JointVector& goal, double& position_error_m) {
  rrt::StaticWorld world(s);
  const kinematics::Model& m = world.robot();
  const Quat* target_orientation = s.target.has_orientation ? &s.target.orientation : nullptr;
  // Half the seeds near the start (+-0.8 rad), half anywhere in the planner's window; a position-
  // only solution within rrt_clearance climbs to rrt_clearance + 1 cm in the null space.
  ivpf::world::GoalSearchOptions opt;
  opt.attempts = std::max(1, attempts);
  opt.iterations = rrt::kIkIterations;
  opt.spread = 1.6;
  opt.uniform_every = 2;
  ivpf::world::seed_window(m, s.start_q, 0.0, opt);
  opt.position_tolerance = 1e-4;
  opt.orientation_tolerance = 1e-3;
  opt.limit_margin = 0.0;
  opt.refine = ivpf::world::Refine::kConverged;
  opt.refine_below = std::nextafter(s.rrt_clearance, std::numeric_limits<double>::infinity());  // clearance <= rrt_clearance
  opt.refine_to = s.rrt_clearance + 0.01;
  opt.min_clearance = s.rrt_clearance;
  opt.max_goals = 1;
  ivpf::world::EngineUnit<std::mt19937> unit(s.rrt_seed);
  const ivpf::world::GoalSearchResult r =
      ivpf::world::search_goals(m, s.start_q, s.target.position, target_orientation, opt, unit, world.arm());
  const bool found = r.count > 0;
  if (found) {
    goal = r.goals[0].q;
    position_error_m = r.goals[0].position_error;
  }
  const int reached = r.converged;
  const int out_of_limits = r.outside_limits;
  const int in_collision = r.in_collision;
  const double best_miss = r.closest;
  if (!found) {
    std::ostringstream o;
    o << "IK: no collision-free goal configuration for target (" << s.target.position.x() << ", "
      << s.target.position.y() << ", " << s.target.position.z() << ") after " << attempts
      << " seeds: ";
    if (reached == 0) {
      o << "the target is out of reach (closest approach " << rrt::fmt(best_miss, 4) << " m)";
    } else {
      o << reached << " reached it, " << out_of_limits << " outside the joint limits, "
        << in_collision << " with clearance <= " << s.rrt_clearance << " m";
    }
    return hal::failure(o.str());
  }
  return {};
}

}  // namespace sim::baselines
