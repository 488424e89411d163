// The distance engine's entry points: the input checks (checks.hpp), the variant dispatch, and
// the closed forms of the pairs of spheres, capsules and a box with a sphere or capsule; every
// other pair takes the general path (general_path.cpp). See docs/distance.md.
#include "ivpf/geometry/distance.hpp"

#include <cmath>
#include <limits>

#include "checks.hpp"
#include "hal/base/enum_names.hpp"
#include "ivpf/geometry/detail/closed_forms.hpp"
#include "ivpf/geometry/detail/segment_box.hpp"

namespace ivpf::geometry {

const char* to_string(DistanceStatus s) noexcept {
  static constexpr hal::EnumNames<DistanceStatus::kIterationCap> kNames{"ok", "degenerate_input", "invalid_input",
                                                                        "iteration_cap"};
  return kNames.name(s, "unknown");
}

DistanceStatus validate(const Shape& s) noexcept {
  if (const auto* p = std::get_if<Sphere>(&s)) {
    return detail::check(*p);
  }
  if (const auto* p = std::get_if<Capsule>(&s)) {
    return detail::check(*p);
  }
  if (const auto* p = std::get_if<Box>(&s)) {
    return detail::check(*p);
  }
  if (const auto* p = std::get_if<ConvexHull>(&s)) {
    return detail::check(*p);
  }
  return DistanceStatus::kDegenerateInput;
}

namespace {

using detail::unchecked;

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

// The work of each typed entry point below on inputs already checked.
DistanceResult unchecked(const Sphere& a, const Sphere& b) noexcept {
  return swept_points(a.center, a.radius, b.center, b.radius, [] { return Vec3(Vec3::UnitX()); });
}

DistanceResult unchecked(const Capsule& a, const Sphere& b) noexcept {
  const Vec3 q = detail::closest_on_segment(a.a, a.b, b.center);
  return swept_points(q, a.radius, b.center, b.radius, [&a] { return detail::any_perpendicular(a.b - a.a); });
}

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

DistanceResult unchecked(const Capsule& a, const Box& b) noexcept { return capsule_box_closed(a, b); }

// Point-box in closed form (clamp in the box frame; inside: the nearest face), which is exact and
// several times cheaper than GJK on a point core.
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

constexpr auto kWork = [](const auto& a, const auto& b) noexcept { return unchecked(a, b); };

}  // namespace

DistanceResult distance(const Sphere& a, const Sphere& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Capsule& a, const Sphere& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Capsule& a, const Capsule& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Capsule& a, const Box& b) noexcept { return detail::checked(a, b, kWork); }
DistanceResult distance(const Sphere& a, const Box& b) noexcept { return detail::checked(a, b, kWork); }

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
  return detail::rejected(DistanceStatus::kDegenerateInput);
}
}  // namespace

DistanceResult distance(const Shape& a, const Shape& b) noexcept { return dispatch<true>(a, b); }

DistanceResult distance_prevalidated(const Shape& a, const Shape& b) noexcept {
  return dispatch<false>(a, b);
}

}  // namespace ivpf::geometry
