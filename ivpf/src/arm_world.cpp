// The way round's arm world: the link bodies against a frozen obstacle list, the clearance at a
// configuration and the certified straight-line motion check (see route.hpp, docs/route.md).
#include <algorithm>
#include <cmath>
#include <variant>

#include "ivpf/route.hpp"
#include "joint_space.hpp"

namespace ivpf {

std::array<double, kDof> lever_arms(const kinematics::Model& m) noexcept {
  std::array<double, kDof> lever{};
  for (int bi = 0; bi < m.num_bodies; ++bi) {
    const kinematics::LinkBody& b = m.bodies[at(bi)];
    const double extent = b.shape == kinematics::BodyShape::kCapsule ? std::max(b.a.norm(), b.b.norm()) + b.radius
                                                                      : b.a.norm() + b.half_extents.norm();
    for (int i = 1; i <= b.link; ++i) {
      double reach = extent;
      for (int k = i; k <= b.link; ++k) {
        const kinematics::DhRow& row = m.dh[at(k - 1)];
        reach += std::hypot(row.a, row.d);
      }
      lever[at(i - 1)] = std::max(lever[at(i - 1)], reach);
    }
  }
  return lever;
}

// NOLINTNEXTLINE(bugprone-exception-escape): variant copies of fixed-size Eigen members only.
bool ArmWorld::set(const Model& model, const Obstacle* obstacles, int count) noexcept {
  model_ = &model;
  lever_ = ivpf::lever_arms(model.robot);
  count_ = 0;
  bool all = true;
  const int n = obstacles == nullptr ? 0 : std::clamp(count, 0, kMaxObstacles);
  for (int j = 0; j < n; ++j) {
    const geometry::Shape& s = obstacles[j].shape;  // NOLINT(cppcoreguidelines-pro-bounds-pointer-arithmetic)
    if (geometry::validate(s) != geometry::DistanceStatus::kOk) {
      all = false;
      continue;
    }
    obstacles_[at(count_)] = s;
    bounds_[at(count_)] = bound_of(s);
    ++count_;
  }
  return all;
}

bool ArmWorld::in_limits(const JointVector& q, double margin) const noexcept {
  return model_ != nullptr && kinematics::within_limits(model_->robot, q, margin);
}

// NOLINTNEXTLINE(bugprone-exception-escape): see set().
double ArmWorld::clearance(const JointVector& q) noexcept {
  if (model_ == nullptr || !q.allFinite()) return -kInf;
  ++checks_;
  kinematics::forward_kinematics(model_->robot, q, data_.kin);
  update_link_bodies(*model_, data_);
  double d_min = kInf;
  for (int b = 0; b < model_->robot.num_bodies; ++b) {
    const Bound& bb = data_.body_bounds[at(b)];
    for (int j = 0; j < count_; ++j) {
      const Bound& ob = bounds_[at(j)];
      // A bound farther than the closest pair so far cannot lower the minimum.
      if ((bb.center - ob.center).norm() - bb.radius - ob.radius >= d_min) continue;
      const geometry::DistanceResult r = geometry::distance(data_.bodies[at(b)], obstacles_[at(j)]);
      const double d = std::isfinite(r.distance) && r.status != geometry::DistanceStatus::kInvalidInput &&
                               r.status != geometry::DistanceStatus::kDegenerateInput
                           ? r.distance
                           : -kInf;
      d_min = std::min(d_min, d);
    }
  }
  return d_min;
}

bool ArmWorld::motion_valid(const JointVector& a, const JointVector& b, double required, int max_checks) noexcept {
  const JointVector diff = b - a;
  double speed = 0.0;  // bound of any body point's speed per unit of the segment parameter
  for (int i = 0; i < kDof; ++i) speed += std::abs(diff[i]) * lever_[at(i)];
  const double keep = 0.5 * required;
  double t = 0.0;
  for (int k = 0; k < max_checks; ++k) {
    const JointVector q = a + t * diff;
    const double d = in_limits(q, 0.0) ? clearance(q) : -kInf;
    if (!(d > required)) return false;
    if (t >= 1.0 || speed == 0.0) return true;
    const double step = (d - keep) / speed;
    if (!(step > 1e-9)) return false;
    t = std::min(1.0, t + step);
  }
  return false;
}

}  // namespace ivpf
