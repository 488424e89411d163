#pragma once
// A simulated run's record, whatever ran it: the planner and the firmware layers it went through,
// the sampled series, the contacts, the paper's metrics and the layers' counts; and the joint-space
// path an open-loop run executes. Plain values (std::string and std::vector members allocate);
// to_string and parse_* neither allocate nor throw.
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace sim {

enum class Planner { kIvpf, kVpf, kRrt };
const char* to_string(Planner p) noexcept;
bool parse_planner(const std::string& s, Planner& out) noexcept;

// Which layers of the firmware's cycle a controller run goes through (docs/safety.md):
//   kField:    ivpf::step alone (the paper's method, no firmware), for comparison;
//   kFirmware: firmware::ControlCycle with the safety layer switched off (tracker, watchdogs,
//              separation monitor);
//   kFull:     firmware::ControlCycle with every layer: field, safety layer, monitor (default).
enum class Layers { kField, kFirmware, kFull };
const char* to_string(Layers l) noexcept;
bool parse_layers(const std::string& s, Layers& out) noexcept;

// One control cycle's record (the CSV time series).
struct Sample {
  double t = 0.0;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  kinematics::JointVector qdot = kinematics::JointVector::Zero();  // commanded
  Vec3 ee = Vec3::Zero();
  double d0 = 0.0;  // end effector to target
  double d1 = 0.0;  // arm to obstacle A (inf when none)
  double d2 = 0.0;  // arm to obstacle B
  double d_min = 0.0;  // arm to any obstacle
  bool tangential = false;
  double lambda = 0.0;
  double v_att = 0.0;  // |attractive linear velocity|
  int repulsive_pairs = 0;
  // What the firmware's layers did to this cycle's command (all false with Layers::kField).
  bool safety_active = false;      // the safety layer changed the field's command
  bool safety_stop = false;        // no safe command existed: the layer braked the arm
  bool monitor_limited = false;    // the separation monitor scaled the command down
  bool contact = false;            // some link-obstacle distance <= 0 at this sample
};

// One contact: an interval of samples in which a (link, obstacle) pair is at distance <= 0,
// recorded at its first sample.
struct Contact {
  double t = 0.0;
  std::string obstacle;            // scenario name; "self: A / B" for the arm's bodies A and B,
                                   // "mounting plane", "cell: NAME" or "zone: NAME" for the cell
  int link = 0;                    // 0..6 (the link of the arm body that touched; a self contact: A's)
  bool obstacle_static = true;     // the obstacle does not move at any time in the scenario
  double approach_speed_m_s = 0.0; // the arm's own speed at the contact point along the normal
                                   // towards the obstacle (> 0: approaching), from the drives'
                                   // actual joint velocities
  double depth_m = 0.0;            // -distance at that sample
};

// Cycles in which each layer limited the command (docs/safety.md).
struct LayerCounts {
  int cycles = 0;                  // control cycles run (running state)
  int limits = 0;                  // the field's own speed / position limits cut the command
  int safety_active = 0;           // the safety layer changed the command
  int safety_evade = 0;            // ... and of those, movers faster than the arm: it retreated
  int safety_stop = 0;             // ... and of those, no safe command existed: braking
  int monitor_limited = 0;         // the separation monitor scaled the command down
  double min_monitor_scale = 1.0;
  int faults = 0;                  // firmware faults (watchdogs); the run ends in a stop
  std::string first_fault;         // its cause, empty when none
  // The way round a stall (docs/route.md).
  int route_plans = 0;             // stalls planned
  int routes_found = 0;            // routes the firmware started following
  int routes_abandoned = 0;
  int route_cycles = 0;            // cycles a route gave the nominal command
  long long route_samples = 0;     // planner iterations, over all plans
  std::string route_failure;       // why the first failed plan failed, empty when none
};

// One goal of a task (a scenario's `targets:`): from the cycle that started it to its arrival.
struct LegMetrics {
  bool arrived = false;
  double start_s = -1.0;          // scene time the cycle took the goal (-1: never)
  double time_s = -1.0;           // from its start to its arrival (-1: never arrived)
  double min_distance_m = 0.0;    // to any obstacle while it was the goal
  int contacts = 0;               // contacts that began while it was the goal
};

struct Metrics {
  bool arrived = false;           // a task: every leg arrived
  double time_s = -1.0;           // first time d0 < tolerance (-1: never)
  bool collision = false;
  double collision_time_s = -1.0; // first time any link-obstacle distance <= 0
  std::string collision_with;     // obstacle name
  double min_d1_m = 0.0;
  double min_d2_m = 0.0;
  double min_distance_m = 0.0;    // to any obstacle
  double min_self_distance_m = 0.0;  // of any self pair, or of a body to the mounting plane
  double final_d0_m = 0.0;
  double path_length_m = 0.0;     // end-effector path length
  double peak_joint_speed = 0.0;  // rad/s, largest |qdot_i| actually reached
  double jerk_cost = 0.0;         // integral of |d^3 q / dt^3|^2 dt (rad^2/s^5)
  double planning_time_s = 0.0;   // RRT* only
  bool planning_failed = false;
  std::string note;               // e.g. why a planner failed
  // Contact accounting (every contact, and the three counts of docs/safety.md).
  std::vector<Contact> contacts;
  int contacts_static = 0;        // with an obstacle that never moves (the mounting plane included)
  int contacts_self = 0;          // of the arm with itself (a self pair, kinematics::Model::self_pairs)
  int contacts_approaching = 0;   // the arm moving towards the obstacle faster than 1 cm/s
  int contacts_stopped = 0;       // the arm stopped or retreating (approach <= 1 cm/s)
  Layers layers = Layers::kField; // what the run went through
  LayerCounts layer_counts;
  std::vector<LegMetrics> legs;   // a task's goals in order (empty: a single target)
};

// Approach speeds above this count a contact as "the arm drove into it".
inline constexpr double kContactApproachThreshold = 0.01;  // m/s

struct RunResult {
  std::string scenario;
  Planner planner = Planner::kIvpf;
  Metrics metrics;
  std::vector<Sample> series;
};

// A joint-space path (RRT*'s output), executed open loop by sim::sitl::execute_path().
struct JointPath {
  std::vector<kinematics::JointVector> waypoints;
};

}  // namespace sim
