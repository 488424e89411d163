#pragma once
// The arm against itself and the cell it is mounted in: the distances of the model's self pairs
// (kinematics::Model::self_pairs) and of every moving body to the mounting plane.
//
// The cell is what is known at start-up and always there: today the mounting plane, the half-space
// z < plane_z under the arm (the base's foot is z = 0). The base (link 0) stands on it and is not
// measured against it.
//
// Contract: fixed size, no heap, noexcept, no clock.
#include "ivpf/world/bodies.hpp"

namespace ivpf::world {

struct Cell {
  bool mounting_plane = true;  // the half-space z < plane_z is solid
  double plane_z = 0.0;        // [m] in the base frame
};

// The margin the planners keep from the arm itself and the cell: a configuration whose smallest
// self or cell distance is at most this is not valid (ArmWorld), a goal there is refused.
inline constexpr double kSelfMargin = 0.005;

// What a self or cell distance is between: body `a` and body `b` (b = kPlane: the mounting plane).
inline constexpr int kPlane = -1;
struct SelfDistance {
  int a = -1;
  int b = kPlane;
  geometry::DistanceResult result{};  // point_a on body a, point_b on b, normal from a towards b
};

// Signed distance of a placed body above the plane z = plane_z (exact: the body's lowest point;
// normal -z). A body of unknown kind gives NaN.
geometry::DistanceResult plane_distance(const geometry::Shape& body, double plane_z) noexcept;

// The distance of self pair `pair` (an index into robot.self_pairs) at the placed bodies.
SelfDistance self_pair_distance(const kinematics::Model& robot, const ArmBodies& bodies, int pair) noexcept;

// The smallest self or cell distance at the placed bodies (+inf with neither): every self pair and,
// with the mounting plane, every body not on link 0. Pairs whose bounding spheres are farther
// apart than the smallest so far are not measured. A failed query counts as -inf.
SelfDistance nearest_self(const kinematics::Model& robot, const Cell& cell, const ArmBodies& bodies) noexcept;

}  // namespace ivpf::world
