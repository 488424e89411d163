// The broad phase of the step: the link bodies in world, their bounding spheres, and which
// (link body, obstacle) pairs are measured exactly, nearest first; the exact distances are kept
// for the layers under the field (PairDistances).
#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <variant>

#include "ivpf/controller.hpp"
#include "stages.hpp"

namespace ivpf {

namespace {

// The same shape, coefficient for coefficient (what makes a recorded distance reusable).
bool same_shape(const geometry::Shape& x, const geometry::Shape& y) noexcept {
  if (x.index() != y.index()) {
    return false;
  }
  if (const auto* a = std::get_if<geometry::Sphere>(&x)) {
    const auto& b = *std::get_if<geometry::Sphere>(&y);
    return a->center == b.center && a->radius == b.radius;
  }
  if (const auto* a = std::get_if<geometry::Capsule>(&x)) {
    const auto& b = *std::get_if<geometry::Capsule>(&y);
    return a->a == b.a && a->b == b.b && a->radius == b.radius;
  }
  if (const auto* a = std::get_if<geometry::Box>(&x)) {
    const auto& b = *std::get_if<geometry::Box>(&y);
    return a->center == b.center && a->rotation == b.rotation && a->half_extents == b.half_extents;
  }
  const auto* a = std::get_if<geometry::ConvexHull>(&x);
  const auto* b = std::get_if<geometry::ConvexHull>(&y);
  if (a == nullptr || b == nullptr || a->count != b->count || a->radius != b->radius) {
    return false;
  }
  for (int i = 0; i < a->count && i < geometry::kMaxHullVertices; ++i) {
    if (a->vertices[static_cast<std::size_t>(i)] != b->vertices[static_cast<std::size_t>(i)]) {
      return false;
    }
  }
  return true;
}

// A lower bound of the distance between a capsule and a box, tighter than the bounding spheres'
// for a long capsule beside a thin box: along each box axis u (a unit vector), the gap between
// the two shapes' projections, |u . (m - c)| - h - |u . (b - a)| / 2 - r (m the segment's middle).
// Projection on a unit axis shortens no distance, so the largest gap is a lower bound.
double capsule_box_gap(const geometry::Capsule& cap, const geometry::Box& box) noexcept {
  const Vec3 mid = 0.5 * (cap.a + cap.b) - box.center;
  const Vec3 half = 0.5 * (cap.b - cap.a);
  double gap = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const Vec3 u = box.rotation.col(k);
    gap = std::max(gap, std::abs(u.dot(mid)) - box.half_extents[k] - std::abs(u.dot(half)) - cap.radius);
  }
  return gap;
}

// Whether body bi cannot come nearer than `best` (its link's closest distance so far) to an
// obstacle box: its capsule's slab gap is beyond best by a margin far above the rounding of
// either value, so the exact distance, no smaller than the gap, cannot be below best.
bool capsule_beyond(const Data& data, int bi, const geometry::Shape& shape, double best) noexcept {
  const auto* box = std::get_if<geometry::Box>(&shape);
  const auto* cap = std::get_if<geometry::Capsule>(&data.arm.shape[static_cast<std::size_t>(bi)]);
  return box != nullptr && cap != nullptr && capsule_box_gap(*cap, *box) - 1e-9 >= best;
}

}  // namespace

const geometry::DistanceResult* PairDistances::find(int body, int obstacle,
                                                    const geometry::Shape& obstacle_shape) const noexcept {
  if (body < 0 || body >= kinematics::kMaxBodies || obstacle < 0 || obstacle >= kMaxObstacles) {
    return nullptr;
  }
  if ((computed[static_cast<std::size_t>(obstacle)] & (1U << body)) == 0U ||
      !same_shape(shape[static_cast<std::size_t>(obstacle)], obstacle_shape)) {
    return nullptr;
  }
  return &result[static_cast<std::size_t>(obstacle * kinematics::kMaxBodies + body)];
}

void update_link_bodies(const Model& model, Data& data) noexcept {
  data.pairs.clear();  // the bodies move: no recorded distance holds any more
  world::place_bodies(model.robot, data.kin, data.arm);
}

namespace stages {

void nearest_links(const Model& model, Data& data, int j, const geometry::Shape& shape,
                   double rho_0, ObstacleDiagnostics& diag, StepStatus& status,
                   NearestLinks& out) noexcept {
  data.pairs.shape[static_cast<std::size_t>(j)] = shape;
  const world::Bound ob_bound = world::bound_of(shape);
  const int nb = model.robot.num_bodies;
  // Bounding-sphere lower bounds of the distances, sorted (insertion: at most kMaxBodies).
  std::array<double, kinematics::kMaxBodies> lower{};
  std::array<int, kinematics::kMaxBodies> order{};
  for (int bi = 0; bi < nb; ++bi) {
    const world::Bound& bb = data.arm.bound[static_cast<std::size_t>(bi)];
    const double lb = (bb.center - ob_bound.center).norm() - bb.radius - ob_bound.radius;
    int k = bi;
    while (k > 0 && lower[static_cast<std::size_t>(k - 1)] > lb) {
      lower[static_cast<std::size_t>(k)] = lower[static_cast<std::size_t>(k - 1)];
      order[static_cast<std::size_t>(k)] = order[static_cast<std::size_t>(k - 1)];
      --k;
    }
    lower[static_cast<std::size_t>(k)] = lb;
    order[static_cast<std::size_t>(k)] = bi;
  }
  // The closest body of every link; its result is the one recorded in data.pairs.
  out.body.fill(-1);
  out.closest_link = -1;
  double closest = std::numeric_limits<double>::infinity();
  // The distance of each link's closest body so far (valid where out.body has one).
  std::array<double, kinematics::kDof + 1> link_best{};
  for (int k = 0; k < nb; ++k) {
    const int bi = order[static_cast<std::size_t>(k)];
    const double lb = lower[static_cast<std::size_t>(k)];
    if (lb >= rho_0 && lb >= closest) {
      break;  // sorted: every remaining body is at least as far
    }
    const int link = model.robot.bodies[static_cast<std::size_t>(bi)].link;
    const auto li = static_cast<std::size_t>(link);
    // A body no nearer than its link's closest body so far cannot replace it (the comparison
    // below is strict), nor be the obstacle's closest (closest <= that distance): not measured.
    // The result is the one of measuring it. Only a body that validated: one that did not is
    // measured and reported as before. (The safety filter measures a skipped pair itself when
    // it needs it: PairDistances::find gives nullptr for it.)
    // The same for a capsule beside an obstacle box with the tighter bound of their slabs (the
    // hand's finger capsules against a wall, once the hand's box is measured).
    if (out.body[li] >= 0 && data.arm.status[static_cast<std::size_t>(bi)] == geometry::DistanceStatus::kOk &&
        (lb >= link_best[li] || capsule_beyond(data, bi, shape, link_best[li]))) {
      continue;
    }
    // Measured straight into its record in data.pairs (the result is constructed there by the
    // distance engine, no 88-byte copy per pair; the slot holds a trivially destructible value).
    geometry::DistanceResult& d = data.pairs.result[static_cast<std::size_t>(j * kinematics::kMaxBodies + bi)];
    ::new (static_cast<void*>(&d)) geometry::DistanceResult(data.arm.distance(bi, shape));  // shape validated by the caller
    data.pairs.mark(bi, j);
    if (d.status == geometry::DistanceStatus::kInvalidInput ||
        d.status == geometry::DistanceStatus::kDegenerateInput) {
      diag.distance_status = d.status;
      status = StepStatus::kDistanceFailure;
      continue;
    }
    if (out.body[li] < 0 || d.distance < link_best[li]) {
      out.body[li] = bi;
      link_best[li] = d.distance;
    }
    if (d.distance < closest) {
      closest = d.distance;
      out.closest_link = link;
    }
  }
}

}  // namespace stages

}  // namespace ivpf
