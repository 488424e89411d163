// Tangential velocity around box obstacles such as walls: eq. (22) and the rules of section 2.4.
#include <algorithm>
#include <cmath>
#include <limits>

#include "ivpf/fields.hpp"

namespace ivpf {

bool wall_separates(const Vec3& ee, const Vec3& target, const geometry::Box& box,
                    double lateral_margin) noexcept {
  const Vec3 e = box.rotation.transpose() * (ee - box.center);
  const Vec3 t = box.rotation.transpose() * (target - box.center);
  int w = 0;
  box.half_extents.minCoeff(&w);
  const double hw = box.half_extents[w];
  // Opposite sides of the slab; an end effector inside the slab is passing the wall already.
  if (!((e[w] < -hw && t[w] > hw) || (e[w] > hw && t[w] < -hw))) {
    return false;
  }
  const double s = -e[w] / (t[w] - e[w]);
  const Vec3 cross = e + s * (t - e);
  for (int k = 0; k < 3; ++k) {
    if (k != w && std::abs(cross[k]) > box.half_extents[k] + lateral_margin) {
      return false;
    }
  }
  return true;
}

int tangent_candidates(const Parameters& p, const geometry::Box& box, const Vec3& ee,
                       const Vec3& target, std::array<Vec3, 4>& out) noexcept {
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
  std::array<double, 4> cost{};
  int n = 0;
  for (int axis : {u, v}) {
    const int other = axis == u ? v : u;
    for (double sign : {1.0, -1.0}) {
      // The apex of the expanded boundary on the near side, past the edge along `axis`, moved
      // through the expanded thickness (and tangent_advance more) to the back side.
      Vec3 local;
      local[axis] = sign * h[axis];
      local[other] = std::clamp(e[other], -box.half_extents[other], box.half_extents[other]);
      local[w] = -side * (h[w] + p.tangent_advance);
      const Vec3 cand = box.center + r * local;
      if (cand.z() < p.min_tangent_height || (cand - shoulder).norm() > p.tangent_max_reach) {
        continue;
      }
      const double c = (cand - ee).norm() + (target - cand).norm();
      // Insertion into the sorted list.
      int i = n++;
      while (i > 0 && cost[static_cast<std::size_t>(i - 1)] > c) {
        cost[static_cast<std::size_t>(i)] = cost[static_cast<std::size_t>(i - 1)];
        out[static_cast<std::size_t>(i)] = out[static_cast<std::size_t>(i - 1)];
        --i;
      }
      cost[static_cast<std::size_t>(i)] = c;
      out[static_cast<std::size_t>(i)] = cand;
    }
  }
  return n;
}

bool tangent_point(const Parameters& p, const geometry::Box& box, const Vec3& ee,
                   const Vec3& target, Vec3& p_tan) noexcept {
  std::array<Vec3, 4> c;
  if (tangent_candidates(p, box, ee, target, c) == 0) {
    return false;
  }
  p_tan = c[0];
  return true;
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
