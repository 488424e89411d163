#pragma once
// Closed-form closest points between the cores of spheres and capsules (points and segments).
// Robust on parallel and zero-length segments. Internal to the distance engine.
#include <cmath>

#include "ivpf/geometry/shapes.hpp"

namespace ivpf::geometry::detail {

// Closest point of segment a-b to p (a == b allowed).
inline Vec3 closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) noexcept {
  const Vec3 u = b - a;
  const double uu = u.squaredNorm();
  if (!(uu > 0.0)) {
    return a;
  }
  const double t = u.dot(p - a) / uu;
  if (t <= 0.0) {
    return a;
  }
  if (t >= 1.0) {
    return b;
  }
  return a + t * u;
}

// A unit vector perpendicular to u (any one; UnitX when u is zero).
inline Vec3 any_perpendicular(const Vec3& u) noexcept {
  const Vec3 au = u.cwiseAbs();
  Vec3 axis = Vec3::UnitX();
  if (au.y() < au.x() && au.y() <= au.z()) {
    axis = Vec3::UnitY();
  } else if (au.z() < au.x() && au.z() < au.y()) {
    axis = Vec3::UnitZ();
  }
  const Vec3 n = u.cross(axis);
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3(Vec3::UnitX());
}

// Closest points cp on p0-p1 and cq on q0-q1.
//
// The interior critical point of |p0 + s u - q0 - t v|^2 solves a 2x2 system whose determinant
// and numerators are written with cross products (Lagrange's identity), |u x v|^2 etc., which do not
// cancel catastrophically. When it lies outside the unit square, or the segments are (nearly)
// parallel, the minimum of this convex function lies on the square's boundary: the four
// endpoint-to-segment distances, of which the least is taken. Every candidate is a real pair of
// points, so rounding can only lose accuracy along the (flat) valley of parallel segments.
inline void closest_segment_segment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                                    Vec3& cp, Vec3& cq) noexcept {
  const Vec3 u = p1 - p0;
  const Vec3 v = q1 - q0;
  const Vec3 w = p0 - q0;
  const double uu = u.squaredNorm();
  const double vv = v.squaredNorm();
  if (!(uu > 0.0)) {
    cp = p0;
    cq = closest_on_segment(q0, q1, p0);
    return;
  }
  if (!(vv > 0.0)) {
    cq = q0;
    cp = closest_on_segment(p0, p1, q0);
    return;
  }
  const Vec3 n = u.cross(v);
  const double nn = n.squaredNorm();
  if (nn > 1e-20 * uu * vv) {
    const double s = n.dot(v.cross(w)) / nn;
    const double t = n.dot(u.cross(w)) / nn;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) {
      cp = p0 + s * u;
      cq = q0 + t * v;
      return;
    }
  }
  // Boundary of the parameter square.
  cp = p0;
  cq = closest_on_segment(q0, q1, p0);
  double best = (cq - cp).squaredNorm();
  Vec3 y = closest_on_segment(q0, q1, p1);
  double d = (y - p1).squaredNorm();
  if (d < best) {
    best = d;
    cp = p1;
    cq = y;
  }
  y = closest_on_segment(p0, p1, q0);
  d = (y - q0).squaredNorm();
  if (d < best) {
    best = d;
    cp = y;
    cq = q0;
  }
  y = closest_on_segment(p0, p1, q1);
  d = (y - q1).squaredNorm();
  if (d < best) {
    cp = y;
    cq = q1;
  }
}

}  // namespace ivpf::geometry::detail
