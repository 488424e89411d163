// The arm against itself and its cell (see self.hpp).
#include "ivpf/world/self.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

#include "joint_space.hpp"

namespace ivpf::world {

// NOLINTNEXTLINE(bugprone-exception-escape): variant reads of fixed-size Eigen members only.
geometry::DistanceResult plane_distance(const geometry::Shape& body, double plane_z) noexcept {
  geometry::DistanceResult r;
  r.normal = -Vec3::UnitZ();
  Vec3 lowest;
  if (const auto* c = std::get_if<geometry::Capsule>(&body)) {
    lowest = (c->a.z() <= c->b.z() ? c->a : c->b) - c->radius * Vec3::UnitZ();
  } else if (const auto* b = std::get_if<geometry::Box>(&body)) {
    lowest = b->center;
    for (int k = 0; k < 3; ++k) {
      const Vec3 axis = b->rotation.col(k);
      lowest -= (axis.z() >= 0.0 ? 1.0 : -1.0) * b->half_extents[k] * axis;
    }
  } else if (const auto* s = std::get_if<geometry::Sphere>(&body)) {
    lowest = s->center - s->radius * Vec3::UnitZ();
  } else if (const auto* h = std::get_if<geometry::ConvexHull>(&body); h != nullptr && h->count > 0) {
    lowest = h->vertices[0];
    for (int i = 1; i < h->count; ++i) {
      if (h->vertices[at(i)].z() < lowest.z()) lowest = h->vertices[at(i)];
    }
    lowest.z() -= h->radius;
  } else {
    r.distance = std::numeric_limits<double>::quiet_NaN();
    r.status = geometry::DistanceStatus::kInvalidInput;
    return r;
  }
  r.distance = lowest.z() - plane_z;
  r.point_a = lowest;
  r.point_b = Vec3(lowest.x(), lowest.y(), plane_z);
  return r;
}

SelfDistance self_pair_distance(const kinematics::Model& robot, const ArmBodies& bodies, int pair) noexcept {
  const kinematics::SelfPair& p = robot.self_pairs[at(pair)];
  SelfDistance s;
  s.a = p.a;
  s.b = p.b;
  s.result = geometry::distance(bodies.shape[at(p.a)], bodies.shape[at(p.b)]);
  return s;
}

namespace {

bool failed(const geometry::DistanceResult& r) noexcept {
  return !std::isfinite(r.distance) || r.status == geometry::DistanceStatus::kInvalidInput ||
         r.status == geometry::DistanceStatus::kDegenerateInput;
}

}  // namespace

SelfDistance nearest_self(const kinematics::Model& robot, const Cell& cell, const ArmBodies& bodies) noexcept {
  SelfDistance best;
  best.result.distance = kInf;
  auto offer = [&best](int a, int b, const geometry::DistanceResult& r) {
    const double d = failed(r) ? -kInf : r.distance;
    if (d < best.result.distance) {
      best.a = a;
      best.b = b;
      best.result = r;
      best.result.distance = d;
    }
  };
  for (int i = 0; i < robot.num_self_pairs; ++i) {
    const kinematics::SelfPair& p = robot.self_pairs[at(i)];
    const Bound& ba = bodies.bound[at(p.a)];
    const Bound& bb = bodies.bound[at(p.b)];
    if ((ba.center - bb.center).norm() - ba.radius - bb.radius >= best.result.distance) continue;
    offer(p.a, p.b, geometry::distance(bodies.shape[at(p.a)], bodies.shape[at(p.b)]));
  }
  if (cell.mounting_plane) {
    for (int b = 0; b < bodies.count; ++b) {
      if (robot.bodies[at(b)].link == 0) continue;
      const Bound& bb = bodies.bound[at(b)];
      if (bb.center.z() - bb.radius - cell.plane_z >= best.result.distance) continue;
      offer(b, kPlane, plane_distance(bodies.shape[at(b)], cell.plane_z));
    }
  }
  return best;
}

}  // namespace ivpf::world
