#pragma once
// The informed RRT* baseline's world (rrt_planner.cpp, goal_ik.cpp): the robot, its link bodies
// and the obstacles where they are at t = 0, with the validity tests the planner and the goal
// search share.
//
// Clearance and certified motion are ivpf::world::ArmWorld's (every link-obstacle distance
// stays above `keep` = rrt_clearance / 2 on a whole checked segment).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "ivpf/world/goal_search.hpp"
#include "sim/scenario.hpp"

namespace sim::baselines::rrt {

// Robot, link bodies and obstacles at t = 0, with scratch for one query at a time.
class StaticWorld {
 public:
  explicit StaticWorld(const Scenario& s);

  // Smallest signed link-obstacle distance at q (a failed query counts as a collision).
  double clearance(const kinematics::JointVector& q);
  bool in_limits(const kinematics::JointVector& q) const { return world_.in_limits(q, 0.0); }
  bool valid(const kinematics::JointVector& q) { return in_limits(q) && clearance(q) > clearance_required_; }

  // Certified straight-line motion a -> b (see the file comment). On failure, `last_valid` is
  // the fraction of the segment known to be safe.
  bool motion_valid(const kinematics::JointVector& a, const kinematics::JointVector& b, double* last_valid = nullptr);

  const kinematics::Model& robot() const { return world_.robot(); }
  ivpf::world::ArmWorld* arm() { return &world_; }
  std::size_t checks() const { return checks_; }

 private:
  ivpf::world::ArmWorld world_;
  double clearance_required_;
  std::size_t checks_ = 0;
};

// The goal search's and the approach chain's IK descents (ivpf::world::ik_descent).
inline constexpr int kIkIterations = 400;

// Window of joint i for the planner: the position limits, or +-pi around the start value for a
// continuous joint.
void joint_window(const kinematics::Model& m, const kinematics::JointVector& start, int i, double& lo, double& hi);

// The approach to a goal in a narrow passage (goal_ik.cpp): backs the tool out along its approach
// axis (-z6), orientation fixed, in 1 cm steps, until the arm has room (clearance >= `room`) or
// 15 cm. Returns the chain goal, q_1, ..., q_K (each segment certified); RRT* then plans to q_K
// and the path ends with the chain reversed, as a pick-and-place planner's approach motion would.
std::vector<kinematics::JointVector> retreat_chain(StaticWorld& world, const kinematics::JointVector& goal,
                                                   double room);

// v in fixed notation with `precision` decimals, for the planner's messages.
std::string fmt(double v, int precision = 3);

}  // namespace sim::baselines::rrt
