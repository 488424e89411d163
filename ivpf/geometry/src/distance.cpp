// The distance engine: input checks, closed forms on swept-sphere cores, GJK for boxes and hulls,
// exact SAT penetration for box/segment/point cores and EPA for hulls. See docs/distance.md.
#include "ivpf/geometry/distance.hpp"

#include <cmath>
#include <limits>

#include "ivpf/geometry/detail/closed_forms.hpp"
#include "ivpf/geometry/detail/epa.hpp"
#include "ivpf/geometry/detail/gjk.hpp"
#include "ivpf/geometry/detail/segment_box.hpp"
#include "ivpf/geometry/detail/support.hpp"

namespace ivpf::geometry {

const char* to_string(DistanceStatus s) noexcept {
  switch (s) {
    case DistanceStatus::kOk:
      return "ok";
    case DistanceStatus::kDegenerateInput:
      return "degenerate_input";
    case DistanceStatus::kInvalidInput:
      return "invalid_input";
    case DistanceStatus::kIterationCap:
      return "iteration_cap";
  }
  return "unknown";
}

namespace {

using detail::BoxCore;
using detail::HullCore;
using detail::PointCore;
using detail::SegmentCore;

constexpr double kRotationTolerance = 1e-6;

// Coordinates and sizes beyond this (m) are out of range: finite, but squared distances of such
// values overflow (a fuzzer found a sphere at z = -5e303 giving an infinite distance).
constexpr double kMaxMagnitude = 1e6;

bool in_range(const Vec3& v) noexcept {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxMagnitude;
}

DistanceStatus check_radius(double r) noexcept {
  if (!std::isfinite(r) || r > kMaxMagnitude) {
    return DistanceStatus::kInvalidInput;
  }
  return r < 0.0 ? DistanceStatus::kDegenerateInput : DistanceStatus::kOk;
}

DistanceStatus check(const Sphere& s) noexcept {
  if (!in_range(s.center)) {
    return DistanceStatus::kInvalidInput;
  }
  return check_radius(s.radius);
}

DistanceStatus check(const Capsule& c) noexcept {
  if (!in_range(c.a) || !in_range(c.b)) {
    return DistanceStatus::kInvalidInput;
  }
  return check_radius(c.radius);
}

DistanceStatus check(const Box& b) noexcept {
  if (!in_range(b.center) || !b.rotation.allFinite() || !in_range(b.half_extents)) {
    return DistanceStatus::kInvalidInput;
  }
  if (b.half_extents.minCoeff() < 0.0) {
    return DistanceStatus::kDegenerateInput;
  }
  const Mat3 e = b.rotation.transpose() * b.rotation - Mat3::Identity();
  if (e.cwiseAbs().maxCoeff() > kRotationTolerance) {
    return DistanceStatus::kDegenerateInput;
  }
  return DistanceStatus::kOk;
}

DistanceStatus check(const ConvexHull& h) noexcept {
  if (h.count < 1 || h.count > kMaxHullVertices) {
    return DistanceStatus::kDegenerateInput;
  }
  for (int i = 0; i < h.count; ++i) {
    if (!in_range(h.vertices[static_cast<std::size_t>(i)])) {
      return DistanceStatus::kInvalidInput;
    }
  }
  return check_radius(h.radius);
}

// The worse of two statuses (invalid beats degenerate beats ok).
DistanceStatus worst(DistanceStatus a, DistanceStatus b) noexcept {
  if (a == DistanceStatus::kInvalidInput || b == DistanceStatus::kInvalidInput) {
    return DistanceStatus::kInvalidInput;
  }
  if (a == DistanceStatus::kDegenerateInput || b == DistanceStatus::kDegenerateInput) {
    return DistanceStatus::kDegenerateInput;
  }
  return DistanceStatus::kOk;
}

DistanceResult rejected(DistanceStatus s) noexcept {
  DistanceResult r;
  r.distance = std::numeric_limits<double>::quiet_NaN();
  r.status = s;
  return r;
}

// Two swept points: cores pa (radius ra) and pb (radius rb); `fallback()` gives the normal used
// when the cores coincide (then any direction is a minimum translation, and the depth ra + rb is
// exact). It is called only then: the capsules' fallbacks cost a normalisation each.
template <class Fallback>
DistanceResult swept_points(const Vec3& pa, double ra, const Vec3& pb, double rb,
                            const Fallback& fallback) noexcept {
  DistanceResult r;
  double len = 0.0;
  if (!detail::unit_direction(pb - pa, r.normal, len)) {
    r.normal = fallback();
  }
  r.distance = len - ra - rb;
  r.point_a = pa + ra * r.normal;
  r.point_b = pb - rb * r.normal;
  return r;
}

DistanceResult flipped(DistanceResult r) noexcept {
  std::swap(r.point_a, r.point_b);
  r.normal = -r.normal;
  return r;
}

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

// Segment-box in closed form (detail/segment_box.hpp), in the box's frame: separated, the closest
// points and the normal along their difference; core overlap (the segment meets the box), the
// SAT depth over the same six axes as capsule_box() and the witness points where the segment,
// moved out by that depth, touches the box. Same conventions as the general path, which stays
// the reference (distance_gjk) and the path of every other pair.
DistanceResult capsule_box_closed(const Capsule& a, const Box& b) noexcept {
  const Mat3& rot = b.rotation;
  const Vec3& h = b.half_extents;
  const Vec3 s = a.b - a.a;
  const Vec3 p0 = rot.transpose() * (a.a - b.center);
  const Vec3 u = rot.transpose() * s;
  DistanceResult r;
  if (!detail::segment_box_intersects(p0, u, h)) {
    const double t = detail::segment_box_parameter(p0, u, h);
    const Vec3 q = p0 + t * u;
    const Vec3 c = q.cwiseMax(-h).cwiseMin(h);
    Vec3 n_box;
    double dc = 0.0;
    if (detail::unit_direction(c - q, n_box, dc)) {
      r.normal = rot * n_box;
      r.distance = dc - a.radius;
      r.point_a = a.a + t * s + a.radius * r.normal;
      r.point_b = b.center + rot * c;
      return r;
    }
  }
  double depth = 0.0;
  Vec3 n = Vec3::UnitX();
  detail::segment_box_sat(p0, u, h, depth, n);
  const Vec3 p0_out = p0 - depth * n;  // the segment moved out of the box: touching
  const double t = detail::segment_box_parameter(p0_out, u, h);
  const Vec3 c = (p0_out + t * u).cwiseMax(-h).cwiseMin(h);
  r.normal = rot * n;
  r.distance = -depth - a.radius;
  r.point_a = a.a + t * s + a.radius * r.normal;
  r.point_b = b.center + rot * c;
  return r;
}

template <class A>
DistanceResult with_hull(const A& ca, double ra, const ConvexHull& b) noexcept {
  return core_distance(ca, ra, detail::core_of(b), b.radius, nullptr, 0);
}

}  // namespace

DistanceStatus validate(const Shape& s) noexcept {
  if (const auto* p = std::get_if<Sphere>(&s)) {
    return check(*p);
  }
  if (const auto* p = std::get_if<Capsule>(&s)) {
    return check(*p);
  }
  if (const auto* p = std::get_if<Box>(&s)) {
    return check(*p);
  }
  if (const auto* p = std::get_if<ConvexHull>(&s)) {
    return check(*p);
  }
  return DistanceStatus::kDegenerateInput;
}

namespace {
// The work of distance(const Sphere&, const Sphere&) on inputs already checked.
DistanceResult unchecked(const Sphere& a, const Sphere& b) noexcept {
  return swept_points(a.center, a.radius, b.center, b.radius, [] { return Vec3(Vec3::UnitX()); });
}
}  // namespace

DistanceResult distance(const Sphere& a, const Sphere& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Capsule&, const Sphere&) on inputs already checked.
DistanceResult unchecked(const Capsule& a, const Sphere& b) noexcept {
  const Vec3 q = detail::closest_on_segment(a.a, a.b, b.center);
  return swept_points(q, a.radius, b.center, b.radius, [&a] { return detail::any_perpendicular(a.b - a.a); });
}
}  // namespace

DistanceResult distance(const Capsule& a, const Sphere& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Capsule&, const Capsule&) on inputs already checked.
DistanceResult unchecked(const Capsule& a, const Capsule& b) noexcept {
  Vec3 p;
  Vec3 q;
  detail::closest_segment_segment(a.a, a.b, b.a, b.b, p, q);
  return swept_points(p, a.radius, q, b.radius, [&a, &b] {
    const Vec3 u = a.b - a.a;
    Vec3 n;
    double cl = 0.0;
    return detail::unit_direction(u.cross(b.b - b.a), n, cl)
               ? n
               : detail::any_perpendicular(u.squaredNorm() > 0.0 ? u : Vec3(b.b - b.a));
  });
}
}  // namespace

DistanceResult distance(const Capsule& a, const Capsule& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Capsule&, const Box&) on inputs already checked.
DistanceResult unchecked(const Capsule& a, const Box& b) noexcept {
  return capsule_box_closed(a, b);
}
}  // namespace

DistanceResult distance(const Capsule& a, const Box& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

DistanceResult distance_gjk(const Capsule& a, const Box& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return capsule_box(a, b);
}

DistanceResult distance_gjk(const Sphere& a, const Box& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  const Vec3 axes[3] = {b.rotation.col(0), b.rotation.col(1), b.rotation.col(2)};
  return core_distance(PointCore{a.center}, a.radius, detail::core_of(b), 0.0, axes, 3);
}

// Point-box in closed form (clamp in the box frame; inside: the nearest face), which is exact and
// several times cheaper than GJK on a point core.
namespace {
// The work of distance(const Sphere&, const Box&) on inputs already checked.
DistanceResult unchecked(const Sphere& a, const Box& b) noexcept {
  const Vec3 l = b.rotation.transpose() * (a.center - b.center);
  const Vec3& h = b.half_extents;
  if (std::fabs(l.x()) <= h.x() && std::fabs(l.y()) <= h.y() && std::fabs(l.z()) <= h.z()) {
    int axis = 0;
    double depth = h.x() - std::fabs(l.x());
    for (int i = 1; i < 3; ++i) {
      const double di = h[i] - std::fabs(l[i]);
      if (di < depth) {
        depth = di;
        axis = i;
      }
    }
    const double sgn = l[axis] >= 0.0 ? 1.0 : -1.0;
    Vec3 q = l;
    q[axis] = sgn * h[axis];
    DistanceResult r;
    r.normal = -sgn * b.rotation.col(axis);
    r.distance = -depth - a.radius;
    r.point_a = a.center + a.radius * r.normal;
    r.point_b = b.center + b.rotation * q;
    return r;
  }
  const Vec3 q = l.cwiseMax(-h).cwiseMin(h);
  return swept_points(a.center, a.radius, Vec3(b.center + b.rotation * q), 0.0, [] { return Vec3(Vec3::UnitX()); });
}
}  // namespace

DistanceResult distance(const Sphere& a, const Box& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Box&, const Box&) on inputs already checked.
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
}  // namespace

DistanceResult distance(const Box& a, const Box& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Sphere&, const ConvexHull&) on inputs already checked.
DistanceResult unchecked(const Sphere& a, const ConvexHull& b) noexcept {
  return with_hull(PointCore{a.center}, a.radius, b);
}
}  // namespace

DistanceResult distance(const Sphere& a, const ConvexHull& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Capsule&, const ConvexHull&) on inputs already checked.
DistanceResult unchecked(const Capsule& a, const ConvexHull& b) noexcept {
  return with_hull(SegmentCore{a.a, a.b}, a.radius, b);
}
}  // namespace

DistanceResult distance(const Capsule& a, const ConvexHull& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const Box&, const ConvexHull&) on inputs already checked.
DistanceResult unchecked(const Box& a, const ConvexHull& b) noexcept {
  return with_hull(detail::core_of(a), 0.0, b);
}
}  // namespace

DistanceResult distance(const Box& a, const ConvexHull& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The work of distance(const ConvexHull&, const ConvexHull&) on inputs already checked.
DistanceResult unchecked(const ConvexHull& a, const ConvexHull& b) noexcept {
  return with_hull(detail::core_of(a), a.radius, b);
}
}  // namespace

DistanceResult distance(const ConvexHull& a, const ConvexHull& b) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return unchecked(a, b);
}

namespace {
// The variant dispatch of distance(Shape, Shape); `Checked` selects the typed entry points (which
// check their inputs) or their unchecked work.
template <bool Checked, class A, class B>
DistanceResult typed(const A& a, const B& b) noexcept {
  if constexpr (Checked) {
    return distance(a, b);
  } else {
    return unchecked(a, b);
  }
}

template <bool Checked>
DistanceResult dispatch(const Shape& a, const Shape& b) noexcept {
  const auto* sa = std::get_if<Sphere>(&a);
  const auto* ca = std::get_if<Capsule>(&a);
  const auto* ba = std::get_if<Box>(&a);
  const auto* ha = std::get_if<ConvexHull>(&a);
  const auto* sb = std::get_if<Sphere>(&b);
  const auto* cb = std::get_if<Capsule>(&b);
  const auto* bb = std::get_if<Box>(&b);
  const auto* hb = std::get_if<ConvexHull>(&b);
  if (sa != nullptr) {
    if (sb != nullptr) return typed<Checked>(*sa, *sb);
    if (cb != nullptr) return flipped(typed<Checked>(*cb, *sa));
    if (bb != nullptr) return typed<Checked>(*sa, *bb);
    if (hb != nullptr) return typed<Checked>(*sa, *hb);
  } else if (ca != nullptr) {
    if (sb != nullptr) return typed<Checked>(*ca, *sb);
    if (cb != nullptr) return typed<Checked>(*ca, *cb);
    if (bb != nullptr) return typed<Checked>(*ca, *bb);
    if (hb != nullptr) return typed<Checked>(*ca, *hb);
  } else if (ba != nullptr) {
    if (sb != nullptr) return flipped(typed<Checked>(*sb, *ba));
    if (cb != nullptr) return flipped(typed<Checked>(*cb, *ba));
    if (bb != nullptr) return typed<Checked>(*ba, *bb);
    if (hb != nullptr) return typed<Checked>(*ba, *hb);
  } else if (ha != nullptr) {
    if (sb != nullptr) return flipped(typed<Checked>(*sb, *ha));
    if (cb != nullptr) return flipped(typed<Checked>(*cb, *ha));
    if (bb != nullptr) return flipped(typed<Checked>(*bb, *ha));
    if (hb != nullptr) return typed<Checked>(*ha, *hb);
  }
  return rejected(DistanceStatus::kDegenerateInput);
}
}  // namespace

DistanceResult distance(const Shape& a, const Shape& b) noexcept { return dispatch<true>(a, b); }

DistanceResult distance_prevalidated(const Shape& a, const Shape& b) noexcept {
  return dispatch<false>(a, b);
}

}  // namespace ivpf::geometry
