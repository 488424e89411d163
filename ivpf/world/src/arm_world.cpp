// The arm against a frozen obstacle list: clearance and certified motion (see arm_world.hpp).
#include "ivpf/world/arm_world.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "joint_space.hpp"

namespace ivpf::world {

void ArmWorld::set_robot(const kinematics::Model& robot) noexcept {
  robot_ = robot;
  has_robot_ = true;
  lever_ = world::lever_arms(robot);
}

// NOLINTNEXTLINE(bugprone-exception-escape): variant copies of fixed-size Eigen members only.
bool ArmWorld::add_obstacle(const geometry::Shape& shape) noexcept {
  if (count_ >= kMaxObstacles || geometry::validate(shape) != geometry::DistanceStatus::kOk) return false;
  obstacles_[at(count_)] = shape;
  bounds_[at(count_)] = bound_of(shape);
  ++count_;
  return true;
}

bool ArmWorld::in_limits(const JointVector& q, double margin) const noexcept {
  return has_robot_ && kinematics::within_limits(robot_, q, margin);
}

// NOLINTNEXTLINE(bugprone-exception-escape): see add_obstacle().
double ArmWorld::clearance(const JointVector& q) noexcept {
  self_ = SelfDistance{};
  self_.result.distance = kInf;
  if (!has_robot_ || !q.allFinite()) return -kInf;
  ++checks_;
  kinematics::forward_kinematics(robot_, q, kin_);
  place_bodies(robot_, kin_, bodies_);
  self_ = nearest_self(robot_, cell_, bodies_);
  double d_min = self_.result.distance <= kSelfMargin ? self_.result.distance - kSelfMargin : kInf;
  for (int b = 0; b < robot_.num_bodies; ++b) {
    const Bound& bb = bodies_.bound[at(b)];
    for (int j = 0; j < count_; ++j) {
      const Bound& ob = bounds_[at(j)];
      // A bound farther than the closest pair so far cannot lower the minimum.
      if ((bb.center - ob.center).norm() - bb.radius - ob.radius >= d_min) continue;
      const geometry::DistanceResult r = geometry::distance(bodies_.shape[at(b)], obstacles_[at(j)]);
      const double d = std::isfinite(r.distance) && r.status != geometry::DistanceStatus::kInvalidInput &&
                               r.status != geometry::DistanceStatus::kDegenerateInput
                           ? r.distance
                           : -kInf;
      d_min = std::min(d_min, d);
    }
  }
  return d_min;
}

Motion ArmWorld::motion(const JointVector& a, const JointVector& b, const MotionCheck& check) noexcept {
  const JointVector diff = b - a;
  double speed = 0.0;  // bound of any body point's speed per unit of the segment parameter
  for (int i = 0; i < kDof; ++i) speed += std::abs(diff[i]) * lever_[at(i)];
  Motion m;
  double t = 0.0;
  for (int k = 0; k < check.max_checks; ++k) {
    const JointVector q = a + t * diff;
    const double d = in_limits(q, check.limit_margin) ? clearance(q) : -kInf;
    m.last_valid = t;
    if (!(d > check.required)) return m;
    if (t >= 1.0 || speed == 0.0) {
      m.valid = true;
      return m;
    }
    double step = (d - check.keep) / speed;
    const double d_self = self_.result.distance;
    if (d_self < kInf) step = std::min(step, (d_self - 0.5 * kSelfMargin) / (2.0 * speed));
    if (!(step > check.min_step)) return m;
    t = std::min(1.0, t + step);
    ++m.advances;
  }
  m.last_valid = t;
  return m;
}

bool ArmWorld::motion_valid(const JointVector& a, const JointVector& b, double required, int max_checks) noexcept {
  MotionCheck c;
  c.required = required;
  c.keep = 0.5 * required;
  c.max_checks = max_checks;
  return motion(a, b, c).valid;
}

}  // namespace ivpf::world
