// The arm's bodies at a configuration (see bodies.hpp).
#include "ivpf/world/bodies.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "joint_space.hpp"

namespace ivpf::world {

Bound bound_of(const geometry::Shape& shape) noexcept {
  if (const auto* sp = std::get_if<geometry::Sphere>(&shape)) {
    return {sp->center, sp->radius};
  }
  if (const auto* c = std::get_if<geometry::Capsule>(&shape)) {
    return {0.5 * (c->a + c->b), 0.5 * (c->b - c->a).norm() + c->radius};
  }
  if (const auto* b = std::get_if<geometry::Box>(&shape)) {
    return {b->center, b->half_extents.norm()};
  }
  const auto* hp = std::get_if<geometry::ConvexHull>(&shape);
  if (hp == nullptr) {
    return {};
  }
  const geometry::ConvexHull& h = *hp;
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < h.count; ++i) {
    c += h.vertices[at(i)];
  }
  c /= std::max(1, h.count);
  double r = 0.0;
  for (int i = 0; i < h.count; ++i) {
    r = std::max(r, (h.vertices[at(i)] - c).norm());
  }
  return {c, r + h.radius};
}

// Assigning a variant alternative made of fixed-size Eigen members (no allocation, no throwing
// constructor) cannot throw; clang-tidy's analysis cannot see that.
// NOLINTNEXTLINE(bugprone-exception-escape)
void place_bodies(const kinematics::Model& robot, const kinematics::Data& kin, ArmBodies& out) noexcept {
  out.count = robot.num_bodies;
  for (int i = 0; i < robot.num_bodies; ++i) {
    const kinematics::LinkBody& b = robot.bodies[at(i)];
    const kinematics::Iso3& f = kin.frames[at(b.link)];
    if (b.shape == kinematics::BodyShape::kCapsule) {
      out.shape[at(i)] = geometry::Capsule{f * b.a, f * b.b, b.radius};
    } else {
      out.shape[at(i)] = geometry::Box{f * b.a, f.linear() * b.rotation, b.half_extents};
    }
    out.bound[at(i)] = bound_of(out.shape[at(i)]);
    out.status[at(i)] = geometry::validate(out.shape[at(i)]);
  }
}

ArmBodies bodies_at(const kinematics::Model& robot, const JointVector& q) {
  kinematics::Data kin;
  kinematics::forward_kinematics(robot, q, kin);
  ArmBodies out;
  place_bodies(robot, kin, out);
  return out;
}

Nearest nearest_body(const geometry::Shape* bodies, int count, const geometry::Shape& obstacle) noexcept {
  Nearest best;
  best.result.distance = kInf;
  for (int b = 0; b < count; ++b) {
    const geometry::DistanceResult d = geometry::distance(bodies[b], obstacle);  // NOLINT(cppcoreguidelines-pro-bounds-pointer-arithmetic)
    if (std::isfinite(d.distance) && d.distance < best.result.distance) {
      best.body = b;
      best.result = d;
    }
  }
  return best;
}

std::array<double, kDof> lever_arms(const kinematics::Model& robot) noexcept {
  std::array<double, kDof> lever{};
  for (int bi = 0; bi < robot.num_bodies; ++bi) {
    const kinematics::LinkBody& b = robot.bodies[at(bi)];
    const double extent = b.shape == kinematics::BodyShape::kCapsule ? std::max(b.a.norm(), b.b.norm()) + b.radius
                                                                      : b.a.norm() + b.half_extents.norm();
    for (int i = 1; i <= b.link; ++i) {
      double reach = extent;
      for (int k = i; k <= b.link; ++k) {
        const kinematics::DhRow& row = robot.dh[at(k - 1)];
        reach += std::hypot(row.a, row.d);
      }
      lever[at(i - 1)] = std::max(lever[at(i - 1)], reach);
    }
  }
  return lever;
}

}  // namespace ivpf::world
