// ControlCycle's way round a stall (docs/route.md): stall detection, the planner's answers, the
// route follower. Apart from control_cycle.cpp for its size; the same class, the same rules:
// no heap, no exceptions, no I/O.
#include "firmware/cycle/control_cycle.hpp"

namespace firmware::cycle {

void ControlCycle::route_reset(std::uint64_t now_us) noexcept {
  follower_.stop();
  best_d0_ = 0.0;
  best_d0_us_ = 0;
  retry_at_us_ = now_us;
}

// The way round (docs/route.md): stall detection, the planner's answers, the follower. Returns
// what the follower did this cycle; `nominal` becomes the route's command while one is followed.
ivpf::route::FollowStatus ControlCycle::route_update(std::uint64_t now_us, kinematics::JointVector& nominal) noexcept {
  const ivpf::route::RouteParameters& rp = cfg_.route;
  if (!rp.enabled) return ivpf::route::FollowStatus::kIdle;
  const double us = 1e6;  // seconds to the clock's microseconds
  const auto later = [&](double s) { return now_us + static_cast<std::uint64_t>(s * us); };
  while (routes_.pop(reply_)) {
    if (!plan_pending_ || reply_.request != request_id_) continue;  // an answer to an older request
    plan_pending_ = false;
    const bool fits = reply_.count > 0 &&
                      (reply_.waypoints[0] - in_.q).cwiseAbs().maxCoeff() < rp.abandon_deviation &&
                      follower_.start(reply_);
    if (fits) {
      ++counters_.routes_found;
    } else {
      ++counters_.routes_failed;
      retry_at_us_ = later(rp.retry_s);
    }
    best_d0_ = out_.d0;
    best_d0_us_ = now_us;
  }
  // A planner that does not answer within 10 stall times is given up on (and asked again later).
  if (plan_pending_ && now_us > plan_sent_us_ + static_cast<std::uint64_t>(10.0 * rp.stall_time_s * us)) {
    plan_pending_ = false;
    ++counters_.routes_failed;
    retry_at_us_ = later(rp.retry_s);
  }
  if (follower_.active()) {
    kinematics::JointVector q_route;
    // The tool already within the tolerance of the target: the route has done its job (its last
    // waypoint is the goal configuration), the field holds the target from here.
    const ivpf::route::FollowStatus st = out_.d0 < goal_tolerance() ? (follower_.stop(), ivpf::route::FollowStatus::kFinished)
                                                            : follower_.command(rp, model_, in_.q, q_route);
    if (st == ivpf::route::FollowStatus::kFollowing) {
      nominal = q_route;
      ++counters_.route_cycles;
      return st;
    }
    if (st == ivpf::route::FollowStatus::kAbandoned) {
      ++counters_.routes_abandoned;
      retry_at_us_ = later(rp.retry_s);
    } else {
      ++counters_.routes_finished;
    }
    best_d0_ = out_.d0;
    best_d0_us_ = now_us;
    return st;
  }
  // The field commands: a stall is no progress of stall_progress towards the target for
  // stall_time_s, short of the target. Held up by an obstacle that moves (one within the safety
  // layer's influence distance and faster than 2 cm/s) is waiting, not a stall: it passes.
  bool mover_near = false;
  for (int j = 0; j < out_.num_obstacles && j < in_.num_obstacles; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    mover_near = mover_near || (out_.obstacles[jj].rho_b < cfg_.safety.influence_distance &&
                                in_.obstacles[jj].velocity.norm() > 0.02);
  }
  if (best_d0_us_ == 0 || mover_near || out_.d0 < best_d0_ - rp.stall_progress) {
    best_d0_ = out_.d0;
    best_d0_us_ = now_us;
  }
  if (out_.d0 >= goal_tolerance() && !plan_pending_ && now_us >= retry_at_us_ &&
      now_us > best_d0_us_ + static_cast<std::uint64_t>(rp.stall_time_s * us)) {
    request_.id = ++request_id_;
    request_.q = in_.q;
    request_.target = in_.target;
    request_.num_obstacles = in_.num_obstacles;
    for (int j = 0; j < in_.num_obstacles; ++j) request_.obstacles[static_cast<std::size_t>(j)] = in_.obstacles[static_cast<std::size_t>(j)];
    if (plan_requests_.push(request_)) {
      plan_pending_ = true;
      plan_sent_us_ = now_us;
      ++counters_.route_requests;
      ++counters_.goal_stalls;
      goal_event(now_us, GoalEventKind::kStalled, goal_.id);
    }
    best_d0_us_ = now_us;  // the stall clock starts again
  }
  return ivpf::route::FollowStatus::kIdle;
}

}  // namespace firmware::cycle
