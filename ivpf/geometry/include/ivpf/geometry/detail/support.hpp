#pragma once
// Support mappings of the convex cores of the shapes (a shape = its core swept by its radius).
// support(d) returns a point of the core maximising d . x; centre() returns an interior point.
// Internal to the distance engine; exposed so that the tests can drive GJK/EPA/MPR directly.
#include <cmath>

#include "ivpf/geometry/shapes.hpp"

namespace ivpf::geometry::detail {

struct PointCore {
  Vec3 p;
  [[nodiscard]] Vec3 support(const Vec3& /*d*/) const noexcept { return p; }
  [[nodiscard]] Vec3 centre() const noexcept { return p; }
};

struct SegmentCore {
  Vec3 a;
  Vec3 b;
  [[nodiscard]] Vec3 support(const Vec3& d) const noexcept { return d.dot(b - a) > 0.0 ? b : a; }
  [[nodiscard]] Vec3 centre() const noexcept { return 0.5 * (a + b); }
};

struct BoxCore {
  Vec3 c;
  Mat3 r;  // columns: the box axes in world coordinates
  Vec3 h;  // half extents
  // The corner furthest along d: c + R s, s_k = +-h_k by the sign of (R^T d)_k. Written out in
  // scalars and inlined: as Eigen expressions R^T d and s went through memory and back as packed
  // loads (a store-forwarding stall on every GJK iteration).
  [[nodiscard, gnu::always_inline]] Vec3 support(const Vec3& d) const noexcept {
    const double d0 = d.x();
    const double d1 = d.y();
    const double d2 = d.z();
    const double l0 = (r(0, 0) * d0 + r(1, 0) * d1) + r(2, 0) * d2;
    const double l1 = (r(0, 1) * d0 + r(1, 1) * d1) + r(2, 1) * d2;
    const double l2 = (r(0, 2) * d0 + r(1, 2) * d1) + r(2, 2) * d2;
    const double s0 = l0 >= 0.0 ? h.x() : -h.x();
    const double s1 = l1 >= 0.0 ? h.y() : -h.y();
    const double s2 = l2 >= 0.0 ? h.z() : -h.z();
    return Vec3(c.x() + ((r(0, 0) * s0 + r(0, 1) * s1) + r(0, 2) * s2),
                c.y() + ((r(1, 0) * s0 + r(1, 1) * s1) + r(1, 2) * s2),
                c.z() + ((r(2, 0) * s0 + r(2, 1) * s1) + r(2, 2) * s2));
  }
  [[nodiscard]] Vec3 centre() const noexcept { return c; }
};

struct HullCore {
  const Vec3* v;
  int n;
  [[nodiscard]] Vec3 support(const Vec3& d) const noexcept {
    int best = 0;
    double best_dot = v[0].dot(d);
    for (int i = 1; i < n; ++i) {
      const double x = v[i].dot(d);
      if (x > best_dot) {
        best_dot = x;
        best = i;
      }
    }
    return v[best];
  }
  [[nodiscard]] Vec3 centre() const noexcept {
    Vec3 s = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      s += v[i];
    }
    return s / static_cast<double>(n);
  }
};

// A core swept by a radius, as one smooth convex set (its support includes the radius). The engine
// never runs GJK on these (it subtracts radii in closed form); the tests use them to measure the
// penetration solvers on shapes whose exact depth is known.
template <class Core>
struct Swept {
  Core core;
  double radius;
  [[nodiscard]] Vec3 support(const Vec3& d) const noexcept {
    const double n = d.norm();
    return n > 0.0 ? Vec3(core.support(d) + (radius / n) * d) : core.support(d);
  }
  [[nodiscard]] Vec3 centre() const noexcept { return core.centre(); }
};

inline BoxCore core_of(const Box& b) noexcept { return {b.center, b.rotation, b.half_extents}; }
inline SegmentCore core_of(const Capsule& c) noexcept { return {c.a, c.b}; }
inline PointCore core_of(const Sphere& s) noexcept { return {s.center}; }
inline HullCore core_of(const ConvexHull& h) noexcept { return {h.vertices.data(), h.count}; }

}  // namespace ivpf::geometry::detail
