// The arm against itself and its cell (see self.hpp).
#include "ivpf/world/self.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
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

int cell_elements(const Cell& cell) noexcept {
  return (cell.mounting_plane ? 1 : 0) + std::clamp(cell.num_shapes, 0, kMaxCellShapes) +
         std::clamp(cell.num_zones, 0, kMaxZones);
}

int cell_element(const Cell& cell, int i) noexcept {
  if (cell.mounting_plane) {
    if (i == 0) return kPlane;
    --i;
  }
  const int shapes = std::clamp(cell.num_shapes, 0, kMaxCellShapes);
  return i < shapes ? cell_shape(i) : zone(i - shapes);
}

const char* cell_element_name(const Cell& cell, int element) noexcept {
  if (is_cell_shape(element)) return cell.shapes[at(cell_shape_index(element))].name.data();
  if (is_zone(element)) return cell.zones[at(zone_index(element))].name.data();
  return "mounting plane";
}

bool cell_applies(const kinematics::Model& robot, const Cell& cell, int element, int body) noexcept {
  const int link = robot.bodies[at(body)].link;
  if (link == 0) return false;
  if (is_zone(element) && cell.zones[at(zone_index(element))].tool_only) return link == kinematics::kDof;
  return true;
}

double cell_gap_bound(const Cell& cell, int element, const Bound& bound) noexcept {
  if (element == kPlane) return bound.center.z() - bound.radius - cell.plane_z;
  const Bound e = is_cell_shape(element) ? bound_of(cell.shapes[at(cell_shape_index(element))].shape)
                                         : bound_of(geometry::Shape{cell.zones[at(zone_index(element))].box});
  return (bound.center - e.center).norm() - bound.radius - e.radius;
}

geometry::DistanceResult cell_distance(const Cell& cell, int element, const geometry::Shape& body) noexcept {
  if (element == kPlane) return plane_distance(body, cell.plane_z);
  if (is_cell_shape(element)) return geometry::distance(body, cell.shapes[at(cell_shape_index(element))].shape);
  if (is_zone(element)) return geometry::distance(body, geometry::Shape{cell.zones[at(zone_index(element))].box});
  geometry::DistanceResult r;
  r.distance = std::numeric_limits<double>::quiet_NaN();
  r.status = geometry::DistanceStatus::kInvalidInput;
  return r;
}

namespace {

bool finite_positive(const Vec3& v, int n) noexcept {
  for (int k = 0; k < n; ++k) {
    if (!(std::isfinite(v[k]) && v[k] > 0.0)) return false;
  }
  return true;
}

}  // namespace

// NOLINTNEXTLINE(bugprone-exception-escape): variant reads of fixed-size Eigen members only.
const char* validate(const Cell& cell) noexcept {
  if (!std::isfinite(cell.plane_z)) return "cell.plane_z: must be finite";
  if (cell.num_shapes < 0 || cell.num_shapes > kMaxCellShapes) return "cell.shapes: at most 8 shapes";
  if (cell.num_zones < 0 || cell.num_zones > kMaxZones) return "cell.zones: at most 8 zones";
  for (int k = 0; k < cell.num_shapes; ++k) {
    const CellShape& c = cell.shapes[at(k)];
    if (c.name[0] == '\0') return "cell.shapes: every shape needs a name";
    bool ok = false;
    if (const auto* sp = std::get_if<geometry::Sphere>(&c.shape)) {
      ok = sp->center.allFinite() && std::isfinite(sp->radius) && sp->radius > 0.0;
    } else if (const auto* cp = std::get_if<geometry::Capsule>(&c.shape)) {
      ok = cp->a.allFinite() && cp->b.allFinite() && std::isfinite(cp->radius) && cp->radius > 0.0;
    } else if (const auto* bx = std::get_if<geometry::Box>(&c.shape)) {
      ok = bx->center.allFinite() && bx->rotation.allFinite() && finite_positive(bx->half_extents, 3);
    }
    if (!ok) return "cell.shapes: a shape must be a sphere, capsule or box with finite position and positive sizes";
  }
  for (int k = 0; k < cell.num_zones; ++k) {
    const Zone& z = cell.zones[at(k)];
    if (z.name[0] == '\0') return "cell.zones: every zone needs a name";
    if (!(z.box.center.allFinite() && z.box.rotation.allFinite() && finite_positive(z.box.half_extents, 3))) {
      return "cell.zones: a zone must be a box with finite position and positive sizes";
    }
  }
  return nullptr;
}

void set_name(std::array<char, kCellNameSize>& out, const char* name) noexcept {
  out.fill('\0');
  if (name == nullptr) return;
  for (std::size_t i = 0; i + 1 < out.size() && name[i] != '\0'; ++i) out[i] = name[i];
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
  const int elements = cell_elements(cell);
  for (int e = 0; e < elements; ++e) {
    const int element = cell_element(cell, e);
    for (int b = 0; b < bodies.count; ++b) {
      if (!cell_applies(robot, cell, element, b)) continue;
      if (cell_gap_bound(cell, element, bodies.bound[at(b)]) >= best.result.distance) continue;
      offer(b, element, cell_distance(cell, element, bodies.shape[at(b)]));
    }
  }
  return best;
}

}  // namespace ivpf::world
