#pragma once
// The velocity fields of the IVPF (section 2 of the paper), one function per equation group.
// Pure functions on fixed-size types: no heap, no exceptions.
#include <array>
#include <cmath>

#include "ivpf/geometry/shapes.hpp"
#include "ivpf/parameters.hpp"
#include "kinematics/types.hpp"

namespace ivpf {

using kinematics::Mat3;
using kinematics::Quat;
using kinematics::Vec3;

// The angle in [0, pi] between two vectors from s = |a x b| >= 0 and c = a . b: std::atan2(s, c)
// within 3 ulp of max(angle, 1) (tests/ivpf/field/test_fields.cpp checks it against std::atan2), at about two thirds of
// its cost, and inlined so that the angles of a pair overlap with the work around them (two per
// repulsive pair: the largest single libm cost of the crowded cycle, docs/performance.md).
// Reduced to x = min/max of (s, |c|) in [0, 1], then by atan(x) = pi/6 + atan((x sqrt3 - 1) /
// (x + sqrt3)) above tan(pi/12), both in one division; atan(x) = x + x^3 P(x^2) on
// [0, tan(pi/12)] with P the degree-7 Chebyshev fit of (atan(sqrt t) - sqrt t) / t^1.5 (relative
// error 6e-17 of atan; coefficients computed for this project with mpmath's chebyfit).
[[gnu::always_inline]] inline double angle_from_sin_cos(double s, double c) noexcept {
  constexpr double kSqrt3 = 1.7320508075688772935;
  constexpr double kTan15Deg = 0.26794919243112270647;
  constexpr double kPi = 3.14159265358979323846;
  const double ac = std::abs(c);
  const bool swap = s > ac;  // above pi/4 from the nearer axis: atan of the inverse ratio
  const double num = swap ? ac : s;
  const double den = swap ? s : ac;
  const bool shift = num > kTan15Deg * den;
  const double n2 = shift ? num * kSqrt3 - den : num;
  const double d2 = shift ? num + kSqrt3 * den : den;
  if (!(d2 > 0.0)) return std::signbit(c) ? kPi : 0.0;  // s = c = 0 (or NaN): atan2's zeros
  const double x = n2 / d2;
  const double t = x * x;
  double poly = 0.04578559472830506;
  poly = poly * t - 0.06522051309586488;
  poly = poly * t + 0.07683735512306385;
  poly = poly * t - 0.09090624586290096;
  poly = poly * t + 0.11111105955136967;
  poly = poly * t - 0.1428571423967277;
  poly = poly * t + 0.19999999999842993;
  poly = poly * t - 0.3333333333333324;
  double r = x + x * t * poly;
  r += shift ? kPi / 6.0 : 0.0;
  r = swap ? kPi / 2.0 - r : r;
  return std::signbit(c) ? kPi - r : r;
}

// The goal of the end effector: a position and, optionally, an orientation.
struct Target {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
  bool has_orientation = false;
};

// --- Attraction, eqs. (9)-(10) ------------------------------------------------------------------
// Linear attractive velocity of the end effector at p towards the target position: zeta * rho_g
// along the direction to the target inside rho_g0, constant speed zeta * s outside.
Vec3 attractive_linear_velocity(const Parameters& p, const Vec3& ee, const Vec3& target) noexcept;

// --- Attractive angular velocity, eq. (11) ------------------------------------------------------
// r_ee: orientation of the tool frame; actuator: the joint-6 actuator point (tool point minus the
// hand length along the approach axis z6). `aim` is what B points at: the target position for
// eq. (11), the tangent point P_tan for the tangential mode.
Vec3 attractive_angular_velocity(const Parameters& p, const Mat3& r_ee, const Vec3& actuator,
                                 const Vec3& aim, const Target& target) noexcept;

// --- Repulsion, eqs. (12)-(21) ------------------------------------------------------------------
// Range of action rho_0 of an obstacle moving at speed v_obs, eq. (21).
double range_of_action(const Parameters& p, double v_obs) noexcept;
// Static velocity-direction factor sigma_s, eq. (13).
double sigma_s(const Parameters& p, double theta_rob_tar, double v_obs) noexcept;
// Dynamic velocity-direction factor sigma_d, eq. (14).
double sigma_d(const Parameters& p, double theta_rob_vobs, double v_obs) noexcept;

// The geometry of one (arm point, obstacle) pair that the repulsive field needs.
struct RepulsiveGeometry {
  Vec3 o_j;      // closest point on the arm
  Vec3 p_j;      // closest point on the obstacle
  Vec3 n_hat;    // unit vector from the obstacle towards the arm (gradient of rho_b wrt O_j)
  double rho_b;  // signed distance (clamped to rho_min inside the field)
  // d n_hat / d O_j: how the direction obstacle -> arm turns when O_j moves (zero on a box face,
  // (I - n n^T) / (rho_b + R) near a sphere of radius R, ...). See obstacle_direction_jacobian().
  Mat3 dn_do;
};

// Everything eq. (12)-(21) computes for one pair, for diagnostics and tests.
struct RepulsiveTerms {
  double rho_b = 0.0;         // the distance used (>= rho_min)
  double rho_0 = 0.0;         // eq. (21)
  double theta_rob_tar = 0.0; // angle between P_j->O_j and O_j->T or P_j->T (docs/ivpf.md)
  double theta_rob_vobs = 0.0;// angle between O_j->P_j and V_obs
  double sigma_s = 0.0;
  double sigma_d = 0.0;
  double exponent = 0.0;      // m (sigma_s + sigma_d), after clamping
  bool exponent_clamped = false;
  double potential = 0.0;     // U_rep, eq. (12)
  double w1 = 0.0, w2 = 0.0, w3 = 0.0;  // eqs. (18)-(20)
  Vec3 grad_rho = Vec3::Zero();          // nabla rho_b
  Vec3 grad_theta_rob_tar = Vec3::Zero();
  Vec3 grad_theta_rob_vobs = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();          // v_rep = -nabla U_rep, eq. (16)
  bool in_range = false;                 // rho_b < rho_0
};

// What eqs. (13), (19)-(21) take from the obstacle's velocity alone: the same for every pair of
// that obstacle, so the controller computes it once per obstacle (the powers are the costly part).
struct ObstacleMotion {
  Vec3 velocity = Vec3::Zero();  // V_obs [m/s]
  double speed = 0.0;            // |V_obs|
  double rho_0 = 0.0;            // eq. (21)
  double inv_n = 1.0;            // (1 / (1 + r |V_obs|))^n (1 when |V_obs| = 0)
  double rv_n = 0.0;             // (r |V_obs| / (1 + r |V_obs|))^n (0 when |V_obs| = 0)
  Vec3 v_hat = Vec3::Zero();     // V_obs / |V_obs| when |V_obs| > v_static_epsilon (else zero)
};
ObstacleMotion obstacle_motion(const Parameters& p, const Vec3& v_obs) noexcept;

// Improved repulsive field, eqs. (12)-(21), at one pair. v_obs: obstacle velocity (m/s).
RepulsiveTerms repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                               const Vec3& v_obs) noexcept;
// The same with the obstacle's factors computed beforehand (obstacle_motion(p, v_obs)): the
// same numbers.
RepulsiveTerms repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                               const ObstacleMotion& motion) noexcept;
// The same, written into `out`, which must come in default-constructed (RepulsiveTerms{}): the
// step's form, with no 200-byte temporary zeroed and copied on every pair.
void repulsive_field(const Parameters& p, const RepulsiveGeometry& g, const Vec3& target,
                     const ObstacleMotion& motion, RepulsiveTerms& out) noexcept;

// Plain VPF repulsion, eqs. (2) and (4): k (1/rho - 1/rho_0) / rho^2 along n_hat, rho_0 = rho_01.
RepulsiveTerms vpf_repulsive_field(const Parameters& p, const RepulsiveGeometry& g) noexcept;

// d n_hat / d O for the closest point p_j of `obstacle` to a point at distance rho_b along n_hat.
Mat3 obstacle_direction_jacobian(const geometry::Shape& obstacle, const Vec3& p_j,
                                 const Vec3& n_hat, double rho_b) noexcept;

// --- Tangential velocity, eq. (22) --------------------------------------------------------------
// True when the wall (the box, its thinnest axis the normal) stands between the end effector and
// the target: they are on opposite sides of its slab, and the straight segment between them
// meets the wall's plane within its extent grown by `lateral_margin`.
bool wall_separates(const Vec3& ee, const Vec3& target, const geometry::Box& box,
                    double lateral_margin) noexcept;
// The tangent point P_tan for an end effector at ee going to target past the box (docs/ivpf.md,
// "tangential velocity"); candidates farther than p.tangent_max_reach from `shoulder` (the
// robot's, kinematics::Model::shoulder) are dropped. Returns false when no candidate is usable.
bool tangent_point(const Parameters& p, const Vec3& shoulder, const geometry::Box& box,
                   const Vec3& ee, const Vec3& target, Vec3& p_tan) noexcept;
// All usable tangent points (at most 4, one per edge of the expanded boundary), cheapest path
// first. Returns how many were written.
int tangent_candidates(const Parameters& p, const Vec3& shoulder, const geometry::Box& box,
                       const Vec3& ee, const Vec3& target, std::array<Vec3, 4>& out) noexcept;
// v_tan = (mu * rho_t + delta) along ee -> P_tan, eq. (22).
Vec3 tangential_velocity(const Parameters& p, const Vec3& ee, const Vec3& p_tan) noexcept;

}  // namespace ivpf
