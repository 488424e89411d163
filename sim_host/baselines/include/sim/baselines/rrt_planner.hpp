#pragma once
// The informed RRT* baseline (OMPL) in detail: the options behind plan_rrt(), the goal
// configuration found by inverse kinematics, and the planner's own validity test.
//
// Determinism: OMPL's random numbers come from one process-wide seed that can be set only once,
// before the first OMPL random number generator exists. The first plan in a process sets it to
// that scenario's rrt_seed; later plans in the same process draw from the same generator, so a
// program that plans the same scenarios in the same order is reproducible run to run, *provided*
// the planner stops after a fixed number of iterations (RrtOptions::max_iterations). With a time
// limit only, the number of iterations, and so the path, depends on the machine's speed.
#include <cstddef>
#include <string>

#include "sim/run_result.hpp"

namespace sim::baselines {

struct RrtOptions {
  double time_limit_s = -1.0;       // < 0: the scenario's rrt_time
  std::size_t max_iterations = 0;   // > 0: also stop after this many planner iterations
  bool simplify = true;             // OMPL's PathSimplifier (shortcutting + B-spline smoothing)
  double max_waypoint_step = 0.05;  // interpolate the result to this joint-space step (rad, L2)
  int ik_attempts = 48;             // IK seeds tried (the first one is s.start_q)
};

struct RrtReport {
  double planning_time_s = 0.0;  // wall time of InformedRRTstar::solve() (+ simplification)
  double ik_time_s = 0.0;
  kinematics::JointVector goal = kinematics::JointVector::Zero();
  double goal_error_m = 0.0;     // |FK(goal) - target| (an oriented target may be aimed short of,
                                 // within its arrival tolerance, when the exact pose has too
                                 // little clearance)
  double path_cost = 0.0;        // joint-space length of the final path (rad)
  std::size_t iterations = 0;    // planner iterations (termination-condition evaluations)
  unsigned process_seed = 0;     // the seed OMPL actually uses in this process
  bool seed_applied = false;     // true when this plan's rrt_seed is that process seed
};

// Informed RRT* (OMPL) from s.start_q to a goal configuration for s.target found by IK, with the
// obstacles where they are at t = 0, with the default options. An error when no path was found.
hal::Result<> plan_rrt(const Scenario& s, JointPath& path, double& planning_time_s);

// Informed RRT* with explicit options (the plan_rrt above uses the defaults).
hal::Result<> plan_rrt(const Scenario& s, const RrtOptions& opt, JointPath& path, RrtReport& report);

// A goal configuration for s.target (position, and orientation when the target has one):
// damped-least-squares IK from s.start_q and from deterministic random seeds; solutions outside
// the joint limits or with clearance <= s.rrt_clearance are rejected, and the valid solution
// nearest to s.start_q wins. Continuous joints are returned within +-pi of their start value.
hal::Result<> solve_goal_ik(const Scenario& s, int attempts, kinematics::JointVector& goal,
                            double& position_error_m);

// The planner's world: the smallest signed distance between the arm's bodies at q and every
// obstacle where it is at t = 0 (+inf with no obstacles).
double rrt_static_clearance(const Scenario& s, const kinematics::JointVector& q);

// The planner's state validity: joint limits, and clearance above s.rrt_clearance.
bool rrt_state_valid(const Scenario& s, const kinematics::JointVector& q);

}  // namespace sim::baselines
