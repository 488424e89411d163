#pragma once
// The arm against itself and the cell it is mounted in: the distances of the model's self pairs
// (kinematics::Model::self_pairs) and of every moving body to the mounting plane.
//
// The cell is what is known at start-up and always there, exact and never stale:
// - the mounting plane, the half-space z < plane_z under the arm (the base's foot is z = 0);
// - fixed shapes (tables, walls, posts, fixtures): spheres, capsules, boxes in the base frame;
// - keep-out zones: boxes that the arm's moving bodies (or only the hand's, tool_only) must not
//   enter, as Kinova's protection zones.
// The base (link 0) stands in the cell and is measured against none of them. Every layer that
// keeps the arm off itself keeps it off these too (the safety layer's self damper, the planners'
// validity, the goal search, the contact count); the field repels from the fixed shapes, which
// join its obstacles (ivpf/cell_obstacles.hpp), not from the plane or the zones.
//
// Contract: fixed size, no heap, noexcept, no clock.
#include <array>

#include "ivpf/world/bodies.hpp"

namespace ivpf::world {

inline constexpr int kMaxCellShapes = 8;
inline constexpr int kMaxZones = 8;
inline constexpr int kCellNameSize = 32;  // a name's bytes, the terminating zero included

struct CellShape {
  std::array<char, kCellNameSize> name{};
  geometry::Shape shape{};  // placed in the base frame
};

struct Zone {
  std::array<char, kCellNameSize> name{};
  geometry::Box box{};     // in the base frame
  bool tool_only = false;  // only the hand's bodies (link 6) must stay out; else every moving body
};

struct Cell {
  bool mounting_plane = true;  // the half-space z < plane_z is solid
  double plane_z = 0.0;        // [m] in the base frame
  std::array<CellShape, kMaxCellShapes> shapes{};
  int num_shapes = 0;
  std::array<Zone, kMaxZones> zones{};
  int num_zones = 0;
};

// The margin the planners keep from the arm itself and the cell: a configuration whose smallest
// self or cell distance is at most this is not valid (ArmWorld), a goal there is refused.
inline constexpr double kSelfMargin = 0.005;

// What a self or cell distance is between: body `a` and body `b` >= 0, or a cell element b < 0:
// kPlane the mounting plane, cell_shape(k) the cell's shape k, zone(k) its zone k.
inline constexpr int kPlane = -1;
constexpr int cell_shape(int k) noexcept { return -2 - k; }
constexpr int zone(int k) noexcept { return -2 - kMaxCellShapes - k; }
constexpr bool is_cell_shape(int b) noexcept { return b <= cell_shape(0) && b > cell_shape(kMaxCellShapes); }
constexpr bool is_zone(int b) noexcept { return b <= zone(0) && b > zone(kMaxZones); }
constexpr int cell_shape_index(int b) noexcept { return cell_shape(0) - b; }
constexpr int zone_index(int b) noexcept { return zone(0) - b; }

// The cell's elements in order (the plane when on, the shapes, the zones), as the `b` above;
// cell_element(cell, i) for i < cell_elements(cell).
int cell_elements(const Cell& cell) noexcept;
int cell_element(const Cell& cell, int i) noexcept;
// The element's name ("mounting plane", a shape's or a zone's own).
const char* cell_element_name(const Cell& cell, int element) noexcept;
// True when the element keeps `body` of `robot` out: never the base (link 0); a tool-only zone
// only the bodies of link 6; everything else every body.
bool cell_applies(const kinematics::Model& robot, const Cell& cell, int element, int body) noexcept;
// A lower bound of the distance of a body within `bound` to the element (bounding spheres; the
// plane's exact height), for culling.
double cell_gap_bound(const Cell& cell, int element, const Bound& bound) noexcept;
// The signed distance of a placed body to the element (point_a on the body, normal from it
// towards the element). A body or element of unknown kind gives NaN (kInvalidInput).
geometry::DistanceResult cell_distance(const Cell& cell, int element, const geometry::Shape& body) noexcept;
// Why the cell is not valid (a shape or zone count out of range, a non-finite or degenerate shape,
// an unnamed element), or nullptr.
const char* validate(const Cell& cell) noexcept;
// Copies `name` (truncated to kCellNameSize - 1 bytes) into `out`.
void set_name(std::array<char, kCellNameSize>& out, const char* name) noexcept;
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

// The smallest self or cell distance at the placed bodies (+inf with neither): every self pair and
// every cell element against the bodies it applies to. Pairs whose bounding spheres are farther
// apart than the smallest so far are not measured. A failed query counts as -inf.
SelfDistance nearest_self(const kinematics::Model& robot, const Cell& cell, const ArmBodies& bodies) noexcept;

}  // namespace ivpf::world
