#pragma once
// A simulation scenario: the arm's start, the target, the obstacles and how they move, what to
// measure and how long to run. Loaded from YAML (scenarios/*.yaml; format in docs/scenarios.md).
#include <cstdint>
#include <string>
#include <vector>

#include "hal/obstacle_feed.hpp"
#include "hal/base/result.hpp"
#include "ivpf/controller.hpp"
#include "ivpf/parameters.hpp"
#include "ivpf/route/route.hpp"
#include "ivpf/safety/safety_filter.hpp"
#include "ivpf/world/self.hpp"
#include "kinematics/model.hpp"

namespace sim {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// A waypoint of piecewise-linear obstacle motion.
struct Waypoint {
  double t = 0.0;  // s
  Vec3 position = Vec3::Zero();
};

struct ScenarioObstacle {
  std::string name;  // e.g. "A", "B", "wall"
  int id = 0;
  hal::ObstacleShape type = hal::ObstacleShape::kSphere;
  Vec3 position = Vec3::Zero();      // centre at t = 0 (m, base frame)
  Quat orientation = Quat::Identity();  // box axes / capsule axis (z)
  double radius = 0.0;               // sphere, capsule
  double half_length = 0.0;          // capsule: half the core segment, along the local z axis
  Vec3 size = Vec3::Zero();          // box: full edge lengths (m) along the local axes
  Vec3 velocity = Vec3::Zero();      // constant velocity (m/s) when there are no waypoints
  std::vector<Waypoint> waypoints;   // piecewise-linear motion (held after the last one)
};

// One goal of a task (`targets:`): the fields of `target:`, how long to stay, how fast to go,
// and, for a moving goal, its path (waypoints as obstacles have, held after the last).
struct ScenarioGoal {
  ivpf::Target target;              // position at t = 0 (the first waypoint's when it moves)
  double tolerance = 0.01;          // m
  double dwell_s = 0.0;             // s after the arrival before the next goal
  double speed_scale = 1.0;         // (0, 1]
  std::vector<Waypoint> waypoints;  // empty: the goal does not move
};

// A task's goals at most (the cycle's queue: firmware::cycle::kGoalQueueCapacity).
inline constexpr int kMaxTaskGoals = 32;

// Where goal `g` is at scene time t.
Vec3 goal_position_at(const ScenarioGoal& g, double t) noexcept;

struct Scenario {
  std::string name;
  std::string description;
  std::string file;  // where it was loaded from

  // Robot.
  kinematics::JointVector start_q = kinematics::JointVector::Zero();  // rad
  kinematics::HandModel hand = kinematics::HandModel::kFine;
  kinematics::Fingers fingers = kinematics::Fingers::kTravel;  // robot.fingers: travel | closed
  // The cell the arm is mounted in (`cell:`): the mounting plane, on by default at the base's foot.
  ivpf::world::Cell cell;

  // Target.
  ivpf::Target target;
  double tolerance = 0.01;  // arrival when d0 < tolerance (m)
  // A task (`targets:` instead of `target:`): its goals in order; target and tolerance above are
  // the first goal's. Empty: the single target.
  std::vector<ScenarioGoal> targets;

  std::vector<ScenarioObstacle> obstacles;
  std::string obstacle_a;  // names used for d1 and d2 (empty: none)
  std::string obstacle_b;

  // Simulation.
  double duration = 20.0;      // s
  double control_rate = 250.0; // Hz
  double plant_rate = 1000.0;  // Hz (an integer multiple of the control rate)
  double max_accel = 4.0;      // rad/s^2 of the simulated drives
  double settle_time = 0.0;    // keep running this long after arrival (s)
  // The simulated obstacle sensor of the software-in-the-loop runs (sim::sitl::run_firmware): a list
  // of every obstacle every 1/sensor_rate s, each pose sensor_latency s old when it arrives.
  double sensor_rate = 30.0;   // Hz (the CAN sensor emulator's default)
  double sensor_latency = 0.0; // s
  // Imperfect on request (sim/sensor_model.hpp): latency varies uniformly by +- jitter; Gaussian
  // position and velocity errors (sigma per axis, clipped at 3 sigma); a fraction of lists lost;
  // misses per obstacle per list, in bursts of sensor_miss_burst lists on average; drawn from
  // sensor_seed. The firmware is told the truth (its `sensor:` declaration, with the errors' 3
  // sigma bounds) and sensor_max_accel as the obstacles' declared acceleration.
  double sensor_latency_jitter = 0.0;  // s
  double sensor_noise = 0.0;           // m
  double sensor_velocity_noise = 0.0;  // m/s
  double sensor_dropout = 0.0;         // fraction of lists
  double sensor_miss = 0.0;            // probability per obstacle per list that a burst starts
  double sensor_miss_burst = 3.0;      // lists, on average
  double sensor_max_accel = 0.0;       // m/s^2 declared to the firmware (0: not declared)
  std::uint64_t sensor_seed = 1;

  // Controller parameters: a named base set ("tuned" or "table1") plus overrides; the VPF
  // baseline uses vpf_baseline() with the same overrides where they apply.
  std::string parameter_set = "tuned";
  ivpf::Parameters params;     // IVPF parameters after overrides
  ivpf::Parameters vpf_params; // VPF baseline parameters after overrides
  // The firmware's safety layer in the software-in-the-loop runs (the file's `safety:` mapping;
  // enabled is decided by RunOptions::layers).
  ivpf::safety::SafetyParameters safety;
  // The firmware's way round a stall (the file's `route:` mapping; docs/route.md).
  ivpf::route::RouteParameters route;

  // Informed RRT* (OMPL).
  double rrt_time = 1.0;        // planning time limit (s)
  unsigned rrt_seed = 1;
  double rrt_clearance = 0.005; // validity: every link-obstacle distance above this (m)
};

// Loads and validates a scenario. On failure returns false; `error` names the file, the line and
// the field ("scenarios/x.yaml:12: obstacles[1].radius: must be > 0").
hal::Result<> load_scenario(const std::string& path, Scenario& out);
// The same from text; `file_label` stands for the file in the error.
hal::Result<> parse_scenario(const std::string& yaml_text, const std::string& file_label, Scenario& out);

// Where obstacle `o` is at time t, as the controller's shape (world coordinates), and its
// velocity at t.
ivpf::geometry::Shape obstacle_shape_at(const ScenarioObstacle& o, double t) noexcept;
Vec3 obstacle_position_at(const ScenarioObstacle& o, double t) noexcept;
Vec3 obstacle_velocity_at(const ScenarioObstacle& o, double t) noexcept;

// Sets the numeric controller parameter called `name` (the names of the scenario files'
// planner.overrides, e.g. "k", "rho_01", "max_joint_speed_deg"). False for an unknown name.
bool set_parameter(ivpf::Parameters& p, const std::string& name, double value) noexcept;

// Replaces the IVPF parameters by the named set ("tuned", "table1", "paper"), keeping the scenario's
// choices that are not gains (orientation mode, theta_rob_tar_origin, the joint speed cap); false
// (nothing changed) for another name. The VPF baseline is left as it is.
bool use_parameter_set(Scenario& s, const std::string& name);

// Sets a parameter of the scenario's controller by the name --set and the files use: "safety.X"
// for the safety layer, "route.X" for the way round, "simulation.sensor_X" for the simulated
// sensor (ranges: sensor_problem), anything else as set_parameter() (IVPF and, where it applies, VPF).
bool set_scenario_parameter(Scenario& s, const std::string& name, double value) noexcept;
// Why the scenario's sensor keys are out of range ("must be in [0, 0.9] ..."), with the key in
// `field`; empty when they are not.
std::string sensor_problem(const Scenario& s, std::string& field);

// Index of the obstacle called `name`, or -1.
int find_obstacle(const Scenario& s, const std::string& name) noexcept;

}  // namespace sim
