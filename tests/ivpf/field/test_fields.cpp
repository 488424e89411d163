// Each field term alone against hand-computed values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include "ivpf/fields.hpp"
#include "kinematics/model.hpp"
#include "kinematics/orientation.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using ivpf::Mat3;
using ivpf::Vec3;
namespace geo = ivpf::geometry;

TEST_GROUP(AttractiveField){};

TEST(AttractiveField, LinearInsideRhoG0) {
  ivpf::Parameters p;
  p.zeta = 2.0;
  p.rho_g0 = 0.1;
  const Vec3 v = ivpf::attractive_linear_velocity(p, Vec3(0, 0, 0), Vec3(0.03, 0.04, 0));
  DOUBLES_EQUAL(0.06, v.x(), 1e-15);  // zeta * (T - p), |v| = zeta * rho_g = 0.1
  DOUBLES_EQUAL(0.08, v.y(), 1e-15);
}

TEST(AttractiveField, ConstantSpeedOutsideAndContinuousAtRhoG0) {
  ivpf::Parameters p;
  p.zeta = 2.0;
  p.rho_g0 = 0.1;
  const Vec3 far = ivpf::attractive_linear_velocity(p, Vec3(0, 0, 0), Vec3(3.0, 0, 4.0));
  DOUBLES_EQUAL(0.2, far.norm(), 1e-15);  // zeta * s with s = rho_g0
  DOUBLES_EQUAL(0.12, far.x(), 1e-15);
  const Vec3 in = ivpf::attractive_linear_velocity(p, Vec3(0, 0, 0), Vec3(0.1 - 1e-12, 0, 0));
  const Vec3 out = ivpf::attractive_linear_velocity(p, Vec3(0, 0, 0), Vec3(0.1, 0, 0));
  DOUBLES_EQUAL(in.norm(), out.norm(), 1e-11);
  p.s = 0.5;  // an explicit s is used as given
  DOUBLES_EQUAL(1.0, ivpf::attractive_linear_velocity(p, Vec3::Zero(), Vec3(5, 0, 0)).norm(), 1e-15);
}

TEST(AttractiveField, AngularVelocityIsZetaATimesEulerAnglesOfTheRotationFromAToB) {
  ivpf::Parameters p;
  p.zeta_a = 0.5;
  p.max_angular_speed = 0.0;
  p.orientation = ivpf::OrientationMode::kPointAtTarget;
  // Hand pointing along +z (identity tool rotation), actuator at the origin, aim along a
  // direction 0.3 rad from +z towards +x: the rotation is 0.3 rad about +y.
  const double th = 0.3;
  const Vec3 aim(std::sin(th), 0.0, std::cos(th));
  const Vec3 w = ivpf::attractive_angular_velocity(p, Mat3::Identity(), Vec3::Zero(), aim, {});
  DOUBLES_EQUAL(0.0, w.x(), 1e-12);
  DOUBLES_EQUAL(0.5 * th, w.y(), 1e-12);  // Euler XYZ of Ry(0.3) is (0, 0.3, 0)
  DOUBLES_EQUAL(0.0, w.z(), 1e-12);
}

TEST(AttractiveField, FullOrientationUsesTheErrorRotation) {
  ivpf::Parameters p;
  p.zeta_a = 2.0;
  p.max_angular_speed = 0.0;
  p.orientation = ivpf::OrientationMode::kFullOrientation;
  ivpf::Target t;
  t.has_orientation = true;
  t.orientation = ivpf::Quat(Eigen::AngleAxisd(0.2, Vec3::UnitZ()));
  const Vec3 w = ivpf::attractive_angular_velocity(p, Mat3::Identity(), Vec3::Zero(), Vec3::UnitZ(), t);
  DOUBLES_EQUAL(0.4, w.z(), 1e-12);
  DOUBLES_EQUAL(0.0, w.head<2>().norm(), 1e-12);
}

namespace {
Mat3 rxyz(const Vec3& e) {
  return (Eigen::AngleAxisd(e.x(), Vec3::UnitX()) * Eigen::AngleAxisd(e.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(e.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}
}  // namespace

// Eq. (11) away from single-axis cases, where Euler angles and the rotation vector differ and
// rotations do not commute: a tilted hand, an oblique aim. The rotation Rx(wx/za) Ry(wy/za)
// Rz(wz/za) rebuilt from the command must be the one that turns the hand's axis A onto the aim B
// about A x B (Eigen's FromTwoVectors, an independent construction), and it must differ from
// the rotation vector's reading.
TEST(AttractiveField, PointAtTargetLawOnATiltedHandAndAnObliqueAim) {
  ivpf::Parameters p;
  p.zeta_a = 0.5;
  p.max_angular_speed = 0.0;
  p.orientation = ivpf::OrientationMode::kPointAtTarget;
  const Mat3 r_ee = rxyz(Vec3(0.4, -0.7, 1.1));
  const Vec3 actuator(0.1, -0.2, 0.3);
  const Vec3 aim = actuator + Vec3(0.3, 0.25, -0.2);
  const Vec3 a_dir = r_ee.col(2);
  const Vec3 b_dir = (aim - actuator).normalized();
  const Mat3 expect = Eigen::Quaterniond::FromTwoVectors(a_dir, b_dir).toRotationMatrix();
  CHECK((expect * a_dir - b_dir).norm() < 1e-12);

  p.angular_law = ivpf::AngularLaw::kEulerXyz;
  const Vec3 w = ivpf::attractive_angular_velocity(p, r_ee, actuator, aim, {});
  CHECK((rxyz(w / p.zeta_a) - expect).norm() < 1e-12);
  p.angular_law = ivpf::AngularLaw::kRotationVector;
  const Vec3 wv = ivpf::attractive_angular_velocity(p, r_ee, actuator, aim, {});
  const Eigen::AngleAxisd aa(expect);
  CHECK((wv / p.zeta_a - aa.angle() * aa.axis()).norm() < 1e-12);
  CHECK((w - wv).norm() > 1e-3);  // the two laws are told apart here
}

// The full-orientation extension: the error rotation is R_t R_ee^T (base axes), not R_ee^T R_t;
// with non-commuting rotations the two differ, and the command must rebuild the first.
TEST(AttractiveField, FullOrientationErrorIsTargetTimesToolTransposeForNonCommutingRotations) {
  ivpf::Parameters p;
  p.zeta_a = 2.0;
  p.max_angular_speed = 0.0;
  p.orientation = ivpf::OrientationMode::kFullOrientation;
  p.angular_law = ivpf::AngularLaw::kEulerXyz;
  const Mat3 r_ee = rxyz(Vec3(0.3, 0.5, -0.2));
  ivpf::Target t;
  t.has_orientation = true;
  const Mat3 r_t = rxyz(Vec3(-0.4, 0.2, 0.6));
  t.orientation = ivpf::Quat(r_t);
  const Mat3 base = r_t * r_ee.transpose();
  const Mat3 body = r_ee.transpose() * r_t;
  CHECK((base - body).norm() > 0.05);
  const Vec3 w = ivpf::attractive_angular_velocity(p, r_ee, Vec3::Zero(), Vec3::UnitZ(), t);
  CHECK((rxyz(w / p.zeta_a) - base).norm() < 1e-12);
  CHECK((rxyz(w / p.zeta_a) - body).norm() > 0.05);
}

TEST(AttractiveField, AngularSpeedSaturates) {
  ivpf::Parameters p;
  p.zeta_a = 10.0;
  p.max_angular_speed = 0.5;
  const Vec3 w = ivpf::attractive_angular_velocity(p, Mat3::Identity(), Vec3::Zero(), Vec3::UnitX(), {});
  DOUBLES_EQUAL(0.5, w.norm(), 1e-12);
}

TEST(AttractiveField, NoAngularAttractionInVpfMode) {
  ivpf::Parameters p;
  p.orientation = ivpf::OrientationMode::kNone;
  const Vec3 w = ivpf::attractive_angular_velocity(p, Mat3::Identity(), Vec3::Zero(), Vec3::UnitX(), {});
  DOUBLES_EQUAL(0.0, w.norm(), 0.0);
}

TEST_GROUP(RangeOfAction){};

TEST(RangeOfAction, BreakpointsOfEquation21) {
  ivpf::Parameters p;
  p.rho_01 = 0.1;
  p.rho_02 = 0.3;
  p.v_obs0 = 0.2;
  DOUBLES_EQUAL(0.1, ivpf::range_of_action(p, 0.0), 0.0);         // V = 0
  DOUBLES_EQUAL(0.2, ivpf::range_of_action(p, 0.1), 1e-15);       // halfway
  DOUBLES_EQUAL(0.3, ivpf::range_of_action(p, 0.2), 1e-15);       // V = V_obs0 (linear branch)
  DOUBLES_EQUAL(0.3, ivpf::range_of_action(p, 0.2 + 1e-9), 0.0);  // V > V_obs0
  DOUBLES_EQUAL(0.3, ivpf::range_of_action(p, 5.0), 0.0);
  DOUBLES_EQUAL(0.1 + 1e-6, ivpf::range_of_action(p, 1e-6), 1e-15);  // continuous at 0+
}

TEST_GROUP(VelocityDirectionFactors){};

TEST(VelocityDirectionFactors, StaticObstacleSigmaSIsAThetaAndSigmaDVanishes) {
  ivpf::Parameters p;  // a = 2, r = 200, n = 10 (Table 1)
  p.a = 2.0;
  p.r = 200.0;
  p.n = 10.0;
  DOUBLES_EQUAL(2.0 * 1.2, ivpf::sigma_s(p, 1.2, 0.0), 1e-15);
  DOUBLES_EQUAL(0.0, ivpf::sigma_d(p, 1.2, 0.0), 0.0);
  // V_obs << V_ref = 1/r = 5 mm/s: still ~ a theta.
  DOUBLES_EQUAL(2.0 * 1.2, ivpf::sigma_s(p, 1.2, 1e-7), 1e-3);
}

TEST(VelocityDirectionFactors, FastObstacleSigmaSTendsToOne) {
  ivpf::Parameters p;
  p.a = 2.0;
  p.r = 200.0;
  p.n = 10.0;
  // V_obs >> V_ref: (rV/(1+rV))^n -> 1 and a theta / (1+rV)^n -> 0.
  const double v = 2.0;  // rV = 400
  const double expected = std::pow(400.0 / 401.0, 10.0) + 2.0 * 3.0 / std::pow(401.0, 10.0);
  // Within 2e-15: rV / (1 + rV) is rounded once and the tenth power multiplies that rounding by
  // ten (std::pow of the rounded ratio is itself 1e-15 from this expression).
  DOUBLES_EQUAL(expected, ivpf::sigma_s(p, 3.0, v), 2e-15);
  DOUBLES_EQUAL(1.0, ivpf::sigma_s(p, 3.0, 1e3), 1e-4);
  // Eq. (13) as printed, evaluated directly where it does not overflow:
  const double vv = 0.01;
  const double printed = (2.0 * 0.7 + std::pow(200.0 * vv, 10.0)) / std::pow(1.0 + 200.0 * vv, 10.0);
  DOUBLES_EQUAL(printed, ivpf::sigma_s(p, 0.7, vv), 1e-15);
}

TEST(VelocityDirectionFactors, SigmaDIsBTimesSpeedTimesAngle) {
  ivpf::Parameters p;
  p.b = 5.0;
  DOUBLES_EQUAL(5.0 * 0.2 * 2.5, ivpf::sigma_d(p, 2.5, 0.2), 1e-15);  // eq. (14)
}

TEST_GROUP(RepulsiveTerms){};

TEST(RepulsiveTerms, AnglesFollowTheBehaviourTheTextDescribes) {
  // Sphere at the origin; target on +x. An arm point on the target side gets theta_rob_tar = 0
  // (small repulsion), one on the far side gets pi (large repulsion).
  ivpf::Parameters p;
  p.m = 1.0;
  p.a = 1.0;
  const geo::Sphere s{Vec3::Zero(), 0.1};
  ivpf::RepulsiveGeometry near;
  near.o_j = Vec3(0.15, 0, 0);
  near.p_j = Vec3(0.1, 0, 0);
  near.n_hat = Vec3::UnitX();
  near.rho_b = 0.05;
  near.dn_do = ivpf::obstacle_direction_jacobian(s, near.p_j, near.n_hat, near.rho_b);
  ivpf::RepulsiveGeometry far = near;
  far.o_j = -near.o_j;
  far.p_j = -near.p_j;
  far.n_hat = -near.n_hat;
  const Vec3 target(0.5, 0, 0);
  const ivpf::RepulsiveTerms tn = ivpf::repulsive_field(p, near, target, Vec3::Zero());
  const ivpf::RepulsiveTerms tf = ivpf::repulsive_field(p, far, target, Vec3::Zero());
  DOUBLES_EQUAL(0.0, tn.theta_rob_tar, 1e-12);
  DOUBLES_EQUAL(std::numbers::pi, tf.theta_rob_tar, 1e-12);
  CHECK(tf.potential > tn.potential * 20.0);  // e^(m a pi) / e^0 = 23.1
  DOUBLES_EQUAL(std::exp(std::numbers::pi), tf.potential / tn.potential, 1e-9);
  // An obstacle moving straight at the arm point: theta_rob_Vobs = pi (eq. 14 largest).
  const ivpf::RepulsiveTerms tm = ivpf::repulsive_field(p, near, target, Vec3(0.1, 0, 0));
  DOUBLES_EQUAL(std::numbers::pi, tm.theta_rob_vobs, 1e-12);
  const ivpf::RepulsiveTerms ta = ivpf::repulsive_field(p, near, target, Vec3(-0.1, 0, 0));
  DOUBLES_EQUAL(0.0, ta.theta_rob_vobs, 1e-12);
}

namespace {

// One pair at arm point o beside `obstacle`, whose closest point p_j and outward normal n_hat are
// given (hand-placed, not from the distance engine).
ivpf::RepulsiveGeometry pair_at(const geo::Shape& obstacle, const Vec3& o, const Vec3& p_j) {
  ivpf::RepulsiveGeometry g;
  g.o_j = o;
  g.p_j = p_j;
  g.rho_b = (o - p_j).norm();
  g.n_hat = (o - p_j) / g.rho_b;
  g.dn_do = ivpf::obstacle_direction_jacobian(obstacle, g.p_j, g.n_hat, g.rho_b);
  return g;
}

// Given a pair where O_j, P_j and T are not collinear, when theta_rob_tar is read both ways,
// then the arm-point reading is pi/2 + atan(offset / reach) and the obstacle-point reading pi/2
// (P_j -> T is perpendicular to n_hat by construction), and U_rep carries e^(m a theta) of each.
void check_readings(const geo::Shape& obstacle, const Vec3& o, const Vec3& p_j, const Vec3& target,
                    double offset, double reach) {
  ivpf::Parameters p;
  p.m = 1.0;
  p.a = 1.0;
  p.theta_rob_tar_origin = ivpf::TargetAngleOrigin::kArmPoint;
  const ivpf::RepulsiveTerms arm = ivpf::repulsive_field(p, pair_at(obstacle, o, p_j), target, Vec3::Zero());
  p.theta_rob_tar_origin = ivpf::TargetAngleOrigin::kObstaclePoint;
  const ivpf::RepulsiveTerms obs = ivpf::repulsive_field(p, pair_at(obstacle, o, p_j), target, Vec3::Zero());
  const double half_pi = std::numbers::pi / 2.0;
  DOUBLES_EQUAL(half_pi + std::atan(offset / reach), arm.theta_rob_tar, 1e-12);
  DOUBLES_EQUAL(half_pi, obs.theta_rob_tar, 1e-12);
  CHECK(arm.in_range && obs.in_range);
  DOUBLES_EQUAL(std::exp(std::atan(offset / reach)), arm.potential / obs.potential, 1e-9);
  // The angle gradients differ too (the target direction seen from different points).
  CHECK((arm.grad_theta_rob_tar - obs.grad_theta_rob_tar).norm() > 0.1);
}

}  // namespace

TEST(RepulsiveTerms, TheTwoReadingsOfThetaRobTarAroundASphere) {
  // Sphere at the origin, R = 0.1; O = (0, 0.15, 0), P = (0, 0.1, 0), n_hat = +y;
  // T = (0.3, 0.1, 0): O -> T = (0.3, -0.05, 0), P -> T = (0.3, 0, 0).
  check_readings(geo::Sphere{Vec3::Zero(), 0.1}, Vec3(0, 0.15, 0), Vec3(0, 0.1, 0),
                 Vec3(0.3, 0.1, 0), 0.05, 0.3);
}

TEST(RepulsiveTerms, TheTwoReadingsOfThetaRobTarBesideACapsule) {
  // Capsule along z (core from z = -0.2 to 0.2, R = 0.05); O = (0.1, 0, 0.05) beside the core,
  // P = (0.05, 0, 0.05), n_hat = +x; T = (0.05, 0, 0.35): O -> T = (-0.05, 0, 0.3).
  check_readings(geo::Capsule{Vec3(0, 0, -0.2), Vec3(0, 0, 0.2), 0.05}, Vec3(0.1, 0, 0.05),
                 Vec3(0.05, 0, 0.05), Vec3(0.05, 0, 0.35), 0.05, 0.3);
}

TEST(RepulsiveTerms, TheTwoReadingsOfThetaRobTarInFrontOfABoxFace) {
  // Cube of half edge 0.1 at the origin; O = (0.2, 0.05, 0) in front of the +x face,
  // P = (0.1, 0.05, 0); T = (0.1, 0.05, 0.4): O -> T = (-0.1, 0, 0.4), P -> T = (0, 0, 0.4).
  check_readings(geo::Box{Vec3::Zero(), Mat3::Identity(), Vec3(0.1, 0.1, 0.1)}, Vec3(0.2, 0.05, 0),
                 Vec3(0.1, 0.05, 0), Vec3(0.1, 0.05, 0.4), 0.1, 0.4);
}

TEST(RepulsiveTerms, ZeroOutsideRangeOfAction) {
  ivpf::Parameters p;
  ivpf::RepulsiveGeometry g;
  g.o_j = Vec3(1, 0, 0);
  g.p_j = Vec3::Zero();
  g.n_hat = Vec3::UnitX();
  g.rho_b = p.rho_01;  // exactly at rho_0: U = 0 (eq. 12 uses rho_b < rho_0)
  g.dn_do = Mat3::Zero();
  const ivpf::RepulsiveTerms t = ivpf::repulsive_field(p, g, Vec3(2, 2, 2), Vec3::Zero());
  CHECK_FALSE(t.in_range);
  DOUBLES_EQUAL(0.0, t.velocity.norm(), 0.0);
}

TEST(RepulsiveTerms, ExponentIsClampedForTable1) {
  ivpf::Parameters p = ivpf::table1();
  ivpf::RepulsiveGeometry g;
  g.o_j = Vec3(-0.15, 0, 0);
  g.p_j = Vec3(-0.1, 0, 0);
  g.n_hat = -Vec3::UnitX();
  g.rho_b = 0.05;
  g.dn_do = Mat3::Zero();
  const ivpf::RepulsiveTerms t = ivpf::repulsive_field(p, g, Vec3(0.5, 0, 0), Vec3::Zero());
  // m a theta = 5 * 2 * pi = 31.4 > 30.
  CHECK(t.exponent_clamped);
  DOUBLES_EQUAL(p.max_exponent, t.exponent, 0.0);
  CHECK(std::isfinite(t.velocity.norm()));
  // The velocity that results: with the exponent clamped it no longer depends on the angles, so
  // only the distance term of eq. (16) is left, w1 = k (1/rho_b - 1/rho_0) / rho_b^2 e^30 (eq. 18),
  // along n_hat (away from the obstacle), capped at max_repulsive_speed when one is set.
  DOUBLES_EQUAL(p.rho_01, t.rho_0, 0.0);
  const double f = 1.0 / 0.05 - 1.0 / p.rho_01;
  const double w1 = p.k * f / (0.05 * 0.05) * std::exp(p.max_exponent);
  DOUBLES_EQUAL(w1, t.w1, 1e-12 * w1);
  DOUBLES_EQUAL(0.0, t.w2, 0.0);
  DOUBLES_EQUAL(0.0, t.w3, 0.0);
  const double expect = p.max_repulsive_speed > 0.0 ? std::min(w1, p.max_repulsive_speed) : w1;
  DOUBLES_EQUAL(-expect, t.velocity.x(), 1e-12 * expect);
  DOUBLES_EQUAL(0.0, t.velocity.y(), 0.0);
  DOUBLES_EQUAL(0.0, t.velocity.z(), 0.0);
  CHECK(expect > 1e9);  // Table 1's k at e^30: no speed an arm could follow (docs/ivpf.md)
}

TEST(RepulsiveTerms, VpfRepulsionIsEquation4) {
  ivpf::Parameters p;
  p.k = 0.01;
  p.rho_01 = 0.2;
  ivpf::RepulsiveGeometry g;
  g.n_hat = Vec3::UnitY();
  g.rho_b = 0.1;
  const ivpf::RepulsiveTerms t = ivpf::vpf_repulsive_field(p, g);
  DOUBLES_EQUAL(0.01 * (10.0 - 5.0) / 0.01, t.velocity.y(), 1e-12);
  DOUBLES_EQUAL(0.5 * 0.01 * 25.0, t.potential, 1e-12);
}

TEST(RepulsiveTerms, DirectionJacobianOfBoxFeatures) {
  const geo::Box box{Vec3::Zero(), Mat3::Identity(), Vec3(1, 1, 1)};
  // Face: constant normal.
  const Mat3 face = ivpf::obstacle_direction_jacobian(box, Vec3(1, 0.2, 0.3), Vec3::UnitX(), 0.5);
  DOUBLES_EQUAL(0.0, face.norm(), 0.0);
  // Edge along z: n turns in the x-y plane only, with 1/rho.
  const Vec3 n = Vec3(1, 1, 0).normalized();
  const Mat3 edge = ivpf::obstacle_direction_jacobian(box, Vec3(1, 1, 0.3), n, 0.5);
  DOUBLES_EQUAL(0.0, edge(2, 2), 1e-15);
  DOUBLES_EQUAL(1.0 / 0.5, (edge * Vec3(1, -1, 0).normalized()).norm(), 1e-12);
}

TEST_GROUP(Tangential){};

TEST(Tangential, AWallSeparatesOnlyWhenItStandsBetween) {
  const geo::Box wall{Vec3(0.36, 0, 0.4), Mat3::Identity(), Vec3(0.005, 0.18, 0.18)};
  CHECK(ivpf::wall_separates(Vec3(0.2, 0, 0.4), Vec3(0.5, 0, 0.4), wall, 0.0));
  CHECK(ivpf::wall_separates(Vec3(0.5, 0, 0.4), Vec3(0.2, 0.1, 0.3), wall, 0.0));  // either way
  // Passing above the top edge: clear without a margin, blocked with one (the hand's width).
  CHECK_FALSE(ivpf::wall_separates(Vec3(0.2, 0, 0.6), Vec3(0.5, 0, 0.6), wall, 0.0));
  CHECK(ivpf::wall_separates(Vec3(0.2, 0, 0.6), Vec3(0.5, 0, 0.6), wall, 0.05));
  // Same side, or the end effector inside the wall's slab (going over it): not separated.
  CHECK_FALSE(ivpf::wall_separates(Vec3(0.2, 0, 0.4), Vec3(0.3, 0, 0.4), wall, 0.05));
  CHECK_FALSE(ivpf::wall_separates(Vec3(0.36, 0, 0.7), Vec3(0.5, 0, 0.4), wall, 0.05));
  // A target just behind the wall, end effector in front: separated.
  CHECK(ivpf::wall_separates(Vec3(0.25, -0.2, 0.5), Vec3(0.4, -0.15, 0.4), wall, 0.06));
}

TEST(Tangential, TangentPointIsTheBackApexOfTheNearestExpandedEdge) {
  ivpf::Parameters p;
  p.wall_margin = 0.05;
  p.tangent_advance = 0.02;
  // Wall normal along x, spanning y and z; EE in front near the top edge.
  const geo::Box wall{Vec3(0.36, 0, 0.4), Mat3::Identity(), Vec3(0.005, 0.18, 0.18)};
  const Vec3 shoulder = kinematics::j2n6s200().shoulder;
  Vec3 pt;
  CHECK(ivpf::tangent_point(p, shoulder, wall, Vec3(0.25, 0.0, 0.55), Vec3(0.45, 0.0, 0.5), pt));
  DOUBLES_EQUAL(0.4 + 0.18 + 0.05, pt.z(), 1e-12);           // over the top
  DOUBLES_EQUAL(0.36 + 0.055 + 0.02, pt.x(), 1e-12);         // back side, 2 cm further
  DOUBLES_EQUAL(0.0, pt.y(), 1e-12);
  // All four edges are candidates, cheapest first.
  std::array<Vec3, 4> c;
  CHECK_EQUAL(4, ivpf::tangent_candidates(p, shoulder, wall, Vec3(0.25, 0.0, 0.55), Vec3(0.45, 0.0, 0.5), c));
  CHECK((c[0] - pt).norm() < 1e-12);
  for (int i = 1; i < 4; ++i) {
    const Vec3 ee(0.25, 0.0, 0.55);
    const Vec3 t(0.45, 0.0, 0.5);
    CHECK((c[static_cast<std::size_t>(i - 1)] - ee).norm() + (t - c[static_cast<std::size_t>(i - 1)]).norm() <=
          (c[static_cast<std::size_t>(i)] - ee).norm() + (t - c[static_cast<std::size_t>(i)]).norm() + 1e-12);
  }
  // Candidates under the table are dropped.
  p.min_tangent_height = 0.3;
  CHECK_EQUAL(3, ivpf::tangent_candidates(p, shoulder, wall, Vec3(0.25, 0.0, 0.55), Vec3(0.45, 0.0, 0.5), c));
}

TEST(Tangential, VelocityIsMuRhoPlusDeltaTowardsTheTangentPoint) {
  ivpf::Parameters p;
  p.mu = 0.5;
  p.delta = 0.02;
  const Vec3 v = ivpf::tangential_velocity(p, Vec3::Zero(), Vec3(0, 0.3, 0.4));
  DOUBLES_EQUAL(0.5 * 0.5 + 0.02, v.norm(), 1e-15);  // eq. (22)
  DOUBLES_EQUAL(0.6, v.normalized().y(), 1e-15);
}

TEST_GROUP(ParameterTable){};

TEST(ParameterTable, EveryNameSetsItsFieldAndUnknownNamesAreRefused) {
  int count = 0;
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    ivpf::Parameters p;
    CHECK_TEXT(ivpf::set_parameter(p, *n, 0.123456), *n);
    ++count;
  }
  CHECK(count >= 30);
  ivpf::Parameters p;
  CHECK(ivpf::set_parameter(p, "rho_02", 0.4));
  DOUBLES_EQUAL(0.4, p.rho_02, 0.0);
  CHECK(ivpf::set_parameter(p, "max_joint_speed", 0.26));
  DOUBLES_EQUAL(0.26, p.max_joint_speed, 0.0);
  CHECK_FALSE(ivpf::set_parameter(p, "zetta", 1.0));
  CHECK_FALSE(ivpf::set_parameter(p, nullptr, 1.0));
}

TEST(ParameterTable, ChoicesAreSetAndReadByTheirSpellings) {
  ivpf::Parameters p;
  STRCMP_EQUAL("arm_point", ivpf::get_choice_parameter(p, "theta_rob_tar_origin"));
  CHECK(ivpf::set_choice_parameter(p, "theta_rob_tar_origin", "obstacle_point"));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  STRCMP_EQUAL("obstacle_point", ivpf::get_choice_parameter(p, "theta_rob_tar_origin"));
  CHECK(ivpf::validate(p) == nullptr);
  CHECK_FALSE(ivpf::set_choice_parameter(p, "theta_rob_tar_origin", "obstacle"));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);  // unchanged
  CHECK_FALSE(ivpf::set_choice_parameter(p, "theta_rob_tar", "arm_point"));
  CHECK(ivpf::get_choice_parameter(p, "k") == nullptr);
  CHECK(ivpf::choice_parameter_values("k") == nullptr);
  STRCMP_EQUAL("obstacle_point", ivpf::choice_parameter_values("theta_rob_tar_origin")[1]);
  int names = 0;
  for (const char* const* n = ivpf::choice_parameter_names(); *n != nullptr; ++n) {
    CHECK_TEXT(ivpf::get_choice_parameter(p, *n) != nullptr, *n);
    double ignored = 0.0;
    CHECK_FALSE_TEXT(ivpf::get_parameter(p, *n, ignored), *n);  // one table per kind, no overlap
    ++names;
  }
  CHECK_EQUAL(3, names);  // orientation, angular_law, theta_rob_tar_origin
  // The enums' spellings, one each, by their values.
  STRCMP_EQUAL("point_at_target", ivpf::get_choice_parameter(p, "orientation"));
  STRCMP_EQUAL("euler_xyz", ivpf::get_choice_parameter(p, "angular_law"));
  CHECK(ivpf::set_choice_parameter(p, "orientation", "full"));
  CHECK(p.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK(ivpf::set_choice_parameter(p, "angular_law", "rotation_vector"));
  CHECK(p.angular_law == ivpf::AngularLaw::kRotationVector);
  CHECK_FALSE(ivpf::set_choice_parameter(p, "orientation", "point"));
  CHECK_FALSE(ivpf::set_choice_parameter(p, "angular_law", "rotvec"));
}

TEST(ParameterTable, ThePaperSetIsTable1ExceptSRhoG0AAndK) {
  const ivpf::Parameters t = ivpf::table1();
  const ivpf::Parameters p = ivpf::paper();
  CHECK(ivpf::validate(p) == nullptr);
  // Changed, each for its reason in docs/ivpf.md ("The paper set").
  DOUBLES_EQUAL(1.7, p.s, 0.0);
  DOUBLES_EQUAL(0.005, p.rho_g0, 0.0);
  DOUBLES_EQUAL(0.076, p.a, 0.0);
  DOUBLES_EQUAL(5.75e-9, p.k, 0.0);
  DOUBLES_EQUAL(0.17, p.zeta * p.s, 1e-12);            // cruise speed, eq. (10)
  DOUBLES_EQUAL(0.38, p.m * p.a, 1e-12);               // the tuned set's m a
  DOUBLES_EQUAL(ivpf::tuned().m * ivpf::tuned().a, p.m * p.a, 1e-12);
  // Every other field is Table 1's (which is the defaults' outside Table 1).
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    const std::string name = *n;
    if (name == "s" || name == "rho_g0" || name == "a" || name == "k") continue;
    double vp = 0.0;
    double vt = 0.0;
    ivpf::get_parameter(p, *n, vp);
    ivpf::get_parameter(t, *n, vt);
    DOUBLES_EQUAL_TEXT(vt, vp, 0.0, *n);
  }
  ivpf::Parameters named;
  CHECK(ivpf::parameter_set("paper", named));
  DOUBLES_EQUAL(p.a, named.a, 0.0);
  CHECK(ivpf::parameter_set("table1", named));
  DOUBLES_EQUAL(2.0, named.a, 0.0);
  CHECK(ivpf::parameter_set("vpf", named));
  CHECK(named.vpf);
  CHECK(ivpf::parameter_set("tuned", named));
  CHECK_FALSE(named.vpf);
  CHECK_FALSE(ivpf::parameter_set("papers", named));
  CHECK_FALSE(ivpf::parameter_set(nullptr, named));
}

TEST(ParameterTable, Table1IsThePapersTable) {
  const ivpf::Parameters t = ivpf::table1();
  DOUBLES_EQUAL(0.1, t.zeta, 0.0);
  DOUBLES_EQUAL(0.01, t.k, 0.0);
  DOUBLES_EQUAL(5.0, t.m, 0.0);
  DOUBLES_EQUAL(10.0, t.n, 0.0);
  DOUBLES_EQUAL(2.0, t.a, 0.0);
  DOUBLES_EQUAL(5.0, t.b, 0.0);
  DOUBLES_EQUAL(200.0, t.r, 0.0);
  CHECK(ivpf::validate(t) == nullptr);
  CHECK(ivpf::validate(ivpf::tuned()) == nullptr);
  CHECK(ivpf::validate(ivpf::vpf_baseline()) == nullptr);
  CHECK(ivpf::vpf_baseline().vpf);
}

TEST_GROUP(AngleFromSinCos){};

// ivpf::angle_from_sin_cos against std::atan2 over the whole half circle: random directions,
// nearly parallel and antiparallel pairs (the repulsion's theta near 0 and pi), octant borders,
// and the zeros. Within 3 ulp of max(angle, 1) (absolute), within 4 ulp
// relative below 0.25 rad (no reduction there: x + x^3 P(x^2) directly).
TEST(AngleFromSinCos, MatchesAtan2WithinAFewUlpOnTheHalfCircle) {
  std::uint64_t state = 0x5EED;
  auto uniform = [&state](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (static_cast<double>(state >> 11) * 0x1.0p-53);
  };
  double worst_abs = 0.0;
  double worst_rel = 0.0;
  for (int i = 0; i < 200000; ++i) {
    double s = 0.0;
    double c = 0.0;
    switch (i % 4) {
      case 0: {  // an angle drawn uniformly, scaled
        const double th = uniform(0.0, std::numbers::pi);
        const double scale = std::pow(10.0, uniform(-6.0, 3.0));
        s = scale * std::sin(th);
        c = scale * std::cos(th);
        break;
      }
      case 1: {  // nearly parallel or antiparallel
        s = std::pow(10.0, uniform(-12.0, -1.0));
        c = (i % 8 == 1) ? 1.0 : -1.0;
        break;
      }
      case 2: {  // near the octant and reduction borders (pi/4, pi/12, 3 pi/4, ...)
        const double borders[] = {std::numbers::pi / 4, std::numbers::pi / 12, 3 * std::numbers::pi / 4,
                                  std::numbers::pi / 2, 5 * std::numbers::pi / 12, 11 * std::numbers::pi / 12};
        const double th = borders[(i / 4) % 6] + uniform(-1e-9, 1e-9);
        s = std::sin(th);
        c = std::cos(th);
        break;
      }
      default:
        s = std::abs(uniform(-1.0, 1.0));
        c = uniform(-1.0, 1.0);
    }
    const double ref = std::atan2(s, c);
    const double got = ivpf::angle_from_sin_cos(s, c);
    const double err = std::abs(got - ref);
    worst_abs = std::max(worst_abs, err / std::ldexp(1.0, -52));  // in ulp of 1
    if (ref < 0.25) worst_rel = std::max(worst_rel, err / (ref * std::ldexp(1.0, -52)));
    if (!(err <= 3.0 * std::ldexp(1.0, -52) * std::max(ref, 1.0))) {
      FAIL(("s " + std::to_string(s) + " c " + std::to_string(c) + ": " + std::to_string(got) + " against " +
            std::to_string(ref)).c_str());
    }
  }
  std::printf("\n  angle_from_sin_cos: worst %.2f ulp of 1 (absolute), %.2f ulp relative below 0.25 rad\n", worst_abs,
              worst_rel);
  CHECK(worst_rel <= 4.0);
  // The zeros and the axes, exactly as atan2.
  DOUBLES_EQUAL(0.0, ivpf::angle_from_sin_cos(0.0, 1.0), 0.0);
  DOUBLES_EQUAL(std::numbers::pi, ivpf::angle_from_sin_cos(0.0, -1.0), 0.0);
  DOUBLES_EQUAL(std::numbers::pi / 2, ivpf::angle_from_sin_cos(1.0, 0.0), 0.0);
  DOUBLES_EQUAL(std::numbers::pi / 2, ivpf::angle_from_sin_cos(1.0, -0.0), 0.0);
  DOUBLES_EQUAL(0.0, ivpf::angle_from_sin_cos(0.0, 0.0), 0.0);
  DOUBLES_EQUAL(std::numbers::pi, ivpf::angle_from_sin_cos(0.0, -0.0), 0.0);
}
