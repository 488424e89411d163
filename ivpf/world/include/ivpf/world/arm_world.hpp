#pragma once
// The arm against a frozen obstacle list, itself and its cell: its clearance at a configuration
// (the smallest body-obstacle distance) and certified straight-line motion between two
// configurations.
//
// The arm itself and the cell (self.hpp) keep their own margin, kSelfMargin, whatever clearance a
// caller requires from the obstacles: where a self pair or the mounting plane is within it,
// clearance() is that distance less the margin (<= 0), so no caller that requires a positive
// clearance accepts the configuration, and a caller that improves the clearance moves out of it.
//
// Certified, not sampled: along a straight joint-space segment a -> b no point of the arm moves
// faster than L = sum_i |b_i - a_i| R_i per unit of the segment parameter (R_i: lever_arms()).
// Stepping by (clearance - keep) / L (conservative advancement) therefore keeps every
// body-obstacle distance above `keep` on the whole segment, not only at the checked states; the
// self and cell distances, whose two sides may both move, are stepped by (d - kSelfMargin / 2) / 2L.
//
// Contract: fixed size (kMaxObstacles), no heap, noexcept, no clock. Holds its own copy of the
// robot model and scratch for one query at a time (not thread-safe; one per thread).
#include <array>
#include <cstdint>

#include "ivpf/world/bodies.hpp"
#include "ivpf/world/self.hpp"

namespace ivpf::world {

inline constexpr int kMaxObstacles = 16;

// How a certified motion is checked (ArmWorld::motion()).
struct MotionCheck {
  double required = 0.0;     // every checked configuration keeps more than this [m]
  double keep = 0.0;         // ... and every configuration between them more than this (< required)
  double min_step = 1e-9;    // a step of the segment parameter below this fails the motion
  int max_checks = 512;      // clearance queries at most (fails beyond)
  double limit_margin = 0.0; // [rad] every checked configuration inside the position limits by this
};

struct Motion {
  bool valid = false;
  double last_valid = 0.0;  // the segment parameter up to which the motion is known to be safe
  int advances = 0;         // steps taken along the segment
};

class ArmWorld {
 public:
  ArmWorld() noexcept = default;
  // The robot (copied) and its lever arms; the obstacle list is left as it is.
  void set_robot(const kinematics::Model& robot) noexcept;
  // The cell (default: the mounting plane at z = 0).
  void set_cell(const Cell& cell) noexcept { cell_ = cell; }
  void clear_obstacles() noexcept { count_ = 0; }
  // Adds an obstacle as it is now. False (and left out) when it is not a valid shape or the list
  // is full.
  bool add_obstacle(const geometry::Shape& shape) noexcept;

  // Smallest body-obstacle distance at q: -inf for a non-finite q or when the engine fails on a
  // pair, +inf without obstacles; min(that, d_self - kSelfMargin) where the smallest self or cell
  // distance d_self is at most kSelfMargin. Pairs whose bounding spheres are farther apart than the
  // smallest distance so far are not measured (they cannot lower it).
  double clearance(const JointVector& q) noexcept;
  // The smallest self or cell distance at the q of the last clearance() (+inf before any).
  [[nodiscard]] const SelfDistance& last_self() const noexcept { return self_; }
  // Inside the position limits by `margin`, and finite.
  [[nodiscard]] bool in_limits(const JointVector& q, double margin) const noexcept;
  // Conservative advancement along a -> b (see the file comment).
  Motion motion(const JointVector& a, const JointVector& b, const MotionCheck& check) noexcept;
  // motion() with keep = required / 2, at most max_checks queries, the limits without margin.
  bool motion_valid(const JointVector& a, const JointVector& b, double required, int max_checks = 512) noexcept;

  [[nodiscard]] const std::array<double, kinematics::kDof>& lever_arms() const noexcept { return lever_; }
  [[nodiscard]] std::uint64_t checks() const noexcept { return checks_; }  // clearance queries
  [[nodiscard]] const kinematics::Model& robot() const noexcept { return robot_; }
  [[nodiscard]] int obstacle_count() const noexcept { return count_; }

 private:
  kinematics::Model robot_{};
  bool has_robot_ = false;
  Cell cell_{};
  SelfDistance self_{};
  kinematics::Data kin_;
  ArmBodies bodies_;
  std::array<geometry::Shape, kMaxObstacles> obstacles_{};
  std::array<Bound, kMaxObstacles> bounds_{};
  int count_ = 0;
  std::array<double, kinematics::kDof> lever_{};
  std::uint64_t checks_ = 0;
};

}  // namespace ivpf::world
