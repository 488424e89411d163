#pragma once
// The repulsive field of one (link, obstacle) pair, eqs. (12)-(20), and d n_hat / d O, inline:
// the repulsion stage evaluates them once per pair in range and calls them here without a
// function boundary (repulsion.cpp); the public functions of fields.hpp wrap them
// (repulsive_field.cpp). Internal to the library.
#include <algorithm>
#include <array>
#include <cmath>
#include <variant>

#include "ivpf/fields.hpp"

namespace ivpf::field_kernel {

constexpr double kSinEpsilon = 1e-9;

// theta = angle(a, b) for unit a, b, from s = |a x b| and c = a . b. At sin(theta) ~ 0 the
// direction of the angles' gradients is undefined: the callers return zero there.
// Inlined: called out of line, its vectors went through memory as scalars and came back as
// packed loads, a store-forwarding stall on every call (docs/performance.md).
[[gnu::always_inline]] inline double angle_of(const Vec3& a, const Vec3& b, double& s, double& c) noexcept {
  s = a.cross(b).norm();
  c = a.dot(b);
  return angle_from_sin_cos(s, c);
}

// sigma_d(), eq. (14).
[[gnu::always_inline]] inline double sigma_d(const Parameters& p, double theta_rob_vobs, double v_obs) noexcept {
  return p.b * v_obs * theta_rob_vobs;  // eq. (14)
}

// repulsive_field(p, g, target, motion, t).
[[gnu::always_inline]] inline void repulsive_terms(const Parameters& p, const RepulsiveGeometry& g,
                                                   const Vec3& target, const ObstacleMotion& motion,
                                                   RepulsiveTerms& t) noexcept {
  const double speed = motion.speed;
  t.rho_0 = motion.rho_0;
  t.rho_b = std::max(g.rho_b, p.rho_min);
  if (!(g.rho_b < t.rho_0)) {
    return;  // eq. (12): U_rep = 0 outside rho_0
  }
  t.in_range = true;

  // Angles (docs/ivpf.md, "angles"): theta_rob_tar between P_j->O_j (= n_hat) and X->T, X = O_j
  // (kArmPoint) or P_j (kObstaclePoint); theta_rob_Vobs between O_j->P_j (= -n_hat) and V_obs.
  // The gradients as vector operations (d theta = -d cos(theta) / sin(theta), d cos(theta) / dO =
  // da^T b + db^T a); no 3 x 3 matrix is formed: d g_hat / dO = -(I - g g^T) / |T - X| dX/dO
  // applied to n_hat is -dX/dO^T (n_hat - cos(theta) g_hat) / |T - X|, with dX/dO = I for the arm
  // point and dP/dO = I - n n^T - rho_b dn/dO for the obstacle's point P = O - rho_b n_hat.
  // Every quotient as a product with one reciprocal (a division costs several multiplications).
  const bool from_obstacle = p.theta_rob_tar_origin == TargetAngleOrigin::kObstaclePoint;
  const Vec3 to_target = target - (from_obstacle ? g.p_j : g.o_j);
  const double dist_target = to_target.norm();
  if (dist_target > 1e-12) {
    const double inv_dist = 1.0 / dist_target;
    const Vec3 g_hat = to_target * inv_dist;
    double s = 0.0;
    double c = 0.0;
    t.theta_rob_tar = angle_of(g.n_hat, g_hat, s, c);
    if (s < kSinEpsilon) {
      t.grad_theta_rob_tar.setZero();
    } else if (!from_obstacle) {
      t.grad_theta_rob_tar =
          ((g.n_hat - c * g_hat) * inv_dist - g.dn_do.transpose() * g_hat) * (1.0 / s);
    } else {
      const Vec3 w = (g.n_hat - c * g_hat) * inv_dist;
      const Vec3 u = w - g.n_hat.dot(w) * g.n_hat - g.rho_b * (g.dn_do.transpose() * w);  // dP/dO^T w
      t.grad_theta_rob_tar = (u - g.dn_do.transpose() * g_hat) * (1.0 / s);
    }
  }
  if (speed > p.v_static_epsilon) {
    // a = -n_hat, da/dO = -dn/dO, b = v_hat (constant): grad = dn^T v_hat / sin(theta).
    // v_hat is the obstacle's (obstacle_motion()), not recomputed per pair.
    const Vec3& v_hat = motion.v_hat;
    double s = 0.0;
    double c = 0.0;
    t.theta_rob_vobs = angle_of(-g.n_hat, v_hat, s, c);
    if (s < kSinEpsilon) {
      t.grad_theta_rob_vobs.setZero();
    } else {
      t.grad_theta_rob_vobs = (g.dn_do.transpose() * v_hat) * (1.0 / s);
    }
  }

  t.sigma_s = p.a * t.theta_rob_tar * motion.inv_n + motion.rv_n;  // sigma_s(), eq. (13)
  t.sigma_d = field_kernel::sigma_d(p, t.theta_rob_vobs, speed);
  double x = p.m * (t.sigma_s + t.sigma_d);
  if (x > p.max_exponent) {
    x = p.max_exponent;
    t.exponent_clamped = true;
  }
  t.exponent = x;
  const double e = std::exp(x);
  const double inv_b = 1.0 / t.rho_b;
  const double f = inv_b - 1.0 / t.rho_0;
  const double s1 = p.k * f * (inv_b * inv_b);  // s_1 of eqs. (18)-(20)
  const double s2 = 0.5 * p.k * f * f;              // s_2
  t.potential = s2 * e;                             // eq. (12)
  t.grad_rho = g.n_hat;

  // -grad U = w1 grad(rho_b) - w2 grad(theta_rob_tar) - w3 grad(theta_rob_Vobs): eq. (16) with
  // the paper's "Delta" read as the descent direction of each angle (docs/ivpf.md).
  t.w1 = s1 * e;  // eq. (18)
  if (!t.exponent_clamped) {
    t.w2 = s2 * p.a * p.m * motion.inv_n * e;  // eq. (19)
    t.w3 = s2 * p.m * p.b * speed * e;                                      // eq. (20)
  }
  t.velocity = t.w1 * t.grad_rho - t.w2 * t.grad_theta_rob_tar - t.w3 * t.grad_theta_rob_vobs;
  const double vn = t.velocity.norm();
  if (p.max_repulsive_speed > 0.0 && vn > p.max_repulsive_speed) {
    t.velocity *= p.max_repulsive_speed / vn;
  }
}

// (I - n n^T) * inv and (that - e e^T * inv), written column by column into `m` (inlined).
// Every coefficient is the one Eigen's expressions formed, (I inv)_ij - (n_i inv) n_j and
// m_ij - (e_i inv) e_j; what changed is the traversal. The whole-matrix expressions were evaluated
// in linear packets (coefficients 0-1, 2-3, ...) on a stack temporary while the outer product went
// column by column (0-1 and 2, 3-4 and 5, ...), and the result was then copied to
// RepulsiveGeometry::dn_do in linear packets again: loads straddling two stores, a store-forwarding
// stall on every pair in range (perf annotate, docs/performance.md). Built in place, one column at a
// time (a packet and a scalar), it is read back the same way by the transposed products of
// repulsive_terms(). The identity comes from a constant (packet loads) rather than Eigen's
// nullary expression.
inline constexpr std::array<double, 9> kIdentity3{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
[[gnu::always_inline]] inline void projector(const Vec3& n_hat, double inv, Mat3& m) noexcept {
  const Vec3 ns = n_hat * inv;
  for (int j = 0; j < 3; ++j) {
    m.col(j) = Eigen::Map<const Vec3>(&kIdentity3[static_cast<std::size_t>(3 * j)]) * inv - ns * n_hat[j];
  }
}
[[gnu::always_inline]] inline void remove_axis(const Vec3& e, double inv, Mat3& m) noexcept {
  const Vec3 es = e * inv;
  for (int j = 0; j < 3; ++j) {
    m.col(j) -= es * e[j];
  }
}

// obstacle_direction_jacobian(), into `out`.
[[gnu::always_inline]] inline void direction_jacobian(const geometry::Shape& obstacle, const Vec3& p_j,
                                                      const Vec3& n_hat, double rho_b, Mat3& out) noexcept {
  // (I - n n^T - e e^T) / (rho + r): one reciprocal.
  const double rho = std::max(rho_b, 1e-9);
  if (const auto* sp = std::get_if<geometry::Sphere>(&obstacle)) {
    projector(n_hat, 1.0 / (rho + sp->radius), out);
    return;
  }
  if (const auto* cap = std::get_if<geometry::Capsule>(&obstacle)) {
    const double inv = 1.0 / (rho + cap->radius);
    const Vec3 core = p_j - cap->radius * n_hat;
    const Vec3 ab = cap->b - cap->a;
    const double len2 = ab.squaredNorm();
    const double tpar = len2 > 0.0 ? (core - cap->a).dot(ab) / len2 : 0.0;
    projector(n_hat, inv, out);
    if (len2 > 0.0 && tpar > 1e-9 && tpar < 1.0 - 1e-9) {
      remove_axis(ab * (1.0 / std::sqrt(len2)), inv, out);
    }
    return;
  }
  if (const auto* box = std::get_if<geometry::Box>(&obstacle)) {
    const Vec3 local = box->rotation.transpose() * (p_j - box->center);
    int clamped = 0;
    int free_axis = -1;
    for (int k = 0; k < 3; ++k) {
      const double h = box->half_extents[k];
      if (std::abs(local[k]) >= h - 1e-9 * std::max(1.0, h)) {
        ++clamped;
      } else {
        free_axis = k;
      }
    }
    if (clamped >= 3) {
      projector(n_hat, 1.0 / rho, out);  // vertex: n turns like around a point
      return;
    }
    if (clamped == 2 && free_axis >= 0) {
      const double inv = 1.0 / rho;
      projector(n_hat, inv, out);  // edge: like around a line
      remove_axis(box->rotation.col(free_axis), inv, out);
      return;
    }
    out.setZero();  // face (or inside): n is the constant face normal
    return;
  }
  if (const auto* hull = std::get_if<geometry::ConvexHull>(&obstacle)) {
    const Vec3 core = p_j - hull->radius * n_hat;
    for (int i = 0; i < hull->count; ++i) {
      if ((hull->vertices[static_cast<std::size_t>(i)] - core).norm() < 1e-9) {
        projector(n_hat, 1.0 / (rho + hull->radius), out);
        return;
      }
    }
    out.setZero();  // face or edge: treated as a face (docs/ivpf.md)
    return;
  }
  out.setZero();
}

// obstacle_direction_jacobian().
[[gnu::always_inline]] inline Mat3 direction_jacobian(const geometry::Shape& obstacle, const Vec3& p_j,
                                                      const Vec3& n_hat, double rho_b) noexcept {
  Mat3 m;
  direction_jacobian(obstacle, p_j, n_hat, rho_b, m);
  return m;
}

}  // namespace ivpf::field_kernel
