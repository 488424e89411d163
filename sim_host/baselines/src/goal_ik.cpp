// Inverse kinematics for the informed RRT* baseline: the goal configuration for a scenario's
// target (sim::baselines::solve_goal_ik, sim/baselines/rrt_planner.hpp) and the approach chain out of a narrow passage
// at the goal (rrt_world.hpp), by ivpf's damped-least-squares descents in the planner's world.
#include <algorithm>
#include <limits>
#include <random>
#include <sstream>

#include "ivpf/ik.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "rrt_world.hpp"
#include "sim/baselines/rrt_planner.hpp"

namespace sim::baselines {

using kinematics::JointVector;

namespace rrt {
namespace {

constexpr int kIkIterations = 400;  // the goal search's IK descents (ivpf::ik_descent)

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
    const double err = ivpf::ik_descent(m, p, &orientation, kin, q, rot_err, kIkIterations);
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
  using rrt::kIkIterations;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  rrt::StaticWorld world(s);
  const kinematics::Model& m = world.robot();
  kinematics::Data kin;
  const Quat* target_orientation = s.target.has_orientation ? &s.target.orientation : nullptr;
  std::mt19937 rng(s.rrt_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kAccept = 1e-4;  // m
  bool found = false;
  double best_cost = kInf;
  int reached = 0;
  int out_of_limits = 0;
  int in_collision = 0;
  double best_miss = kInf;
  for (int k = 0; k < std::max(1, attempts); ++k) {
    JointVector q = s.start_q;
    if (k > 0) {
      // Half the seeds near the start (+-0.8 rad), half anywhere in the planner's window.
      for (int i = 0; i < kinematics::kDof; ++i) {
        double lo = 0.0;
        double hi = 0.0;
        rrt::joint_window(m, s.start_q, i, lo, hi);
        q[i] = (k % 2 == 1) ? std::clamp(s.start_q[i] + 1.6 * (unit(rng) - 0.5), lo, hi)
                            : lo + (hi - lo) * unit(rng);
      }
    }
    double rot_err = 0.0;
    double err = ivpf::ik_descent(m, s.target.position, target_orientation, kin, q, rot_err, kIkIterations);
    best_miss = std::min(best_miss, err);
    if (!(err < kAccept) || rot_err > 1e-3) {
      continue;
    }
    ++reached;
    if (!s.target.has_orientation && !(world.clearance(q) > s.rrt_clearance)) {
      ivpf::ik_refine_clearance(m, s.target.position, s.rrt_clearance + 0.01,
                                [&world](const JointVector& x) { return world.clearance(x); }, kin, q);
      err = ivpf::ik_descent(m, s.target.position, target_orientation, kin, q, rot_err, kIkIterations);  // polish: back onto the target exactly
      if (!(err < kAccept)) {
        ++in_collision;
        continue;
      }
    }
    for (int i = 0; i < kinematics::kDof; ++i) {
      if (m.limits[static_cast<std::size_t>(i)].continuous) {
        q[i] = s.start_q[i] + kinematics::wrap_angle(q[i] - s.start_q[i]);
      }
    }
    if (!world.in_limits(q)) {
      ++out_of_limits;
      continue;
    }
    if (!world.valid(q)) {
      ++in_collision;
      continue;
    }
    const double cost = (q - s.start_q).norm();
    if (cost < best_cost) {
      best_cost = cost;
      goal = q;
      position_error_m = err;
      found = true;
    }
  }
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
