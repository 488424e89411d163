#pragma once
// The way round (docs/route.md): when the field stalls short of its target, a joint-space route
// around the obstacles as they stand, followed until the field can take over again.
//
// A potential field is local: a wall between the tool and the target, or a link caught on a box,
// holds it in a local minimum that no tuning removes (the sweeps of docs/results.md measured it).
// The safety layer keeps that stall safe; this module makes it short:
//   - the arm against the obstacles as they stand (world::ArmWorld: clearance, certified
//     straight-line motion) and goal configurations by world::search_goals;
//   - RoutePlanner: bidirectional RRT-Connect in joint space, fixed node pools, a bounded sample
//     count and a seeded generator (the same request gives the same route on every machine),
//     shortcut smoothing;
//   - RouteFollower: tracks the route in joint space, one command per control cycle.
// The follower's command goes through the safety layer like the field's, so obstacles that move
// after the plan are still kept at their stopping distance.
//
// Everything here is fixed size. RoutePlanner holds its trees inline (about 0.5 MB): construct it
// once, off the control thread (the firmware's planner thread; the simulator between cycles).
// Nothing here allocates or throws.
#include <array>
#include <cstdint>

#include "ivpf/controller.hpp"
#include "ivpf/world/goal_search.hpp"

namespace ivpf::route {

inline constexpr int kMaxRouteWaypoints = 64;
inline constexpr int kMaxTreeNodes = 4096;
inline constexpr int kMaxGoals = world::kMaxGoals;

struct RouteParameters {
  bool enabled = true;
  // When to plan: the tool has not come stall_progress closer to the target for stall_time_s.
  double stall_time_s = 0.3;
  double stall_progress = 0.01;  // [m]
  double retry_s = 2.0;          // after a failed or abandoned route, wait this long to plan again
  // The planner.
  double clearance = 0.02;       // [m] every link body keeps this from every obstacle on the route
  double extend_step = 0.35;     // [rad] (infinity norm) longest tree edge
  double goal_bias = 0.1;        // probability of sampling a goal configuration
  int max_samples = 8000;        // RRT-Connect iterations over all goals (the bound of a plan's cost)
  int ik_attempts = 48;          // IK seeds for the goal configurations
  int shortcut_rounds = 200;
  // The follower.
  double gain = 4.0;             // [1/s] joint-space tracking gain
  double lookahead = 0.4;        // [rad] (Euclidean, joint space) carrot ahead of the projection
  double finish_tolerance = 0.03;   // [rad] route done when this close to its last waypoint
  double abandon_deviation = 0.35;  // [rad] pushed this far off the route: abandoned
  double max_speed = 0.0;        // [rad/s] joint speed cap of the follower (0: the field's limits)
  double planner_latency_s = 0.1;  // simulator only: scene time from request to route
};

// The one table of names (as config and scenario files spell them, without "route.").
bool set_route_parameter(RouteParameters& p, const char* name, double value) noexcept;
bool get_route_parameter(const RouteParameters& p, const char* name, double& value) noexcept;
const char* const* route_parameter_names() noexcept;  // nullptr-terminated
const char* validate(const RouteParameters& p) noexcept;  // nullptr when usable

struct Route {
  std::array<kinematics::JointVector, kMaxRouteWaypoints> waypoints{};
  int count = 0;            // 0: no route
  std::uint32_t request = 0;  // the request it answers
};

enum class RouteStatus : std::uint8_t {
  kFound = 0,
  kNoGoal,        // no collision-free IK solution inside the joint limits
  kStartBlocked,  // the start is in contact (closer than 1 mm) or outside the joint limits
  kNoPath,        // the sample budget ran out
  kTooLong,       // found, but more than kMaxRouteWaypoints after smoothing
  kInvalidInput,
};
const char* to_string(RouteStatus s) noexcept;

struct PlanStats {
  RouteStatus status = RouteStatus::kInvalidInput;
  int samples = 0;
  int nodes = 0;
  int goals = 0;
  std::uint64_t checks = 0;   // distance queries
  double length = 0.0;        // [rad] joint-space length of the route
  double duration_s = 0.0;    // what the follower takes for it at the joint speed limits
  double start_clearance = 0.0;
};

// What the control cycle hands to the planner.
struct PlanRequest {
  std::uint32_t id = 0;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  Target target;
  std::array<Obstacle, kMaxObstacles> obstacles{};
  int num_obstacles = 0;
};

class RoutePlanner {
 public:
  // Plans from req.q to a configuration with the tool on req.target. `seed` picks the random
  // sequence (the same request and seed give the same route).
  PlanStats plan(const RouteParameters& rp, const Model& model, const PlanRequest& req, std::uint64_t seed,
                 Route& out) noexcept;

 private:
  struct Node {
    kinematics::JointVector q;
    int parent;        // -1: a root (the start, or a goal)
    double required;   // clearance its children's edges need (less at a root near an obstacle)
  };
  struct Tree {
    std::array<Node, kMaxTreeNodes> nodes;
    int count = 0;
  };
  enum class Extend : std::uint8_t { kTrapped, kAdvanced, kReached };
  class Draw;
  int nearest(const Tree& t, const kinematics::JointVector& q) const noexcept;
  Extend extend(Tree& t, const kinematics::JointVector& target, double step) noexcept;
  int connect(const RouteParameters& rp, int budget, int& meet_a, int& meet_b) noexcept;
  int smooth(const RouteParameters& rp, const Model& model, int meet_a, int meet_b) noexcept;
  double duration(const RouteParameters& rp, const Model& model, int n) const noexcept;
  double next_unit() noexcept;
  kinematics::JointVector sample() noexcept;

  world::ArmWorld world_;
  Tree a_;
  Tree b_;
  std::array<Node, kMaxGoals> goals_{};
  std::array<kinematics::JointVector, static_cast<std::size_t>(kMaxTreeNodes) * 2U> path_{};
  std::array<double, kinematics::kDof> lo_{};
  std::array<double, kinematics::kDof> hi_{};
  std::uint64_t rng_ = 0;
  double required_full_ = 0.0;
};

// The follower's joint speed limit: the field's (speed_scale x the published speed, max_joint_speed),
// capped by route.max_speed.
double joint_speed_limit(const RouteParameters& rp, const Model& model, int joint) noexcept;

enum class FollowStatus : std::uint8_t { kIdle = 0, kFollowing, kFinished, kAbandoned };
const char* to_string(FollowStatus s) noexcept;

class RouteFollower {
 public:
  // Starts following `r` (false, and idle, for an empty route).
  bool start(const Route& r) noexcept;
  void stop() noexcept { active_ = false; }
  [[nodiscard]] bool active() const noexcept { return active_; }
  // The command at q: gain times the way to a point `lookahead` ahead on the route, scaled to
  // the joint speed limits. kFinished / kAbandoned leave qdot zero and the follower idle.
  FollowStatus command(const RouteParameters& rp, const Model& model, const kinematics::JointVector& q,
                       kinematics::JointVector& qdot) noexcept;
  [[nodiscard]] double deviation() const noexcept { return deviation_; }
  [[nodiscard]] int segment() const noexcept { return segment_; }
  [[nodiscard]] const Route& route() const noexcept { return route_; }

 private:
  Route route_;
  int segment_ = 0;
  bool active_ = false;
  double deviation_ = 0.0;
};

}  // namespace ivpf::route
