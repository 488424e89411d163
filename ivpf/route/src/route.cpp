// The way round (see route.hpp, docs/route.md): its parameters and status names. The arm world is
// in arm_world.cpp, the planner in route_planner.cpp, the follower in route_follower.cpp.
#include "ivpf/route/route.hpp"

#include "hal/base/enum_names.hpp"
#include "ivpf/named_fields.hpp"

namespace ivpf::route {

namespace {

constexpr NamedField<RouteParameters> kRouteFields[] = {
    {"enabled", &RouteParameters::enabled},
    {"stall_time_s", &RouteParameters::stall_time_s},
    {"stall_progress", &RouteParameters::stall_progress},
    {"retry_s", &RouteParameters::retry_s},
    {"clearance", &RouteParameters::clearance},
    {"extend_step", &RouteParameters::extend_step},
    {"goal_bias", &RouteParameters::goal_bias},
    {"max_samples", &RouteParameters::max_samples},
    {"ik_attempts", &RouteParameters::ik_attempts},
    {"shortcut_rounds", &RouteParameters::shortcut_rounds},
    {"gain", &RouteParameters::gain},
    {"lookahead", &RouteParameters::lookahead},
    {"finish_tolerance", &RouteParameters::finish_tolerance},
    {"abandon_deviation", &RouteParameters::abandon_deviation},
    {"max_speed", &RouteParameters::max_speed},
    {"planner_latency_s", &RouteParameters::planner_latency_s},
};
constexpr FieldNames kRouteNames{kRouteFields};

}  // namespace

const char* const* route_parameter_names() noexcept { return kRouteNames.names; }

bool set_route_parameter(RouteParameters& p, const char* name, double value) noexcept {
  return set_named(kRouteFields, p, name, value, 1e9);
}

bool get_route_parameter(const RouteParameters& p, const char* name, double& value) noexcept {
  return get_named(kRouteFields, p, name, value);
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
  static constexpr hal::EnumNames<RouteStatus::kInvalidInput> kNames{
      "found", "no collision-free goal configuration", "start in contact or outside the joint limits",
      "no path within the sample budget", "route longer than the waypoint table", "invalid request"};
  return kNames.name(s);
}

const char* to_string(FollowStatus s) noexcept {
  static constexpr hal::EnumNames<FollowStatus::kAbandoned> kNames{"idle", "following", "finished", "abandoned"};
  return kNames.name(s);
}

}  // namespace ivpf::route
