#pragma once
// GJK distance between two convex sets given by support mappings, with the signed-volumes
// sub-simplex selection (after Montanari, Petrinic and Barbieri, ACM TOG 2017). Fixed arrays only:
// no heap, no exceptions. Works on the Minkowski difference C = A - B (w = a - b).
//
// Internal to the distance engine; the public entry points are in ivpf/geometry/distance.hpp.
#include <array>
#include <cmath>

#include "ivpf/geometry/shapes.hpp"

namespace ivpf::geometry::detail {

struct SimplexVertex {
  Vec3 w;  // a - b
  Vec3 a;  // support point of A
  Vec3 b;  // support point of B
};

struct Simplex {
  std::array<SimplexVertex, 4> v{};
  std::array<double, 4> lambda{};  // barycentric coordinates of the closest point
  int n = 0;
};

struct GjkSettings {
  int max_iterations = 64;
  // Stop when the duality gap |v|^2 - v.w <= rel_gap * |v|^2 + abs_gap * |v| (the distance is then
  // known to within rel_gap * |v| + abs_gap). On polytopes GJK usually stops earlier, when the new
  // support point is already in the simplex.
  double rel_gap = 1e-13;
  double abs_gap = 1e-14;
  // |v|^2 <= touch_tol * max |w|^2 counts as "origin on the simplex" (cores touch or overlap).
  double touch_tol = 1e-28;
};

struct GjkResult {
  double distance = 0.0;  // distance between the sets (0 when they touch or overlap)
  Vec3 pa = Vec3::Zero();  // closest point on A
  Vec3 pb = Vec3::Zero();  // closest point on B
  bool overlap = false;    // the origin is in (or on) the final simplex
  bool capped = false;     // hit max_iterations
  int iterations = 0;
  Simplex simplex;         // final simplex (the start of EPA when overlap)
};

namespace sv {

// A sub-simplex: indices into the parent's vertices and barycentric coordinates.
struct Sub {
  int n = 0;
  std::array<int, 4> idx{};
  std::array<double, 4> lambda{};
};

inline Vec3 point_of(const Sub& s, const Vec3* w) noexcept {
  Vec3 p = Vec3::Zero();
  for (int i = 0; i < s.n; ++i) {
    p += s.lambda[static_cast<std::size_t>(i)] * w[s.idx[static_cast<std::size_t>(i)]];
  }
  return p;
}

inline Sub vertex(int i) noexcept {
  Sub s;
  s.n = 1;
  s.idx[0] = i;
  s.lambda[0] = 1.0;
  return s;
}

// Closest point of segment w[i] w[j] to the origin.
inline Sub s1d(const Vec3* w, int i, int j) noexcept {
  const Vec3 t = w[j] - w[i];
  const double tt = t.squaredNorm();
  if (!(tt > 0.0)) {
    return vertex(w[i].squaredNorm() <= w[j].squaredNorm() ? i : j);
  }
  const double u = -w[i].dot(t) / tt;
  if (u <= 0.0) {
    return vertex(i);
  }
  if (u >= 1.0) {
    return vertex(j);
  }
  Sub s;
  s.n = 2;
  s.idx = {i, j, 0, 0};
  s.lambda = {1.0 - u, u, 0.0, 0.0};
  return s;
}

inline Sub best_of(const Sub* c, int nc, const Vec3* w) noexcept {
  int best = 0;
  double best_d = point_of(c[0], w).squaredNorm();
  for (int k = 1; k < nc; ++k) {
    const double d = point_of(c[k], w).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return c[best];
}

// Closest point of triangle w[i] w[j] w[k] to the origin. Barycentric coordinates of the origin's
// projection come from signed areas measured from w[i] (products, no large cancellations); only the
// edges whose signed area has the wrong sign are searched further.
inline Sub s2d(const Vec3* w, int i, int j, int k) noexcept {
  const Vec3 e1 = w[j] - w[i];
  const Vec3 e2 = w[k] - w[i];
  const Vec3 n = e1.cross(e2);
  const double nn = n.squaredNorm();
  const double emax = std::fmax(e1.squaredNorm(), std::fmax(e2.squaredNorm(), (w[k] - w[j]).squaredNorm()));
  Sub cand[3];
  int nc = 0;
  if (nn > 1e-24 * emax * emax) {
    const Vec3 x = -w[i];  // the origin, relative to w[i]
    const double l1 = n.dot(x.cross(e2)) / nn;
    const double l2 = n.dot(e1.cross(x)) / nn;
    const double l0 = 1.0 - l1 - l2;
    if (l0 >= 0.0 && l1 >= 0.0 && l2 >= 0.0) {
      Sub s;
      s.n = 3;
      s.idx = {i, j, k, 0};
      s.lambda = {l0, l1, l2, 0.0};
      return s;
    }
    if (l0 < 0.0) {
      cand[nc++] = s1d(w, j, k);
    }
    if (l1 < 0.0) {
      cand[nc++] = s1d(w, i, k);
    }
    if (l2 < 0.0) {
      cand[nc++] = s1d(w, i, j);
    }
  } else {  // degenerate (collinear) triangle: every edge
    cand[nc++] = s1d(w, i, j);
    cand[nc++] = s1d(w, j, k);
    cand[nc++] = s1d(w, i, k);
  }
  return best_of(cand, nc, w);
}

// Closest point of tetrahedron w[0..3] to the origin; n == 4 in the result means the origin is
// inside (or on) it.
inline Sub s3d(const Vec3* w) noexcept {
  const Vec3 e1 = w[1] - w[0];
  const Vec3 e2 = w[2] - w[0];
  const Vec3 e3 = w[3] - w[0];
  const double det = e1.dot(e2.cross(e3));
  const double scale = e1.norm() * e2.norm() * e3.norm();
  Sub cand[4];
  int nc = 0;
  if (std::fabs(det) > 1e-13 * scale) {
    const Vec3 x = -w[0];
    const double l1 = x.dot(e2.cross(e3)) / det;
    const double l2 = e1.dot(x.cross(e3)) / det;
    const double l3 = e1.dot(e2.cross(x)) / det;
    const double l0 = 1.0 - l1 - l2 - l3;
    if (l0 >= 0.0 && l1 >= 0.0 && l2 >= 0.0 && l3 >= 0.0) {
      Sub s;
      s.n = 4;
      s.idx = {0, 1, 2, 3};
      s.lambda = {l0, l1, l2, l3};
      return s;
    }
    if (l0 < 0.0) {
      cand[nc++] = s2d(w, 1, 2, 3);
    }
    if (l1 < 0.0) {
      cand[nc++] = s2d(w, 0, 2, 3);
    }
    if (l2 < 0.0) {
      cand[nc++] = s2d(w, 0, 1, 3);
    }
    if (l3 < 0.0) {
      cand[nc++] = s2d(w, 0, 1, 2);
    }
  } else {  // flat tetrahedron: every face
    cand[nc++] = s2d(w, 1, 2, 3);
    cand[nc++] = s2d(w, 0, 2, 3);
    cand[nc++] = s2d(w, 0, 1, 3);
    cand[nc++] = s2d(w, 0, 1, 2);
  }
  return best_of(cand, nc, w);
}

}  // namespace sv

// Reduces the simplex to its sub-simplex closest to the origin; returns that closest point.
inline Vec3 reduce(Simplex& s) noexcept {
  Vec3 w[4];
  for (int i = 0; i < s.n; ++i) {
    w[i] = s.v[static_cast<std::size_t>(i)].w;
  }
  sv::Sub sub;
  switch (s.n) {
    case 1:
      sub = sv::vertex(0);
      break;
    case 2:
      sub = sv::s1d(w, 0, 1);
      break;
    case 3:
      sub = sv::s2d(w, 0, 1, 2);
      break;
    default:
      sub = sv::s3d(w);
      break;
  }
  Simplex out;
  out.n = sub.n;
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < sub.n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    out.v[ui] = s.v[static_cast<std::size_t>(sub.idx[ui])];
    out.lambda[ui] = sub.lambda[ui];
    v += sub.lambda[ui] * out.v[ui].w;
  }
  s = out;
  return v;
}

inline void witness(const Simplex& s, Vec3& pa, Vec3& pb) noexcept {
  pa.setZero();
  pb.setZero();
  for (int i = 0; i < s.n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    pa += s.lambda[ui] * s.v[ui].a;
    pb += s.lambda[ui] * s.v[ui].b;
  }
}

// Support point of C = A - B in direction d.
template <class A, class B>
inline SimplexVertex cso_support(const A& sa, const B& sb, const Vec3& d) noexcept {
  SimplexVertex x;
  x.a = sa.support(d);
  x.b = sb.support(-d);
  x.w = x.a - x.b;
  return x;
}

template <class A, class B>
GjkResult gjk(const A& sa, const B& sb, const GjkSettings& st = {}) noexcept {
  GjkResult r;
  Simplex& s = r.simplex;
  Vec3 d0 = sb.centre() - sa.centre();  // search first towards B
  if (!(d0.squaredNorm() > 0.0)) {
    d0 = Vec3::UnitX();
  }
  s.v[0] = cso_support(sa, sb, -d0);
  s.n = 1;
  s.lambda[0] = 1.0;
  Vec3 v = s.v[0].w;
  double vv = v.squaredNorm();
  double max_w2 = vv;
  int it = 0;
  for (; it < st.max_iterations; ++it) {
    if (vv <= st.touch_tol * max_w2 || vv == 0.0) {
      r.overlap = true;
      break;
    }
    const SimplexVertex x = cso_support(sa, sb, -v);
    const double gap = vv - v.dot(x.w);
    if (gap <= st.rel_gap * vv + st.abs_gap * std::sqrt(vv)) {
      break;  // converged
    }
    bool duplicate = false;
    for (int i = 0; i < s.n; ++i) {
      if (s.v[static_cast<std::size_t>(i)].w == x.w) {
        duplicate = true;
      }
    }
    if (duplicate) {
      break;
    }
    Simplex t = s;
    t.v[static_cast<std::size_t>(t.n)] = x;
    ++t.n;
    max_w2 = std::fmax(max_w2, x.w.squaredNorm());
    const Vec3 nv = reduce(t);
    const double nvv = nv.squaredNorm();
    if (t.n == 4) {
      s = t;
      v = nv;
      vv = 0.0;
      r.overlap = true;
      ++it;
      break;
    }
    if (!(nvv < vv)) {
      break;  // no progress (rounding): keep the previous, better simplex
    }
    s = t;
    v = nv;
    vv = nvv;
  }
  r.iterations = it;
  r.capped = it >= st.max_iterations;
  if (!r.overlap && (vv <= st.touch_tol * max_w2 || vv == 0.0)) {
    r.overlap = true;
  }
  witness(s, r.pa, r.pb);
  r.distance = r.overlap ? 0.0 : std::sqrt(vv);
  return r;
}

}  // namespace ivpf::geometry::detail
