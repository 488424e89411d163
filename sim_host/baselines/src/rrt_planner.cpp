// The informed RRT* baseline: ompl::geometric::InformedRRTstar in the 6-D joint space of the
// J2N6S200, validity from the project's distance engine with the obstacles frozen at t = 0 (the
// world and its certified motion check: rrt_world.hpp; the goal by IK: goal_ik.cpp).
#include "sim/baselines/rrt_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "rrt_world.hpp"

namespace sim::baselines {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using kinematics::JointVector;
using kinematics::kDof;
using rrt::fmt;
using rrt::joint_window;
using rrt::StaticWorld;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

JointVector to_joints(const ob::State* st) {
  const auto* v = st->as<ob::RealVectorStateSpace::StateType>();
  JointVector q;
  for (int i = 0; i < kDof; ++i) {
    q[i] = v->values[i];
  }
  return q;
}

void from_joints(const JointVector& q, ob::State* st) {
  auto* v = st->as<ob::RealVectorStateSpace::StateType>();
  for (int i = 0; i < kDof; ++i) {
    v->values[i] = q[i];
  }
}

class CertifiedMotionValidator : public ob::MotionValidator {
 public:
  CertifiedMotionValidator(const ob::SpaceInformationPtr& si, StaticWorld& world)
      : ob::MotionValidator(si), world_(world) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = world_.motion_valid(to_joints(s1), to_joints(s2));
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
    }
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    double t = 1.0;
    const bool ok = world_.motion_valid(to_joints(s1), to_joints(s2), &t);
    if (!ok) {
      if (last_valid.first != nullptr) {
        si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      }
      last_valid.second = t;
      ++invalid_;
    } else {
      ++valid_;
    }
    return ok;
  }

 private:
  StaticWorld& world_;
};

// OMPL's seed is process-wide and can be set once, before any OMPL generator exists.
unsigned ensure_process_seed(unsigned wanted) {
  static std::once_flag once;
  std::call_once(once, [wanted] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(wanted == 0 ? 1U : wanted);  // OMPL refuses 0
  });
  return static_cast<unsigned>(ompl::RNG::getSeed());
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

double rrt_static_clearance(const Scenario& s, const JointVector& q) {
  StaticWorld world(s);
  return world.clearance(q);
}

bool rrt_state_valid(const Scenario& s, const JointVector& q) {
  StaticWorld world(s);
  return world.valid(q);
}

hal::Result<> plan_rrt(const Scenario& s, const RrtOptions& opt, JointPath& path, RrtReport& report) {
  path.waypoints.clear();
  report = RrtReport{};
  report.process_seed = ensure_process_seed(s.rrt_seed);
  report.seed_applied = report.process_seed == (s.rrt_seed == 0 ? 1U : s.rrt_seed);

  StaticWorld world(s);
  const kinematics::Model& m = world.robot();
  if (!world.in_limits(s.start_q)) {
    return hal::failure("RRT*: the start configuration is outside the joint limits");
  }
  const double start_clearance = world.clearance(s.start_q);
  if (!(start_clearance > s.rrt_clearance)) {
    return hal::failure("RRT*: the start configuration is in collision (clearance " + fmt(start_clearance, 4) +
            " m <= rrt_clearance " + fmt(s.rrt_clearance, 4) + " m)");
  }

  const auto t_ik = std::chrono::steady_clock::now();
  JointVector goal;
  const hal::Result<> ik = solve_goal_ik(s, opt.ik_attempts, goal, report.goal_error_m);
  bool have_goal = ik.ok();
  // With an oriented target, "arrived" is d0 < tolerance: when the exact target leaves less than
  // rrt_clearance (the hand in a narrow gap), aim short of it along the approach axis, inside the
  // arrival tolerance.
  for (int k = 1; !have_goal && s.target.has_orientation && k <= 3; ++k) {
    Scenario shifted = s;
    const Vec3 approach = s.target.orientation.normalized().toRotationMatrix().col(2);
    shifted.target.position -= (0.25 * k * s.tolerance) * approach;
    have_goal = solve_goal_ik(shifted, opt.ik_attempts, goal, report.goal_error_m).ok();
    if (have_goal) {
      report.goal_error_m = (0.25 * k * s.tolerance);
    }
  }
  if (!have_goal && s.target.has_orientation) {
    // Last resort: the position alone (the paper's RRT* goal is a point), with the null-space
    // clearance refinement free to turn the hand.
    Scenario position_only = s;
    position_only.target.has_orientation = false;
    have_goal = solve_goal_ik(position_only, opt.ik_attempts, goal, report.goal_error_m).ok();
  }
  if (!have_goal) {
    report.ik_time_s = seconds_since(t_ik);
    return hal::failure("RRT*: " + ik.message());
  }
  report.goal = goal;
  // Narrow passage at the goal: plan to a backed-out configuration, approach along the tool axis.
  const std::vector<JointVector> approach =
      rrt::retreat_chain(world, goal, std::max(0.06, 3.0 * s.rrt_clearance));
  const JointVector& plan_goal = approach.back();
  report.ik_time_s = seconds_since(t_ik);

  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(kDof));
  ob::RealVectorBounds bounds(static_cast<unsigned>(kDof));
  for (int i = 0; i < kDof; ++i) {
    joint_window(m, s.start_q, i, bounds.low[idx(i)], bounds.high[idx(i)]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&world](const ob::State* st) { return world.valid(to_joints(st)); });
  si->setMotionValidator(std::make_shared<CertifiedMotionValidator>(si, world));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::ScopedState<> start(space);
    ob::ScopedState<> target(space);
    from_joints(s.start_q, start.get());
    from_joints(plan_goal, target.get());
    pdef->setStartAndGoalStates(start, target, 1e-6);
  }
  // Stop refining once the path is within 5 % of the straight joint-space line (the lower bound).
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(1.05 * (plan_goal - s.start_q).norm()));
  pdef->setOptimizationObjective(objective);

  auto planner = std::make_shared<og::InformedRRTstar>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();

  const double time_limit = opt.time_limit_s >= 0.0 ? opt.time_limit_s : s.rrt_time;
  const auto t0 = std::chrono::steady_clock::now();
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(time_limit);
  if (opt.max_iterations > 0) {
    const std::size_t max_it = opt.max_iterations;
    const og::InformedRRTstar* p = planner.get();
    ptc = ob::plannerOrTerminationCondition(
        ptc, ob::PlannerTerminationCondition([p, max_it] { return p->numIterations() >= max_it; }));
  }
  const ob::PlannerStatus status = planner->solve(ptc);
  report.iterations = planner->numIterations();
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    report.planning_time_s = seconds_since(t0);
    return hal::failure("RRT*: no path to the IK goal within " + fmt(time_limit, 2) + " s (" +
            std::to_string(report.iterations) + " iterations, status: " + status.asString() + ")");
  }
  og::PathGeometric solution(*pdef->getSolutionPath()->as<og::PathGeometric>());
  if (opt.simplify) {
    og::PathSimplifier simplifier(si);  // no goal given: the end state stays the IK goal
    simplifier.simplify(solution, ob::timedPlannerTerminationCondition(std::max(0.05, 0.25 * time_limit)));
  }
  report.planning_time_s = seconds_since(t0);

  // Waypoints: start, the path's states (last one replaced by the exact goal), interpolated.
  std::vector<JointVector> corners;
  for (std::size_t i = 0; i < solution.getStateCount(); ++i) {
    corners.push_back(to_joints(solution.getState(static_cast<unsigned>(i))));
  }
  if (corners.empty() || (corners.front() - s.start_q).norm() > 1e-9) {
    corners.insert(corners.begin(), s.start_q);
  }
  if ((corners.back() - plan_goal).norm() > 1e-9) {
    corners.push_back(plan_goal);
  } else {
    corners.back() = plan_goal;
  }
  for (std::size_t k = approach.size() - 1; k-- > 0;) {
    corners.push_back(approach[k]);
  }
  const double step = opt.max_waypoint_step > 0.0 ? opt.max_waypoint_step : kInf;
  path.waypoints.push_back(corners.front());
  for (std::size_t i = 1; i < corners.size(); ++i) {
    const JointVector& a = corners[i - 1];
    const JointVector& b = corners[i];
    const double len = (b - a).norm();
    report.path_cost += len;
    if (!world.motion_valid(a, b)) {
      path.waypoints.clear();
      return hal::failure("RRT*: internal error: segment " + std::to_string(i) +
              " of the planned path failed the certified motion check");
    }
    const int n = std::isfinite(step) ? std::max(1, static_cast<int>(std::ceil(len / step))) : 1;
    for (int k = 1; k <= n; ++k) {
      path.waypoints.push_back(a + (static_cast<double>(k) / n) * (b - a));
    }
  }
  return {};
}

hal::Result<> plan_rrt(const Scenario& s, JointPath& path, double& planning_time_s) {
  RrtReport report;
  hal::Result<> planned = plan_rrt(s, RrtOptions{}, path, report);
  planning_time_s = report.planning_time_s;
  return planned;
}

}  // namespace sim::baselines
