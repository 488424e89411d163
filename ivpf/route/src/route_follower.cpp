// The way round's follower: tracks a planned route in joint space, one command per control cycle,
// at the joint speed limits (see route.hpp, docs/route.md).
#include <algorithm>
#include <cmath>

#include "ivpf/route/route.hpp"
#include "joint_space.hpp"

namespace ivpf::route {

double joint_speed_limit(const RouteParameters& rp, const Model& model, int joint) noexcept {
  const Parameters& p = model.params;
  double vmax = p.speed_scale * model.robot.limits[at(joint)].max_speed;
  if (p.max_joint_speed > 0.0) vmax = std::min(vmax, p.max_joint_speed);
  if (rp.max_speed > 0.0) vmax = std::min(vmax, rp.max_speed);
  return vmax;
}

bool RouteFollower::start(const Route& r) noexcept {
  active_ = r.count >= 1 && r.count <= kMaxRouteWaypoints;
  if (active_) route_ = r;
  segment_ = 0;
  deviation_ = 0.0;
  return active_;
}

FollowStatus RouteFollower::command(const RouteParameters& rp, const Model& model, const JointVector& q,
                                    JointVector& qdot) noexcept {
  qdot.setZero();
  if (!active_) return FollowStatus::kIdle;
  const int last = route_.count - 1;
  const JointVector& goal = route_.waypoints[at(last)];
  if ((goal - q).norm() < rp.finish_tolerance) {
    active_ = false;
    return FollowStatus::kFinished;
  }
  // The closest point of the route from the current segment on (never backwards).
  int best_seg = segment_;
  double best_t = 0.0;
  double best_d = kInf;
  for (int s = segment_; s < std::max(last, 1) && s < route_.count; ++s) {
    const JointVector& a = route_.waypoints[at(s)];
    const JointVector& b = route_.waypoints[at(std::min(s + 1, last))];
    const JointVector ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - q).norm();
    if (d < best_d) {
      best_d = d;
      best_seg = s;
      best_t = t;
    }
    if (d > best_d + rp.lookahead) break;  // far past the closest: stop looking
  }
  segment_ = best_seg;
  deviation_ = best_d;
  if (deviation_ > rp.abandon_deviation) {
    active_ = false;
    return FollowStatus::kAbandoned;
  }
  // The carrot: lookahead along the route from the projection.
  double left = rp.lookahead;
  int s = segment_;
  JointVector from = route_.waypoints[at(s)] +
                     best_t * (route_.waypoints[at(std::min(s + 1, last))] - route_.waypoints[at(s)]);
  JointVector carrot = goal;
  for (; s < last; ++s) {
    const JointVector& b = route_.waypoints[at(s + 1)];
    const double len = (b - from).norm();
    if (len >= left) {
      carrot = from + (left / len) * (b - from);
      break;
    }
    left -= len;
    from = b;
  }
  qdot = rp.gain * (carrot - q);
  // The joint speed limits, direction kept.
  double scale = 1.0;
  for (int i = 0; i < kDof; ++i) {
    const double vmax = joint_speed_limit(rp, model, i);
    const double mag = std::abs(qdot[i]);
    if (mag > vmax) scale = std::min(scale, vmax / mag);
  }
  qdot *= scale;
  return FollowStatus::kFollowing;
}

}  // namespace ivpf::route
