#pragma once
// Closed-form closest points between the cores of spheres and capsules (points and segments).
// Robust on parallel and zero-length segments. Internal to the distance engine.
#include <algorithm>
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

// The unit vector along d and d's length, scaled first so that a gap of 1e-158 m (whose squared
// norm is subnormal) still gives a unit vector (the fuzzer found two that did not). False, and
// nothing written to n, when d is zero.
inline bool unit_direction(const Vec3& d, Vec3& n, double& len) noexcept {
  const double big = d.cwiseAbs().maxCoeff();
  if (!(big > 0.0)) {
    len = 0.0;
    return false;
  }
  const Vec3 scaled = d / big;
  const double norm = scaled.norm();
  len = big * norm;
  n = scaled / norm;
  return true;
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
  Vec3 n;
  double len = 0.0;
  return unit_direction(u.cross(axis), n, len) ? n : Vec3(Vec3::UnitX());
}

// Closest points cp on p0-p1 and cq on q0-q1.
//
// Minimises |p0 + s u - q0 - t v|^2 over the unit square. Every result is a real pair of points,
// so rounding can only lose accuracy along the (flat) valley of nearly parallel segments.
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
  // Interior critical point, numerators and determinant by Lagrange's identity:
  // s = (u x v).(v x w) / |u x v|^2 (no cancellation in the determinant). Then clamp s, solve t
  // for that s, and if t had to be clamped re-solve s for the clamped t (Ericson, RTCD 5.1.9): exact
  // for a strictly convex quadratic on the unit square.
  const Vec3 n = u.cross(v);
  const double nn = n.squaredNorm();
  const double b = u.dot(v);
  const double c = u.dot(w);
  const double f = v.dot(w);
  if (!(nn > 1e-20 * uu * vv)) {
    // (Nearly) parallel: the minimum is attained at an endpoint of one of the segments; the least
    // of the four endpoint-to-segment distances is exact (no ill-conditioned solve at all).
    cp = p0;
    cq = closest_on_segment(q0, q1, p0);
    double best = (cq - cp).squaredNorm();
    const Vec3* ends[3] = {&p1, &q0, &q1};
    for (int k = 0; k < 3; ++k) {
      const Vec3& e = *ends[k];
      const Vec3 y = k == 0 ? closest_on_segment(q0, q1, e) : closest_on_segment(p0, p1, e);
      const double dd = (y - e).squaredNorm();
      if (dd < best) {
        best = dd;
        cp = k == 0 ? e : y;
        cq = k == 0 ? y : e;
      }
    }
    return;
  }
  double s = std::clamp(n.dot(v.cross(w)) / nn, 0.0, 1.0);
  double t = (b * s + f) / vv;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / uu, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / uu, 0.0, 1.0);
  }
  cp = p0 + s * u;
  cq = q0 + t * v;
}

}  // namespace ivpf::geometry::detail
