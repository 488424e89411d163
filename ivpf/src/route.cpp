// The way round (see route.hpp, docs/route.md): its parameters and status names. The arm world is
// in arm_world.cpp, the planner in route_planner.cpp, the follower in route_follower.cpp.
#include "ivpf/route.hpp"

#include <cmath>
#include <string_view>

namespace ivpf {

namespace {

constexpr const char* kRouteNames[] = {
    "enabled",    "stall_time_s", "stall_progress",   "retry_s",           "clearance",
    "extend_step", "goal_bias",   "max_samples",      "ik_attempts",       "shortcut_rounds",
    "gain",       "lookahead",    "finish_tolerance", "abandon_deviation", "max_speed",
    "planner_latency_s", nullptr};

}  // namespace

const char* const* route_parameter_names() noexcept { return kRouteNames; }

bool set_route_parameter(RouteParameters& p, const char* name, double value) noexcept {
  if (name == nullptr || !std::isfinite(value)) return false;
  const std::string_view n(name);
  auto as_int = [&](int& field) {
    if (!(std::abs(value) < 1e9)) return false;
    field = static_cast<int>(std::lround(value));
    return true;
  };
  if (n == "enabled") p.enabled = value != 0.0;
  else if (n == "stall_time_s") p.stall_time_s = value;
  else if (n == "stall_progress") p.stall_progress = value;
  else if (n == "retry_s") p.retry_s = value;
  else if (n == "clearance") p.clearance = value;
  else if (n == "extend_step") p.extend_step = value;
  else if (n == "goal_bias") p.goal_bias = value;
  else if (n == "max_samples") return as_int(p.max_samples);
  else if (n == "ik_attempts") return as_int(p.ik_attempts);
  else if (n == "shortcut_rounds") return as_int(p.shortcut_rounds);
  else if (n == "gain") p.gain = value;
  else if (n == "lookahead") p.lookahead = value;
  else if (n == "finish_tolerance") p.finish_tolerance = value;
  else if (n == "abandon_deviation") p.abandon_deviation = value;
  else if (n == "max_speed") p.max_speed = value;
  else if (n == "planner_latency_s") p.planner_latency_s = value;
  else return false;
  return true;
}

bool get_route_parameter(const RouteParameters& p, const char* name, double& value) noexcept {
  if (name == nullptr) return false;
  const std::string_view n(name);
  if (n == "enabled") value = p.enabled ? 1.0 : 0.0;
  else if (n == "stall_time_s") value = p.stall_time_s;
  else if (n == "stall_progress") value = p.stall_progress;
  else if (n == "retry_s") value = p.retry_s;
  else if (n == "clearance") value = p.clearance;
  else if (n == "extend_step") value = p.extend_step;
  else if (n == "goal_bias") value = p.goal_bias;
  else if (n == "max_samples") value = p.max_samples;
  else if (n == "ik_attempts") value = p.ik_attempts;
  else if (n == "shortcut_rounds") value = p.shortcut_rounds;
  else if (n == "gain") value = p.gain;
  else if (n == "lookahead") value = p.lookahead;
  else if (n == "finish_tolerance") value = p.finish_tolerance;
  else if (n == "abandon_deviation") value = p.abandon_deviation;
  else if (n == "max_speed") value = p.max_speed;
  else if (n == "planner_latency_s") value = p.planner_latency_s;
  else return false;
  return true;
}

const char* validate(const RouteParameters& p) noexcept {
  if (!(p.stall_time_s > 0.0)) return "route.stall_time_s: must be > 0 s";
  if (!(p.stall_progress > 0.0)) return "route.stall_progress: must be > 0 m";
  if (!(p.retry_s >= 0.0)) return "route.retry_s: must be >= 0 s";
  if (!(p.clearance > 0.0 && p.clearance <= 0.2)) return "route.clearance: must be in (0, 0.2] m";
  if (!(p.extend_step > 0.0 && p.extend_step <= 2.0)) return "route.extend_step: must be in (0, 2] rad";
  if (!(p.goal_bias >= 0.0 && p.goal_bias < 1.0)) return "route.goal_bias: must be in [0, 1)";
  if (p.max_samples < 1 || p.max_samples > 1000000) return "route.max_samples: must be in [1, 1e6]";
  if (p.ik_attempts < 1 || p.ik_attempts > 1000) return "route.ik_attempts: must be in [1, 1000]";
  if (p.shortcut_rounds < 0 || p.shortcut_rounds > 100000) return "route.shortcut_rounds: must be in [0, 1e5]";
  if (!(p.gain > 0.0)) return "route.gain: must be > 0 1/s";
  if (!(p.lookahead > 0.0)) return "route.lookahead: must be > 0 rad";
  if (!(p.finish_tolerance > 0.0)) return "route.finish_tolerance: must be > 0 rad";
  if (!(p.abandon_deviation > p.finish_tolerance)) return "route.abandon_deviation: must exceed finish_tolerance";
  if (!(p.max_speed >= 0.0)) return "route.max_speed: must be >= 0 (0: the field's limits)";
  if (!(p.planner_latency_s >= 0.0)) return "route.planner_latency_s: must be >= 0 s";
  return nullptr;
}

const char* to_string(RouteStatus s) noexcept {
  switch (s) {
    case RouteStatus::kFound:
      return "found";
    case RouteStatus::kNoGoal:
      return "no collision-free goal configuration";
    case RouteStatus::kStartBlocked:
      return "start in contact or outside the joint limits";
    case RouteStatus::kNoPath:
      return "no path within the sample budget";
    case RouteStatus::kTooLong:
      return "route longer than the waypoint table";
    case RouteStatus::kInvalidInput:
      return "invalid request";
  }
  return "?";
}

const char* to_string(FollowStatus s) noexcept {
  switch (s) {
    case FollowStatus::kIdle:
      return "idle";
    case FollowStatus::kFollowing:
      return "following";
    case FollowStatus::kFinished:
      return "finished";
    case FollowStatus::kAbandoned:
      return "abandoned";
  }
  return "?";
}

}  // namespace ivpf
