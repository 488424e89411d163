#pragma once
// Closed-form closest points between a segment and a box, in the box's own frame (the box is
// [-h, h], the segment p0 + t u, t in [0, 1]). Internal to the distance engine (docs/distance.md,
// "Segment-box in closed form").
//
// The squared distance from p(t) to the box, f(t) = sum_i (p_i(t) - clamp(p_i(t), -h_i, h_i))^2,
// is convex and piecewise quadratic in t, with breakpoints where a coordinate crosses a face
// plane (p_i(t) = +-h_i, at most six). Its slope f'(t)/2 = sum_i u_i (p_i(t) - clamp_i) is
// continuous and non-decreasing, so the minimiser is where the slope changes sign: walk the sorted
// breakpoints to the interval where it does, and solve that interval's quadratic (fixed clamps)
// exactly. Nothing iterates beyond the six breakpoints; the result is exact up to rounding.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "ivpf/geometry/shapes.hpp"

namespace ivpf::geometry::detail {

// The slope f'(t)/2 of the squared point-box distance along the segment.
inline double segment_box_slope(const Vec3& p0, const Vec3& u, const Vec3& h, double t) noexcept {
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double p = p0[i] + t * u[i];
    s += u[i] * (p - std::clamp(p, -h[i], h[i]));
  }
  return s;
}

// The parameter t in [0, 1] of the segment's point closest to the box (one of them, when the
// segment runs parallel to a face or through the box).
inline double segment_box_parameter(const Vec3& p0, const Vec3& u, const Vec3& h) noexcept {
  if (segment_box_slope(p0, u, h, 0.0) >= 0.0) {
    return 0.0;
  }
  if (segment_box_slope(p0, u, h, 1.0) <= 0.0) {
    return 1.0;
  }
  // The breakpoints inside (0, 1), sorted (insertion sort of at most six), then t = 1.
  std::array<double, 7> bp{};
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    if (u[i] == 0.0) {
      continue;
    }
    for (int sgn = 0; sgn < 2; ++sgn) {
      const double t = ((sgn == 0 ? -h[i] : h[i]) - p0[i]) / u[i];
      if (!(t > 0.0 && t < 1.0)) {
        continue;
      }
      int k = n++;
      while (k > 0 && bp[static_cast<std::size_t>(k - 1)] > t) {
        bp[static_cast<std::size_t>(k)] = bp[static_cast<std::size_t>(k - 1)];
        --k;
      }
      bp[static_cast<std::size_t>(k)] = t;
    }
  }
  bp[static_cast<std::size_t>(n++)] = 1.0;
  // The first breakpoint where the slope is no longer negative closes the interval [lo, hi].
  double lo = 0.0;
  double hi = 1.0;
  for (int k = 0; k < n; ++k) {
    const double t = bp[static_cast<std::size_t>(k)];
    if (segment_box_slope(p0, u, h, t) >= 0.0) {
      hi = t;
      break;
    }
    lo = t;
  }
  // On [lo, hi] every coordinate keeps its clamp (the one at the midpoint): f'(t) = 0 there is
  // sum_out u_i (p0_i + t u_i - c_i) = 0.
  const double mid = 0.5 * (lo + hi);
  double num = 0.0;
  double den = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double p = p0[i] + mid * u[i];
    if (p > h[i]) {
      num += u[i] * (h[i] - p0[i]);
      den += u[i] * u[i];
    } else if (p < -h[i]) {
      num += u[i] * (-h[i] - p0[i]);
      den += u[i] * u[i];
    }
  }
  return den > 0.0 ? std::clamp(num / den, lo, hi) : lo;
}

// True when the segment meets the box (slab clipping, Liang-Barsky): the robust test of core
// overlap (the closest-point walk alone cannot tell a deep crossing from a graze by rounding).
inline bool segment_box_intersects(const Vec3& p0, const Vec3& u, const Vec3& h) noexcept {
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (u[i] == 0.0) {
      if (std::fabs(p0[i]) > h[i]) {
        return false;
      }
      continue;
    }
    const double t1 = (-h[i] - p0[i]) / u[i];
    const double t2 = (h[i] - p0[i]) / u[i];
    lo = std::max(lo, std::min(t1, t2));
    hi = std::min(hi, std::max(t1, t2));
  }
  return lo <= hi;
}

// Minimum translation of a segment core (p0 + t u) out of a box core [-h, h] by the separating
// axis test on the six face normals of their Minkowski difference (the box axes and u x e_i):
// depth >= 0 and the unit axis n along which the box must move (or the segment by -n).
// Ties go to the first axis in the order e_0, -e_0, e_1, -e_1, e_2, -e_2, u x e_0, ... (as the
// general engine's SAT orders them).
inline void segment_box_sat(const Vec3& p0, const Vec3& u, const Vec3& h, double& depth, Vec3& normal) noexcept {
  const Vec3 p1 = p0 + u;
  double best = std::numeric_limits<double>::infinity();
  normal = Vec3::UnitX();
  const auto consider = [&](const Vec3& n) {
    const double box = h.x() * std::fabs(n.x()) + h.y() * std::fabs(n.y()) + h.z() * std::fabs(n.z());
    const double a0 = n.dot(p0);
    const double a1 = n.dot(p1);
    const double plus = std::max(a0, a1) + box;     // h(+n) = max n.seg - min n.box
    const double minus = std::max(-a0, -a1) + box;  // h(-n)
    if (plus < best) {
      best = plus;
      normal = n;
    }
    if (minus < best) {
      best = minus;
      normal = -n;
    }
  };
  for (int i = 0; i < 3; ++i) {
    consider(Vec3::Unit(i));
  }
  for (int i = 0; i < 3; ++i) {
    const Vec3 c = u.cross(Vec3::Unit(i));
    const double len2 = c.squaredNorm();
    if (!(len2 > 1e-20)) {
      continue;  // parallel to that axis: no face of the difference
    }
    consider(Vec3(c / std::sqrt(len2)));
  }
  depth = std::fmax(best, 0.0);
}

}  // namespace ivpf::geometry::detail
