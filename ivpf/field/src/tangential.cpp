// Tangential velocity around box obstacles such as walls: eq. (22), the tangent points and the
// rules of section 2.4 that start and end the mode (docs/ivpf.md, "tangential velocity").
#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "ivpf/controller.hpp"
#include "ivpf/fields.hpp"
#include "stages.hpp"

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

int tangent_candidates(const Parameters& p, const Vec3& shoulder, const geometry::Box& box,
                       const Vec3& ee, const Vec3& target, std::array<Vec3, 4>& out) noexcept {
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

bool tangent_point(const Parameters& p, const Vec3& shoulder, const geometry::Box& box,
                   const Vec3& ee, const Vec3& target, Vec3& p_tan) noexcept {
  std::array<Vec3, 4> c;
  if (tangent_candidates(p, shoulder, box, ee, target, c) == 0) {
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

namespace {

int find_obstacle_by_id(const StepInput& in, int id) noexcept {
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (in.obstacles[static_cast<std::size_t>(j)].id == id) {
      return j;
    }
  }
  return -1;
}

// True when the end effector is beyond the wall's slab on the target's side.
bool passed_wall(const Vec3& ee, const Vec3& target, const geometry::Box& box) noexcept {
  int w = 0;
  box.half_extents.minCoeff(&w);
  const Vec3 axis = box.rotation.col(w);
  const double e = axis.dot(ee - box.center);
  const double t = axis.dot(target - box.center);
  return (e > box.half_extents[w] && t > 0.0) || (e < -box.half_extents[w] && t < 0.0);
}

// True when the path a -> b -> c, swept by `radius`, keeps clear of every obstacle but `skip`.
bool legs_clear(const StepInput& in, int skip, const Vec3& a, const Vec3& b, const Vec3& c,
                double radius) noexcept {
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (j == skip) {
      continue;
    }
    const geometry::Shape& s = in.obstacles[static_cast<std::size_t>(j)].shape;
    if (geometry::distance(geometry::Capsule{a, b, radius}, s).distance <= 0.0 ||
        geometry::distance(geometry::Capsule{b, c, radius}, s).distance <= 0.0) {
      return false;
    }
  }
  return true;
}

// The tangential rule of section 2.4 (docs/ivpf.md, "tangential velocity"): starts when a box
// obstacle within tangent_activation of the end effector stands between it and the target
// (wall_separates); ends when the end effector comes within
// tangent_reach of P_tan, when the end effector is no longer on the far side of the wall, or
// when the obstacle is gone.
void update_tangential(const Model& model, Data& data, const StepInput& in, const Vec3& ee) noexcept {
  const Parameters& p = model.params;
  if (!p.tangential) {
    data.reset();
    return;
  }
  if (data.tangential_active) {
    const int j = find_obstacle_by_id(in, data.tangential_obstacle_id);
    const geometry::Box* box =
        j >= 0 ? std::get_if<geometry::Box>(&in.obstacles[static_cast<std::size_t>(j)].shape)
               : nullptr;
    // Once started the mode ends only near P_tan (the paper's rule), or when the end effector
    // has passed the wall to the target's side: it does not stop half-way because the straight
    // segment to the target happens to clear an edge.
    if (box == nullptr || passed_wall(ee, in.target.position, *box) ||
        (ee - data.p_tan).norm() < p.tangent_reach) {
      data.reset();
    } else {
      data.tangential_obstacle = j;
      return;
    }
  }
  for (int j = 0; j < in.num_obstacles; ++j) {
    const Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
    const auto* box = std::get_if<geometry::Box>(&ob.shape);
    if (box == nullptr || !wall_separates(ee, in.target.position, *box, p.trigger_margin)) {
      continue;
    }
    const geometry::DistanceResult d = geometry::distance(geometry::Sphere{ee, 0.0}, *box);
    if (d.status != geometry::DistanceStatus::kOk || d.distance > p.tangent_activation) {
      continue;
    }
    std::array<Vec3, 4> cands;
    const int n = tangent_candidates(p, model.robot.shoulder, *box, ee, in.target.position, cands);
    if (n == 0) {
      continue;
    }
    // The cheapest tangent point whose two legs (end effector -> P_tan -> target), swept by half
    // the margin, touch no other obstacle; the cheapest one if every side is blocked.
    int pick = 0;
    for (int c = 0; c < n; ++c) {
      if (legs_clear(in, j, ee, cands[static_cast<std::size_t>(c)], in.target.position,
                     0.5 * p.wall_margin)) {
        pick = c;
        break;
      }
    }
    data.tangential_active = true;
    data.tangential_obstacle = j;
    data.tangential_obstacle_id = ob.id;
    data.p_tan = cands[static_cast<std::size_t>(pick)];
    return;
  }
}

}  // namespace

namespace stages {

void tangential_mode(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  const Vec3& ee = out.ee_position;
  update_tangential(model, data, in, ee);
  if (data.tangential_active) {
    out.tangential_active = true;
    out.tangential_obstacle = data.tangential_obstacle;
    out.p_tan = data.p_tan;
    out.v_tan = tangential_velocity(model.params, ee, data.p_tan);
  }
}

}  // namespace stages

}  // namespace ivpf
