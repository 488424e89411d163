// The informed RRT* baseline: ompl::geometric::InformedRRTstar in the 6-D joint space of the
// J2N6S200, validity from the project's distance engine with the obstacles frozen at t = 0.
//
// Motion validity is certified, not sampled: along a straight joint-space segment no point of
// the arm moves faster than sum_i |dq_i| * R_i, where R_i bounds the distance of every body
// point beyond joint i from joint i's axis (from the model's constants, configuration
// independent). Stepping by (clearance - keep) / L (conservative advancement) therefore keeps
// every link-obstacle distance above `keep` = rrt_clearance / 2 on the whole segment, not just at
// the checked states.
#include "sim/rrt_planner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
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

#include "ivpf/controller.hpp"
#include "ivpf/geometry/distance.hpp"
#include "ivpf/ik.hpp"
#include "ivpf/route.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace sim {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using kinematics::JointVector;
using kinematics::kDof;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr int kIkIterations = 400;  // the goal search's IK descents (ivpf::ik_descent)

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

// The obstacle where it is at t = 0, as a geometry shape (world coordinates).
ivpf::geometry::Shape shape_at_start(const ScenarioObstacle& o) {
  switch (o.type) {
    case ObstacleType::kSphere:
      return ivpf::geometry::Sphere{o.position, o.radius};
    case ObstacleType::kCapsule: {
      const Vec3 axis = o.orientation.normalized() * Vec3(0.0, 0.0, o.half_length);
      return ivpf::geometry::Capsule{o.position - axis, o.position + axis, o.radius};
    }
    case ObstacleType::kBox:
      break;
  }
  return ivpf::geometry::Box{o.position, o.orientation.normalized().toRotationMatrix(),
                             0.5 * o.size};
}

// Robot, link bodies and obstacles at t = 0, with scratch for one query at a time.
class StaticWorld {
 public:
  explicit StaticWorld(const Scenario& s) : clearance_required_(s.rrt_clearance) {
    model_.robot = kinematics::j2n6s200(s.hand);
    for (const ScenarioObstacle& o : s.obstacles) {
      obstacles_.push_back(shape_at_start(o));
    }
    lever_ = ivpf::lever_arms(model_.robot);  // R_i (ivpf/route.hpp)
  }

  // Smallest signed link-obstacle distance at q (NaN from the engine counts as a collision).
  double clearance(const JointVector& q) {
    kinematics::forward_kinematics(model_.robot, q, data_.kin);
    ivpf::update_link_bodies(model_, data_);
    double d_min = kInf;
    for (int b = 0; b < model_.robot.num_bodies; ++b) {
      for (const ivpf::geometry::Shape& o : obstacles_) {
        const ivpf::geometry::DistanceResult r = ivpf::geometry::distance(data_.bodies[idx(b)], o);
        const double d = std::isfinite(r.distance) ? r.distance : -kInf;
        d_min = std::min(d_min, d);
      }
    }
    return d_min;
  }

  bool in_limits(const JointVector& q) const { return kinematics::within_limits(model_.robot, q); }

  bool valid(const JointVector& q) {
    return in_limits(q) && clearance(q) > clearance_required_;
  }

  // Certified straight-line motion a -> b (see the file comment). On failure, `last_valid` is
  // the fraction of the segment known to be safe.
  bool motion_valid(const JointVector& a, const JointVector& b, double* last_valid = nullptr) {
    const JointVector diff = b - a;
    double speed = 0.0;  // bound on any body point's speed per unit of the segment parameter
    for (int i = 0; i < kDof; ++i) {
      speed += std::abs(diff[i]) * lever_[idx(i)];
    }
    const double keep = 0.5 * clearance_required_;
    double t = 0.0;
    for (;;) {
      const JointVector q = a + t * diff;
      const double d = in_limits(q) ? clearance(q) : -kInf;
      if (!(d > clearance_required_)) {
        if (last_valid != nullptr) {
          *last_valid = t;
        }
        return false;
      }
      if (t >= 1.0 || speed == 0.0) {
        return true;
      }
      const double step = (d - keep) / speed;
      if (!(step > 1e-6)) {
        if (last_valid != nullptr) {
          *last_valid = t;
        }
        return false;
      }
      t = std::min(1.0, t + step);
      ++checks_;
    }
  }

  const kinematics::Model& robot() const { return model_.robot; }
  std::size_t checks() const { return checks_; }

 private:
  ivpf::Model model_;
  ivpf::Data data_;
  std::vector<ivpf::geometry::Shape> obstacles_;
  std::array<double, kDof> lever_{};
  double clearance_required_;
  std::size_t checks_ = 0;
};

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

// Window of joint i for the planner: the position limits, or +-pi around the start value for a
// continuous joint.
void joint_window(const kinematics::Model& m, const JointVector& start, int i, double& lo,
                  double& hi) {
  const kinematics::JointLimit& lim = m.limits[idx(i)];
  if (lim.continuous) {
    lo = start[i] - kPi;
    hi = start[i] + kPi;
  } else {
    lo = lim.lower;
    hi = lim.upper;
  }
}

// The approach to a goal in a narrow passage: backs the tool out along its approach axis (-z6),
// orientation fixed, in 1 cm steps, until the arm has room (clearance >= `room`) or 15 cm.
// Returns the chain goal, q_1, ..., q_K (each segment certified); RRT* then plans to q_K and
// the path ends with the chain reversed, as a pick-and-place planner's approach motion would.
std::vector<JointVector> retreat_chain(StaticWorld& world, const JointVector& goal,
                                       double room) {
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

std::string fmt(double v, int precision = 3) {
  std::ostringstream o;
  o.precision(precision);
  o << std::fixed << v;
  return o.str();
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

bool solve_goal_ik(const Scenario& s, int attempts, JointVector& goal, double& position_error_m,
                   std::string& error) {
  StaticWorld world(s);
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
      for (int i = 0; i < kDof; ++i) {
        double lo = 0.0;
        double hi = 0.0;
        joint_window(m, s.start_q, i, lo, hi);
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
    for (int i = 0; i < kDof; ++i) {
      if (m.limits[idx(i)].continuous) {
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
      o << "the target is out of reach (closest approach " << fmt(best_miss, 4) << " m)";
    } else {
      o << reached << " reached it, " << out_of_limits << " outside the joint limits, "
        << in_collision << " with clearance <= " << s.rrt_clearance << " m";
    }
    error = o.str();
  }
  return found;
}

bool plan_rrt(const Scenario& s, const RrtOptions& opt, JointPath& path, RrtReport& report,
              std::string& error) {
  path.waypoints.clear();
  report = RrtReport{};
  report.process_seed = ensure_process_seed(s.rrt_seed);
  report.seed_applied = report.process_seed == (s.rrt_seed == 0 ? 1U : s.rrt_seed);

  StaticWorld world(s);
  const kinematics::Model& m = world.robot();
  if (!world.in_limits(s.start_q)) {
    error = "RRT*: the start configuration is outside the joint limits";
    return false;
  }
  const double start_clearance = world.clearance(s.start_q);
  if (!(start_clearance > s.rrt_clearance)) {
    error = "RRT*: the start configuration is in collision (clearance " + fmt(start_clearance, 4) +
            " m <= rrt_clearance " + fmt(s.rrt_clearance, 4) + " m)";
    return false;
  }

  const auto t_ik = std::chrono::steady_clock::now();
  JointVector goal;
  bool have_goal = solve_goal_ik(s, opt.ik_attempts, goal, report.goal_error_m, error);
  // With an oriented target, "arrived" is d0 < tolerance: when the exact target leaves less than
  // rrt_clearance (the hand in a narrow gap), aim short of it along the approach axis, inside the
  // arrival tolerance.
  for (int k = 1; !have_goal && s.target.has_orientation && k <= 3; ++k) {
    Scenario shifted = s;
    const Vec3 approach = s.target.orientation.normalized().toRotationMatrix().col(2);
    shifted.target.position -= (0.25 * k * s.tolerance) * approach;
    std::string ignored;
    have_goal = solve_goal_ik(shifted, opt.ik_attempts, goal, report.goal_error_m, ignored);
    if (have_goal) {
      report.goal_error_m = (0.25 * k * s.tolerance);
    }
  }
  if (!have_goal && s.target.has_orientation) {
    // Last resort: the position alone (the paper's RRT* goal is a point), with the null-space
    // clearance refinement free to turn the hand.
    Scenario position_only = s;
    position_only.target.has_orientation = false;
    std::string ignored;
    have_goal = solve_goal_ik(position_only, opt.ik_attempts, goal, report.goal_error_m, ignored);
  }
  if (!have_goal) {
    error = "RRT*: " + error;
    report.ik_time_s = seconds_since(t_ik);
    return false;
  }
  error.clear();
  report.goal = goal;
  // Narrow passage at the goal: plan to a backed-out configuration, approach along the tool axis.
  const std::vector<JointVector> approach =
      retreat_chain(world, goal, std::max(0.06, 3.0 * s.rrt_clearance));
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
    error = "RRT*: no path to the IK goal within " + fmt(time_limit, 2) + " s (" +
            std::to_string(report.iterations) + " iterations, status: " + status.asString() + ")";
    return false;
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
      error = "RRT*: internal error: segment " + std::to_string(i) +
              " of the planned path failed the certified motion check";
      return false;
    }
    const int n = std::isfinite(step) ? std::max(1, static_cast<int>(std::ceil(len / step))) : 1;
    for (int k = 1; k <= n; ++k) {
      path.waypoints.push_back(a + (static_cast<double>(k) / n) * (b - a));
    }
  }
  return true;
}

bool plan_rrt(const Scenario& s, JointPath& path, double& planning_time_s, std::string& error) {
  RrtReport report;
  const bool ok = plan_rrt(s, RrtOptions{}, path, report, error);
  planning_time_s = report.planning_time_s;
  return ok;
}

}  // namespace sim
