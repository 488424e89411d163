#pragma once
// The arm's bodies at a configuration: every link body of the kinematic model placed in world
// coordinates, with its bounding sphere and its geometry::validate() status. The one place that
// turns a configuration into the shapes the field, the safety layer, the route planner, the
// RRT* baseline, the metrics, the replay and the scene checks measure against.
//
// Contract: fixed size (kinematics::kMaxBodies), no heap, noexcept but bodies_at(), which returns by
// value (about 13 kB, a copy of the shapes' variants: for callers off the control cycle).
#include <array>

#include "ivpf/geometry/distance.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace ivpf::world {

using kinematics::JointVector;
using kinematics::Vec3;

// A bounding sphere (the broad phases' lower bound of a distance).
struct Bound {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
};
Bound bound_of(const geometry::Shape& shape) noexcept;

// The link bodies of the arm at one configuration (world coordinates).
struct ArmBodies {
  std::array<geometry::Shape, kinematics::kMaxBodies> shape{};
  std::array<Bound, kinematics::kMaxBodies> bound{};
  // geometry::validate() of each body: a body found kOk is measured with
  // geometry::distance_prevalidated() (the same result, without checking it per obstacle again).
  std::array<geometry::DistanceStatus, kinematics::kMaxBodies> status{};
  int count = 0;

  // The distance of body `body` to an obstacle shape that geometry::validate() accepted.
  [[nodiscard]] geometry::DistanceResult distance(int body, const geometry::Shape& obstacle) const noexcept {
    const auto b = static_cast<std::size_t>(body);
    return status[b] == geometry::DistanceStatus::kOk ? geometry::distance_prevalidated(shape[b], obstacle)
                                                      : geometry::distance(shape[b], obstacle);
  }
};

// The bodies of `robot` at the configuration whose frames are in `kin` (forward_kinematics()).
// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size Eigen and variant copies only.
void place_bodies(const kinematics::Model& robot, const kinematics::Data& kin, ArmBodies& out) noexcept;

// Forward kinematics at q, then place_bodies().
ArmBodies bodies_at(const kinematics::Model& robot, const JointVector& q);

// The body of `bodies` nearest to `obstacle` (geometry::distance(), every body in order, the
// first of equal distances kept; a failed query, NaN, is left out). body = -1 when none measured.
struct Nearest {
  int body = -1;
  geometry::DistanceResult result{};
};
Nearest nearest_body(const geometry::Shape* bodies, int count, const geometry::Shape& obstacle) noexcept;
inline Nearest nearest_body(const ArmBodies& bodies, const geometry::Shape& obstacle) noexcept {
  return nearest_body(bodies.shape.data(), bodies.count, obstacle);
}

// R_i: an upper bound of the distance from joint i's axis of any point of a body that joint i
// moves (the DH offsets from frame i-1 to the body's link plus the body's extent). No point of the
// arm moves faster than sum_i |dq_i| R_i.
std::array<double, kinematics::kDof> lever_arms(const kinematics::Model& robot) noexcept;

}  // namespace ivpf::world
