// The distance engine's general path: GJK on the cores of a pair with a box or a hull, the
// radii subtracted; overlapping cores get the exact SAT penetration (box, segment and point
// cores) or EPA (hulls). Also the reference of the capsule-box and sphere-box closed forms
// (distance_gjk). See docs/distance.md.
#include <cmath>
#include <limits>

#include "checks.hpp"
#include "ivpf/geometry/detail/closed_forms.hpp"
#include "ivpf/geometry/detail/epa.hpp"
#include "ivpf/geometry/detail/gjk.hpp"
#include "ivpf/geometry/detail/support.hpp"

namespace ivpf::geometry {

namespace {

using detail::BoxCore;
using detail::PointCore;
using detail::SegmentCore;

template <class S>
struct Shifted {
  const S& s;
  Vec3 t;
  [[nodiscard]] Vec3 support(const Vec3& d) const noexcept { return s.support(d) + t; }
  [[nodiscard]] Vec3 centre() const noexcept { return s.centre() + t; }
};

// Exact penetration of polytope cores whose Minkowski difference has its face normals among
// `axes` (box-box: 3 + 3 + 9 cross products; segment-box: 3 + 3; point-box: 3). The minimum
// translation is min over those normals n (both signs) of h_A(n) + h_B(-n). Witness points come
// from a GJK on the pair brought into contact.
template <class A, class B>
detail::Penetration sat_penetration(const A& ca, const B& cb, const Vec3* axes, int naxes) noexcept {
  detail::Penetration p;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < naxes; ++i) {
    const double len2 = axes[i].squaredNorm();
    if (!(len2 > 1e-20)) {
      continue;  // parallel edges: no face of A - B
    }
    const Vec3 u = axes[i] / std::sqrt(len2);
    for (int sgn = 0; sgn < 2; ++sgn) {
      const Vec3 n = sgn == 0 ? u : Vec3(-u);
      const double h = n.dot(ca.support(n) - cb.support(-n));
      if (h < best) {
        best = h;
        p.normal = n;
      }
    }
  }
  p.depth = std::fmax(best, 0.0);
  const Shifted<B> moved{cb, p.depth * p.normal};
  const detail::GjkResult g = detail::gjk(ca, moved);
  p.pa = g.pa;
  p.pb = g.pb - p.depth * p.normal;
  p.iterations = g.iterations;
  p.ok = true;
  return p;
}

// GJK on the cores; radii subtracted; overlapping cores go to SAT (naxes > 0) or EPA.
template <class A, class B>
DistanceResult core_distance(const A& ca, double ra, const B& cb, double rb, const Vec3* axes,
                             int naxes) noexcept {
  const detail::GjkResult g = detail::gjk(ca, cb);
  DistanceResult r;
  r.iterations = g.iterations;
  if (g.capped) {
    r.status = DistanceStatus::kIterationCap;
  }
  if (!g.overlap) {
    double dc = 0.0;
    if (detail::unit_direction(g.pb - g.pa, r.normal, dc)) {
      r.distance = dc - ra - rb;
      r.point_a = g.pa + ra * r.normal;
      r.point_b = g.pb - rb * r.normal;
      return r;
    }
  }
  detail::Penetration p;
  if (naxes > 0) {
    p = sat_penetration(ca, cb, axes, naxes);
  } else {
    p = detail::epa(ca, cb, g.simplex);
    r.iterations += p.iterations;
    if (!p.ok || p.capped) {
      r.status = DistanceStatus::kIterationCap;
    }
    if (!p.ok) {
      p.pa = g.pa;
      p.pb = g.pb;
      p.depth = 0.0;
    }
  }
  r.normal = p.normal;
  r.distance = -p.depth - ra - rb;
  r.point_a = p.pa + ra * r.normal;
  r.point_b = p.pb - rb * r.normal;
  return r;
}

DistanceResult capsule_box(const Capsule& a, const Box& b) noexcept {
  const BoxCore cb = detail::core_of(b);
  const Vec3 s = a.b - a.a;
  if (!(s.squaredNorm() > 0.0)) {
    const Vec3 axes[3] = {b.rotation.col(0), b.rotation.col(1), b.rotation.col(2)};
    return core_distance(PointCore{a.a}, a.radius, cb, 0.0, axes, 3);
  }
  const Vec3 axes[6] = {b.rotation.col(0),           b.rotation.col(1),
                        b.rotation.col(2),           s.cross(b.rotation.col(0)),
                        s.cross(b.rotation.col(1)), s.cross(b.rotation.col(2))};
  return core_distance(SegmentCore{a.a, a.b}, a.radius, cb, 0.0, axes, 6);
}

template <class A>
DistanceResult with_hull(const A& ca, double ra, const ConvexHull& b) noexcept {
  return core_distance(ca, ra, detail::core_of(b), b.radius, nullptr, 0);
}

}  // namespace

namespace detail {

DistanceResult unchecked(const Box& a, const Box& b) noexcept {
  Vec3 axes[15];
  for (int i = 0; i < 3; ++i) {
    axes[i] = a.rotation.col(i);
    axes[3 + i] = b.rotation.col(i);
    for (int j = 0; j < 3; ++j) {
      axes[6 + 3 * i + j] = a.rotation.col(i).cross(b.rotation.col(j));
    }
  }
  return core_distance(detail::core_of(a), 0.0, detail::core_of(b), 0.0, axes, 15);
}

DistanceResult unchecked(const Sphere& a, const ConvexHull& b) noexcept {
  return with_hull(PointCore{a.center}, a.radius, b);
}

DistanceResult unchecked(const Capsule& a, const ConvexHull& b) noexcept {
  return with_hull(SegmentCore{a.a, a.b}, a.radius, b);
}

DistanceResult unchecked(const Box& a, const ConvexHull& b) noexcept {
  return with_hull(core_of(a), 0.0, b);
}

DistanceResult unchecked(const ConvexHull& a, const ConvexHull& b) noexcept {
  return with_hull(core_of(a), a.radius, b);
}

}  // namespace detail

namespace {
constexpr auto kWork = [](const auto& a, const auto& b) noexcept { return detail::unchecked(a, b); };
}  // namespace

DistanceResult distance(const Box& a, const Box& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Sphere& a, const ConvexHull& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Capsule& a, const ConvexHull& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Box& a, const ConvexHull& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const ConvexHull& a, const ConvexHull& b) noexcept {
  return detail::checked(a, b, kWork);
}

DistanceResult distance_gjk(const Capsule& a, const Box& b) noexcept {
  return detail::checked(a, b, [](const Capsule& x, const Box& y) noexcept { return capsule_box(x, y); });
}

DistanceResult distance_gjk(const Sphere& a, const Box& b) noexcept {
  return detail::checked(a, b, [](const Sphere& x, const Box& y) noexcept {
    const Vec3 axes[3] = {y.rotation.col(0), y.rotation.col(1), y.rotation.col(2)};
    return core_distance(PointCore{x.center}, x.radius, detail::core_of(y), 0.0, axes, 3);
  });
}

}  // namespace ivpf::geometry
