#pragma once
// Checks of a scene before it runs: obstacles overlapping the arm at t = 0 (a bad start: `run`
// refuses it, the sweep draws the scene again) and targets that cannot be reached (out of the
// arm's reach, or inside an obstacle: `run` warns).
#include <string>
#include <vector>

#include "hal/base/result.hpp"
#include "kinematics/model.hpp"
#include "sim/scenario.hpp"

namespace sim::sitl {

// One (obstacle, arm body) pair at or below a distance at t = 0.
struct StartOverlap {
  std::string obstacle;  // scenario name
  int link = 0;          // 1..6
  std::string body;      // the model's name of the link body (e.g. "forearm", "palm")
  double distance_m = 0.0;
};

// Every (obstacle, body) pair whose distance at t = 0 with the arm at s.start_q is <= margin_m
// (margin 0: overlapping or touching), in obstacle then body order.
std::vector<StartOverlap> start_overlaps(const Scenario& s, double margin_m = 0.0);

// The arm's bodies that no joint can move: a body is fixed when turning each joint before it
// leaves its shape where it was (the shoulder capsule, on the joint-1 axis, is one). Indices into
// the model's bodies.
std::vector<int> fixed_bodies(const kinematics::Model& robot);

// The first moving obstacle whose path during the scene (sampled every `step_s`) comes within
// margin_m of a fixed body: such a scene has no collision-free motion at all, whatever the arm
// does. False when there is none; else `why` names the obstacle, the body and the time.
bool mover_hits_fixed_body(const Scenario& s, double margin_m, double step_s, std::string& why);
// The step at which `run` and the sweep sample the movers' paths for mover_hits_fixed_body.
inline constexpr double kMoverSampleStep = 0.005;  // s

// An error when some obstacle overlaps the arm at t = 0: the scenario's file, and the first such
// pair ("obstacle 'A' overlaps link 3 (forearm) at the start: distance -0.0120 m") and how many more.
hal::Result<> check_start(const Scenario& s);

// The farthest the tool point can be from the shoulder (the joint-2 axis point (0, 0, D1)): the
// sum of the distances between consecutive DH frame origins from frame 1 to the tool.
double arm_reach_m(const kinematics::Model& robot);
// Distance from the shoulder point to the target.
double target_distance_from_shoulder(const Scenario& s);

// Names of the obstacles whose shape at t = 0 contains the target point (distance <= 0).
std::vector<std::string> obstacles_containing_target(const Scenario& s);

// One message per problem with the target: out of the arm's reach, inside an obstacle. Empty
// when there is none.
std::vector<std::string> target_warnings(const Scenario& s);

}  // namespace sim::sitl
