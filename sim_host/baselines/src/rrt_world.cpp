// The informed RRT* baseline's world (see rrt_world.hpp).
#include "rrt_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ivpf/world/goal_search.hpp"

namespace sim::baselines::rrt {
namespace {

using kinematics::JointVector;

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

}  // namespace

StaticWorld::StaticWorld(const Scenario& s) : clearance_required_(s.rrt_clearance) {
  world_.set_robot(kinematics::j2n6s200(s.hand, s.fingers));
  world_.set_cell(s.cell);
  for (const ScenarioObstacle& o : s.obstacles) {
    world_.add_obstacle(obstacle_shape_at(o, 0.0));
  }
}

double StaticWorld::clearance(const JointVector& q) { return world_.clearance(q); }

bool StaticWorld::motion_valid(const JointVector& a, const JointVector& b, double* last_valid) {
  ivpf::world::MotionCheck check;
  check.required = clearance_required_;
  check.keep = 0.5 * clearance_required_;
  check.min_step = 1e-6;
  check.max_checks = std::numeric_limits<int>::max();
  const ivpf::world::Motion m = world_.motion(a, b, check);
  checks_ += static_cast<std::size_t>(m.advances);
  if (!m.valid && last_valid != nullptr) {
    *last_valid = m.last_valid;
  }
  return m.valid;
}

void joint_window(const kinematics::Model& m, const JointVector& start, int i, double& lo, double& hi) {
  ivpf::world::GoalSearchOptions window;
  ivpf::world::seed_window(m, start, 0.0, window);
  lo = window.lo[idx(i)];
  hi = window.hi[idx(i)];
}

std::string fmt(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << std::fixed << v;
  return o.str();
}

}  // namespace sim::baselines::rrt
