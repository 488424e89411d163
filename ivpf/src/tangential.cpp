// Tangential velocity around box obstacles such as walls: eq. (22) and the rules of section 2.4.
#include <algorithm>
#include <cmath>
#include <limits>

#include "ivpf/fields.hpp"

namespace ivpf {

bool segment_crosses_box(const Vec3& a, const Vec3& b, const geometry::Box& box,
                         double margin) noexcept {
  // Slab test in the box frame on the grown box.
  const Vec3 la = box.rotation.transpose() * (a - box.center);
  const Vec3 lb = box.rotation.transpose() * (b - box.center);
  const Vec3 d = lb - la;
  double t0 = 0.0;
  double t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    const double h = box.half_extents[k] + margin;
    if (std::abs(d[k]) < 1e-15) {
      if (std::abs(la[k]) > h) {
        return false;
      }
      continue;
    }
    double ta = (-h - la[k]) / d[k];
    double tb = (h - la[k]) / d[k];
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) {
      return false;
    }
  }
  return true;
}

bool tangent_point(const Parameters& p, const geometry::Box& box, const Vec3& ee,
                   const Vec3& target, Vec3& p_tan) noexcept {
  const Mat3& r = box.rotation;
  const Vec3 e = r.transpose() * (ee - box.center);
  const Vec3 t = r.transpose() * (target - box.center);
  const Vec3 h = box.half_extents.array() + p.wall_margin;  // the expanded boundary
  // The wall's normal is its thinnest axis; the two others span the wall.
  int w = 0;
  box.half_extents.minCoeff(&w);
  const int u = (w + 1) % 3;
  const int v = (w + 2) % 3;
  // The side of the wall the end effector is on (the near side).
  const double side = e[w] != 0.0 ? (e[w] > 0.0 ? 1.0 : -1.0) : (t[w] > 0.0 ? -1.0 : 1.0);
  const Vec3 shoulder(0.0, 0.0, 0.2755);
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int axis : {u, v}) {
    const int other = axis == u ? v : u;
    for (double sign : {1.0, -1.0}) {
      // The apex of the expanded boundary on the near side, past the edge along `axis`, moved by
      // tangent_advance towards the back side of the obstacle.
      Vec3 local;
      local[axis] = sign * h[axis];
      local[other] = std::clamp(e[other], -h[other], h[other]);
      local[w] = side * (h[w] - p.tangent_advance);
      const Vec3 cand = box.center + r * local;
      if (cand.z() < p.min_tangent_height || (cand - shoulder).norm() > p.tangent_max_reach) {
        continue;
      }
      const double cost = (cand - ee).norm() + (target - cand).norm();
      if (cost < best) {
        best = cost;
        p_tan = cand;
        found = true;
      }
    }
  }
  return found;
}

Vec3 tangential_velocity(const Parameters& p, const Vec3& ee, const Vec3& p_tan) noexcept {
  const Vec3 d = p_tan - ee;
  const double rho_t = d.norm();
  if (rho_t < 1e-12) {
    return Vec3::Zero();
  }
  return ((p.mu * rho_t + p.delta) / rho_t) * d;  // eq. (22)
}

}  // namespace ivpf
