// Improved repulsive field: eqs. (12)-(21), and the plain VPF repulsion of eqs. (2) and (4).
// The derivation of the gradient is in docs/ivpf.md, "The repulsive gradient".
#include <algorithm>
#include <cmath>

#include "ivpf/fields.hpp"
#include "repulsive_field_kernel.hpp"

namespace ivpf {
namespace {

// Whether n is a whole number in [0, 64] (the parameter sets' n = 10 and 5): the test of
// std::floor(n) == n without the libm call (the x86-64 baseline has no roundsd).
bool whole_exponent(double n) noexcept {
  return n >= 0.0 && n <= 64.0 && static_cast<double>(static_cast<unsigned>(n)) == n;
}

// x^k and y^k by repeated squaring, side by side: each the same products in the same order as
// squaring it alone. Within a few ulp of std::pow, at a tenth of its cost.
// (On locals, written out once: accumulated in the references, GCC kept them in memory, and
// its packed load of the two stored one by one stalled on every iteration.)
void powers(double x, double y, unsigned k, double& xk, double& yk) noexcept {
  double px = 1.0;
  double py = 1.0;
  while (k != 0U) {
    if ((k & 1U) != 0U) {
      px *= x;
      py *= y;
    }
    x *= x;
    y *= y;
    k >>= 1U;
  }
  xk = px;
  yk = py;
}

// The two powers of eq. (13), (1 / (1 + r V))^n and (r V / (1 + r V))^n, for a speed V > 0 (1 and
// 0 otherwise): by repeated squaring when n is a whole number up to 64, std::pow otherwise.
void speed_powers(const Parameters& p, double v, double& inv_n, double& rv_n) noexcept {
  inv_n = 1.0;
  rv_n = 0.0;
  if (!(v > 0.0)) {
    return;
  }
  const double rv = p.r * v;
  const double inv = 1.0 / (1.0 + rv);
  if (whole_exponent(p.n)) {
    powers(inv, rv * inv, static_cast<unsigned>(p.n), inv_n, rv_n);  // both in one loop
  } else {
    inv_n = std::pow(inv, p.n);
    rv_n = std::pow(rv * inv, p.n);
  }
}

}  // namespace

double range_of_action(const Parameters& p, double v_obs) noexcept {
  if (!(v_obs > p.v_static_epsilon)) {
    return p.rho_01;  // eq. (21), V_obs = 0
  }
  if (v_obs > p.v_obs0) {
    return p.rho_02;  // eq. (21), V_obs > V_obs0
  }
  return p.rho_01 + (p.rho_02 - p.rho_01) / p.v_obs0 * v_obs;  // eq. (21), 0 < V_obs <= V_obs0
}

double sigma_s(const Parameters& p, double theta_rob_tar, double v_obs) noexcept {
  // Eq. (13): (a theta + (r V)^n) / (1 + r V)^n, written as a theta / (1 + rV)^n +
  // (rV / (1 + rV))^n so that neither power overflows for a fast obstacle.
  double inv_n = 1.0;
  double rv_n = 0.0;
  speed_powers(p, v_obs, inv_n, rv_n);
  return p.a * theta_rob_tar * inv_n + rv_n;
}

double sigma_d(const Parameters& p, double theta_rob_vobs, double v_obs) noexcept {
  return field_kernel::sigma_d(p, theta_rob_vobs, v_obs);
}

ObstacleMotion obstacle_motion(const Parameters& p, const Vec3& v_obs) noexcept {
  ObstacleMotion m;
  m.velocity = v_obs;
  m.speed = v_obs.norm();
  m.rho_0 = range_of_action(p, m.speed);
  speed_powers(p, m.speed, m.inv_n, m.rv_n);  // as sigma_s() and eq. (19) take them
  if (m.speed > p.v_static_epsilon) {
    m.v_hat = v_obs * (1.0 / m.speed);  // as the field wrote it for every pair
  }
  return m;
}

RepulsiveTerms repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                               const Vec3& v_obs) noexcept {
  return repulsive_field(p, g, target, obstacle_motion(p, v_obs));
}

RepulsiveTerms repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                               const ObstacleMotion& motion) noexcept {
  RepulsiveTerms t;
  repulsive_field(p, g, target, motion, t);
  return t;
}

void repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                     const ObstacleMotion& motion, RepulsiveTerms& t) noexcept {
  field_kernel::repulsive_terms(p, g, target, motion, t);
}

RepulsiveTerms vpf_repulsive_field(const Parameters& p, const RepulsiveGeometry& g) noexcept {
  RepulsiveTerms t;
  t.rho_0 = p.rho_01;
  t.rho_b = std::max(g.rho_b, p.rho_min);
  if (!(g.rho_b <= t.rho_0)) {
    return t;  // eq. (2)
  }
  t.in_range = true;
  const double f = 1.0 / t.rho_b - 1.0 / t.rho_0;
  t.potential = 0.5 * p.k * f * f;            // eq. (2)
  t.w1 = p.k * f / (t.rho_b * t.rho_b);       // eq. (4)
  t.grad_rho = g.n_hat;
  t.velocity = t.w1 * g.n_hat;
  const double vn = t.velocity.norm();
  if (p.max_repulsive_speed > 0.0 && vn > p.max_repulsive_speed) {
    t.velocity *= p.max_repulsive_speed / vn;
  }
  return t;
}

Mat3 obstacle_direction_jacobian(const geometry::Shape& obstacle, const Vec3& p_j,
                                 const Vec3& n_hat, double rho_b) noexcept {
  return field_kernel::direction_jacobian(obstacle, p_j, n_hat, rho_b);
}

}  // namespace ivpf
