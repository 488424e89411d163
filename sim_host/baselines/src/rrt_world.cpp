// The informed RRT* baseline's world (see rrt_world.hpp).
#include "rrt_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ivpf/geometry/distance.hpp"
#include "ivpf/route.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace sim::baselines::rrt {
namespace {

using kinematics::JointVector;
using kinematics::kDof;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

std::size_t idx(int i) { return static_cast<std::size_t>(i); }

}  // namespace

StaticWorld::StaticWorld(const Scenario& s) : clearance_required_(s.rrt_clearance) {
  model_.robot = kinematics::j2n6s200(s.hand);
  for (const ScenarioObstacle& o : s.obstacles) {
    obstacles_.push_back(obstacle_shape_at(o, 0.0));
  }
  lever_ = ivpf::lever_arms(model_.robot);  // R_i (ivpf/route.hpp)
}

double StaticWorld::clearance(const JointVector& q) {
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

bool StaticWorld::motion_valid(const JointVector& a, const JointVector& b, double* last_valid) {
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

void joint_window(const kinematics::Model& m, const JointVector& start, int i, double& lo, double& hi) {
  const kinematics::JointLimit& lim = m.limits[idx(i)];
  if (lim.continuous) {
    lo = start[i] - kPi;
    hi = start[i] + kPi;
  } else {
    lo = lim.lower;
    hi = lim.upper;
  }
}

std::string fmt(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << std::fixed << v;
  return o.str();
}

}  // namespace sim::baselines::rrt
