#pragma once
// Penetration depth of two overlapping convex sets: the expanding polytope algorithm (EPA) on fixed
// arrays, started from GJK's final simplex. No heap, no exceptions; bounded iterations.
#include <array>
#include <cmath>
#include <limits>

#include "ivpf/geometry/detail/gjk.hpp"

namespace ivpf::geometry::detail {

struct Penetration {
  double depth = 0.0;                // >= 0: translate B by depth * normal to reach contact
  Vec3 normal = Vec3::UnitX();       // unit, from A towards B (outward normal of A - B)
  Vec3 pa = Vec3::Zero();            // deepest point of A (on A's boundary)
  Vec3 pb = Vec3::Zero();            // deepest point of B; pb - pa = -depth * normal
  bool ok = false;                   // false: not overlapping, or the solver failed
  bool capped = false;               // iteration / storage cap hit; best face so far
  int iterations = 0;
};

struct EpaSettings {
  int max_iterations = 128;  // one new vertex per iteration (polytopes need far fewer)
  double tolerance = 1e-12;  // stop when the support gap of the closest face is below this (m)
};

inline constexpr int kEpaMaxVertices = 132;
inline constexpr int kEpaMaxFaces = 264;

namespace epa_detail {

struct Face {
  std::array<int, 3> v{};
  Vec3 n = Vec3::Zero();
  double d = 0.0;
};

struct Edge {
  int a = 0;
  int b = 0;
};

}  // namespace epa_detail

template <class A, class B>
Penetration epa(const A& sa, const B& sb, const Simplex& start, const EpaSettings& st = {}) noexcept {
  using epa_detail::Face;
  Penetration r;
  std::array<SimplexVertex, kEpaMaxVertices> vert;
  int nv = start.n;
  for (int i = 0; i < nv; ++i) {
    vert[static_cast<std::size_t>(i)] = start.v[static_cast<std::size_t>(i)];
  }
  auto W = [&](int i) -> const Vec3& { return vert[static_cast<std::size_t>(i)].w; };
  double scale2 = 0.0;
  for (int i = 0; i < nv; ++i) {
    scale2 = std::fmax(scale2, W(i).squaredNorm());
  }
  const double eps = 1e-12 * std::sqrt(std::fmax(scale2, 1e-30));

  // Blow a lower-dimensional simplex up to a tetrahedron containing the origin.
  if (nv == 1) {
    const Vec3 dirs[6] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(),
                          -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
    for (const Vec3& d : dirs) {
      const SimplexVertex x = cso_support(sa, sb, d);
      if ((x.w - W(0)).norm() > eps) {
        vert[1] = x;
        nv = 2;
        break;
      }
    }
  }
  if (nv == 2) {
    const Vec3 e = W(1) - W(0);
    Vec3 axis = Vec3::UnitX();
    if (std::fabs(e.y()) < std::fabs(e.x()) && std::fabs(e.y()) <= std::fabs(e.z())) {
      axis = Vec3::UnitY();
    } else if (std::fabs(e.z()) < std::fabs(e.x()) && std::fabs(e.z()) < std::fabs(e.y())) {
      axis = Vec3::UnitZ();
    }
    const Vec3 u1 = e.cross(axis).normalized();
    const Vec3 u2 = e.normalized().cross(u1);
    const Vec3 dirs[4] = {u1, -u1, u2, -u2};
    for (const Vec3& d : dirs) {
      const SimplexVertex x = cso_support(sa, sb, d);
      if (e.cross(x.w - W(0)).norm() > eps * e.norm()) {
        vert[2] = x;
        nv = 3;
        break;
      }
    }
  }
  if (nv == 3) {
    const Vec3 n = (W(1) - W(0)).cross(W(2) - W(0));
    const SimplexVertex x1 = cso_support(sa, sb, n);
    const SimplexVertex x2 = cso_support(sa, sb, -n);
    const double h1 = std::fabs(n.dot(x1.w - W(0)));
    const double h2 = std::fabs(n.dot(x2.w - W(0)));
    if (std::fmax(h1, h2) > eps * n.norm()) {
      vert[3] = h1 >= h2 ? x1 : x2;
      nv = 4;
    }
  }
  if (nv < 4) {
    // A - B is flat (or a segment, or a point): the origin lies on its boundary; depth 0.
    witness(start, r.pa, r.pb);
    r.depth = 0.0;
    r.ok = true;
    return r;
  }

  std::array<Face, kEpaMaxFaces> faces;
  int nf = 0;
  bool broken = false;
  // Adds face (i, j, k) oriented away from point `inside` (a point of the polytope).
  auto add_face = [&](int i, int j, int k, const Vec3& inside) {
    if (nf >= kEpaMaxFaces) {
      broken = true;
      return;
    }
    Face f;
    f.v = {i, j, k};
    Vec3 n = (W(j) - W(i)).cross(W(k) - W(i));
    const double len = n.norm();
    if (!(len > 0.0)) {
      broken = true;
      return;
    }
    n /= len;
    if (n.dot(inside - W(i)) > 0.0) {
      n = -n;
      f.v = {i, k, j};
    }
    f.n = n;
    f.d = n.dot(W(i));
    faces[static_cast<std::size_t>(nf++)] = f;
  };
  {
    const Vec3 c = 0.25 * (W(0) + W(1) + W(2) + W(3));
    add_face(0, 1, 2, c);
    add_face(0, 1, 3, c);
    add_face(0, 2, 3, c);
    add_face(1, 2, 3, c);
  }
  const Vec3 interior = 0.25 * (W(0) + W(1) + W(2) + W(3));

  std::array<epa_detail::Edge, 3 * kEpaMaxFaces> edges;
  int best = 0;
  int it = 0;
  for (; it < st.max_iterations && !broken; ++it) {
    best = 0;
    for (int f = 1; f < nf; ++f) {
      if (faces[static_cast<std::size_t>(f)].d < faces[static_cast<std::size_t>(best)].d) {
        best = f;
      }
    }
    const Face& fb = faces[static_cast<std::size_t>(best)];
    const SimplexVertex x = cso_support(sa, sb, fb.n);
    const double gap = fb.n.dot(x.w) - fb.d;
    if (gap <= st.tolerance) {
      break;
    }
    if (nv >= kEpaMaxVertices) {
      r.capped = true;
      break;
    }
    const int iv = nv++;
    vert[static_cast<std::size_t>(iv)] = x;
    // Remove every face that sees the new point; collect their edges.
    int ne = 0;
    int keep = 0;
    for (int f = 0; f < nf; ++f) {
      const Face& g = faces[static_cast<std::size_t>(f)];
      if (g.n.dot(x.w - W(g.v[0])) > 1e-14 * (1.0 + std::fabs(g.d))) {
        for (int e = 0; e < 3; ++e) {
          edges[static_cast<std::size_t>(ne++)] = {g.v[static_cast<std::size_t>(e)],
                                                   g.v[static_cast<std::size_t>((e + 1) % 3)]};
        }
      } else {
        faces[static_cast<std::size_t>(keep++)] = g;
      }
    }
    nf = keep;
    if (ne == 0) {
      break;  // numerically nothing visible: the closest face is final
    }
    // The horizon: edges whose twin was not removed.
    for (int e = 0; e < ne && !broken; ++e) {
      const auto& ed = edges[static_cast<std::size_t>(e)];
      bool twin = false;
      for (int k = 0; k < ne; ++k) {
        const auto& o = edges[static_cast<std::size_t>(k)];
        if (o.a == ed.b && o.b == ed.a) {
          twin = true;
          break;
        }
      }
      if (!twin) {
        add_face(ed.a, ed.b, iv, interior);
      }
    }
    if (nf == 0) {
      broken = true;
    }
  }
  r.iterations = it;
  if (it >= st.max_iterations) {
    r.capped = true;
  }
  if (nf == 0) {
    return r;
  }
  if (broken) {
    r.capped = true;
  }
  best = 0;
  for (int f = 1; f < nf; ++f) {
    if (faces[static_cast<std::size_t>(f)].d < faces[static_cast<std::size_t>(best)].d) {
      best = f;
    }
  }
  const Face& f = faces[static_cast<std::size_t>(best)];
  // Barycentric coordinates of the origin's projection d * n on the closest face.
  const Vec3& p0 = W(f.v[0]);
  const Vec3 e1 = W(f.v[1]) - p0;
  const Vec3 e2 = W(f.v[2]) - p0;
  const Vec3 n = e1.cross(e2);
  const double nn = n.squaredNorm();
  const Vec3 x = f.n * f.d - p0;
  double l1 = n.dot(x.cross(e2)) / nn;
  double l2 = n.dot(e1.cross(x)) / nn;
  double l0 = 1.0 - l1 - l2;
  if (!(nn > 0.0)) {
    l0 = 1.0;
    l1 = 0.0;
    l2 = 0.0;
  }
  const auto& v0 = vert[static_cast<std::size_t>(f.v[0])];
  const auto& v1 = vert[static_cast<std::size_t>(f.v[1])];
  const auto& v2 = vert[static_cast<std::size_t>(f.v[2])];
  r.pa = l0 * v0.a + l1 * v1.a + l2 * v2.a;
  r.pb = l0 * v0.b + l1 * v1.b + l2 * v2.b;
  r.depth = std::fmax(f.d, 0.0);
  r.normal = f.n;
  r.ok = true;
  return r;
}

}  // namespace ivpf::geometry::detail
