#pragma once
// The checks before a goal is accepted (a goal queue's `goto`, `queue`, `stream`, a scenario's
// targets): a goal that fails one is refused by name and nothing moves towards it.
//
//   kNotFinite          a position, orientation or tolerance entry is NaN or infinite
//   kBadTolerance       the tolerance is not in (0, kMaxGoalTolerance]
//   kOrientationNotUnit the orientation quaternion's norm is not 1 (within kUnitTolerance)
//   kInObstacle         the tool point is inside an obstacle or within the tolerance of one
//   kInKeepOut          ... inside a keep-out zone of the cell or within the tolerance of one
//   kInCell             ... below the mounting plane or inside a shape of the cell (a table, a
//                       wall, a post), or within the tolerance of it
//   kUnreachable        no IK solution inside the joint limits (the goal search of
//                       goal_search.hpp, as `ivpf-sim ik` runs it); the closest reachable tool
//                       pose is given
//
// Cheap checks first, the IK last. The obstacles are measured through ivpf::geometry's distance
// queries between the tool point and each shape. Not on the cycle: the search takes milliseconds
// (the firmware checks on its command thread, the simulator when it loads a scenario).
// No heap, noexcept.
#include <cstdint>
#include <span>

#include "ivpf/geometry/shapes.hpp"
#include "ivpf/world/self.hpp"
#include "kinematics/model.hpp"

namespace ivpf::world {

enum class GoalRejection : std::uint8_t {
  kNone = 0,
  kNotFinite,
  kBadTolerance,
  kOrientationNotUnit,
  kInObstacle,
  kInKeepOut,
  kInCell,
  kUnreachable,
};
// The rejection's name, as the command socket and the tools print it ("unreachable", ...).
const char* to_string(GoalRejection r) noexcept;

inline constexpr double kUnitTolerance = 1e-3;     // | |q| - 1 | at most this
inline constexpr double kMaxGoalTolerance = 0.2;   // [m]

struct GoalPose {
  kinematics::Vec3 position = kinematics::Vec3::Zero();
  kinematics::Quat orientation = kinematics::Quat::Identity();  // as given (not normalised)
  bool has_orientation = false;
  double tolerance = 0.01;  // [m]
};

// What the goal is checked against.
struct GoalScene {
  std::span<const geometry::Shape> obstacles;  // as they are now
  // Further keep-out volumes the tool must not be sent into (kInKeepOut, `index` into them).
  std::span<const geometry::Shape> keep_out;
  // The cell (the firmware's and the scenario's `cell:`): its mounting plane and shapes
  // (kInCell), its zones, whole-arm and tool-only alike (kInKeepOut); `element` names which.
  const Cell* cell = nullptr;
};

struct GoalCheckOptions {
  int attempts = 12;                   // IK descents (the first from the start)
  int iterations = 300;                // per descent
  double position_tolerance = 1e-4;    // [m] a descent converged
  double orientation_tolerance = 1e-2; // [rad]
  std::uint64_t seed = 1;              // the drawn seeds' generator
};

struct GoalCheck {
  GoalRejection rejection = GoalRejection::kNone;
  int index = -1;             // kInObstacle / kInKeepOut: which shape of the scene (-1: a cell element)
  int element = 0;            // kInCell / kInKeepOut from the cell: the element (world::kPlane,
                              // cell_shape(k), zone(k)); its name is cell_element_name(cell, element)
  double distance_m = 0.0;    // ... the tool point's distance to it (<= tolerance)
  // kUnreachable: the closest reachable tool pose (the end of a position descent from the start,
  // inside the limits) and how far its point is from the goal.
  kinematics::Vec3 closest_position = kinematics::Vec3::Zero();
  kinematics::Quat closest_orientation = kinematics::Quat::Identity();
  double closest_error_m = 0.0;
  kinematics::JointVector q = kinematics::JointVector::Zero();  // accepted: the IK solution found
  [[nodiscard]] bool accepted() const noexcept { return rejection == GoalRejection::kNone; }
};

// Checks `goal` for `robot` starting at `start`, in `scene`.
GoalCheck check_goal(const kinematics::Model& robot, const kinematics::JointVector& start, const GoalPose& goal,
                     const GoalScene& scene, const GoalCheckOptions& options = {}) noexcept;

}  // namespace ivpf::world
