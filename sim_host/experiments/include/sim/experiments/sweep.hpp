#pragma once
// The randomized sweep behind `ivpf-sim sweep`: scenes built in code from a seed, in eleven
// families, each checked before it runs (no obstacle near the arm at t = 0, a reachable target
// with a collision-free goal configuration, the target outside every obstacle) and drawn again
// when the check fails. docs/results.md describes the families.
#include <string>
#include <vector>

#include "sim/run_result.hpp"

namespace sim::experiments {

enum class SweepFamily {
  kApproachingSphere,  // one 6-10 cm sphere flying at the arm's way at 0.05-0.3 m/s
  kWall,               // a thin box wall across the straight line from the tool to the target
  kClutter,            // 3-8 static spheres (4-8 cm) around the way, none touching the start
  kWallBehind,         // a wall across the way and 1-2 obstacles behind it, off the straight line
  kBetween,            // the target between 2-4 spheres or boxes, 6-10 cm gaps around it
  kRotatedBoxes,       // 2-4 boxes of random size and orientation near the way
  kMovingBoxCapsule,   // one box or capsule crossing the way at 0.05-0.3 m/s
  kSeveralMovers,      // 2-4 spheres, capsules or boxes crossing the way at 0.05-0.3 m/s
  kFastObstacle,       // a sphere crossing the way at 0.6-1.2 m/s (faster than the arm's tool)
  kTableTarget,        // the table (z = 0) as a box, the target 4-12 cm above it, 0-2 blocks on it
  kRandomStart,        // a random start pose within the joint limits, 1-3 static obstacles
  // The task families (a scenario's targets:, the cycle's goal queue), run when asked for by
  // name (SweepConfig::families), never in the round of the eleven above:
  kPickPlace,          // 3-5 goals among 2-4 blocks on the table, 0.2 s dwell each, home at the end
  kFollow,             // one goal moving at 2-10 cm/s for 2-4 s, 0-2 static spheres off its line
  // The arm suite (--suite arm, by name as the task families): the arm against its own body and
  // its cell, no sensed obstacles.
  kNearBase,           // the target 12-30 cm from the base's axis, 2-25 cm over the mounting plane
  kLowTarget,          // the target 35-65 cm out, anywhere in front, 2-8 cm over the mounting plane
  kBehindBase,         // the target behind the base (bearing 130-230 deg), 30-60 cm out, 10-50 cm high
  kFoldedStart,        // a folded start (the tool within 30 cm of the base's axis), a target in front
  kCellShapes,         // a wall and a post as cell shapes across the way, a keep-out zone beside it
};
inline constexpr int kSweepFamilies = 11;       // the round: scene index % 11
inline constexpr int kSweepAllFamilies = 18;    // with the task families and the arm suite's
// Named sets of families for `ivpf-sim sweep --suite`: standard (empty: the round of eleven) and
// arm (near_base, low_target, behind_base, folded_start, cell_shapes).
enum class SweepSuite { kStandard, kArm };
const char* to_string(SweepSuite s) noexcept;
bool parse_sweep_suite(const std::string& s, SweepSuite& out) noexcept;
std::vector<SweepFamily> sweep_suite_families(SweepSuite s);
const char* to_string(SweepFamily f) noexcept;
bool parse_sweep_family(const std::string& s, SweepFamily& out) noexcept;
// Families whose obstacles move.
bool sweep_family_moving(SweepFamily f) noexcept;
// Scene `index` belongs to family index % kSweepFamilies.
SweepFamily sweep_family(int index) noexcept;

// Moving obstacles move at constant velocity through a point of the arm's way and stop 1 m past
// it (waypoints), so that they stay inside the sensor's workspace.

// A sweep scene and how it was drawn.
struct SweepScene {
  Scenario scenario;
  SweepFamily family = SweepFamily::kApproachingSphere;
  int attempts = 1;       // draws until the scene passed sweep_scene_valid()
  bool valid = true;      // false: no valid draw within kSweepMaxAttempts (the last one is kept)
  std::string invalid_reason;
};
inline constexpr int kSweepMaxAttempts = 64;

// Scene `index` of the sweep with `seed`: draw k (k = 0, 1, ...) comes from a generator seeded by
// (seed, index, k) alone, so scene `index` is the same whatever N, the shard or the thread is.
// Start: the Kinova home pose (random for kRandomStart); target: a random point in front of the
// arm; 10 s runs; RRT* 0.3 s.
SweepScene make_sweep_scene(unsigned seed, int index);
// The same for a given family (the task families, or any other out of its round).
SweepScene make_sweep_scene(unsigned seed, int index, SweepFamily family);
Scenario make_sweep_scenario(unsigned seed, int index);  // make_sweep_scene(seed, index).scenario

// The generator's acceptance test. False with `why`:
//   - an obstacle within kSweepStartClearance of the arm at t = 0;
//   - the target inside an obstacle or closer than kSweepTargetClearance to one (at t = 0);
//   - the target out of reach, or no collision-free goal configuration for it (inverse
//     kinematics against the obstacles at t = 0, sim::baselines::solve_goal_ik);
//   - the start already within 15 cm of the target.
bool sweep_scene_valid(const Scenario& s, std::string& why);
inline constexpr double kSweepStartClearance = 0.03;   // m
inline constexpr double kSweepTargetClearance = 0.03;  // m

struct Distribution {
  int count = 0;
  double min = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double max = 0.0;
};
// Nearest-rank percentiles of the finite values (count 0 when there are none).
Distribution distribution(std::vector<double> values);

}  // namespace sim::experiments
