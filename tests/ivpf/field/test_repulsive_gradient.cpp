// Given eq. (12) as a function of the arm point O (the obstacle's closest point P(O) moving with
// it), when the analytic repulsive velocity is compared with central finite differences of U_rep,
// then they agree, for static and moving obstacles of every shape the field distinguishes.
#include <algorithm>
#include <cmath>
#include <random>

#include "ivpf/fields.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using ivpf::Mat3;
using ivpf::Vec3;
namespace geo = ivpf::geometry;

namespace {

// Independent closest points (not the distance engine): point vs sphere, capsule, box.
void closest(const geo::Shape& s, const Vec3& o, Vec3& p, double& rho) {
  if (const auto* sp = std::get_if<geo::Sphere>(&s)) {
    const Vec3 d = o - sp->center;
    p = sp->center + sp->radius * d.normalized();
    rho = d.norm() - sp->radius;
  } else if (const auto* cap = std::get_if<geo::Capsule>(&s)) {
    const Vec3 ab = cap->b - cap->a;
    const double t = std::clamp((o - cap->a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Vec3 c = cap->a + t * ab;
    p = c + cap->radius * (o - c).normalized();
    rho = (o - c).norm() - cap->radius;
  } else {
    const auto& box = std::get<geo::Box>(s);
    const Vec3 l = box.rotation.transpose() * (o - box.center);
    const Vec3 cl = l.cwiseMax(-box.half_extents).cwiseMin(box.half_extents);
    p = box.center + box.rotation * cl;
    rho = (o - p).norm();
  }
}

ivpf::RepulsiveGeometry geometry_at(const geo::Shape& s, const Vec3& o) {
  ivpf::RepulsiveGeometry g;
  g.o_j = o;
  closest(s, o, g.p_j, g.rho_b);
  g.n_hat = (o - g.p_j).normalized();
  g.dn_do = ivpf::obstacle_direction_jacobian(s, g.p_j, g.n_hat, g.rho_b);
  return g;
}

double potential(const ivpf::Parameters& p, const geo::Shape& s, const Vec3& o, const Vec3& t,
                 const Vec3& v) {
  return ivpf::repulsive_field(p, geometry_at(s, o), t, v).potential;
}

ivpf::Parameters params() {
  ivpf::Parameters p;
  p.k = 1e-4;
  p.m = 1.0;
  p.a = 0.8;
  p.b = 2.0;
  p.r = 20.0;
  p.n = 2.0;
  p.max_exponent = 60.0;
  p.max_repulsive_speed = 0.0;
  return p;
}

// Runs `trials` random arm points around `shape` within its range of action and compares the
// velocity with -grad U and theta_rob_tar's gradient with central differences of the angle.
void check_gradient(const geo::Shape& shape, const Vec3& v_obs, unsigned seed, int trials,
                    ivpf::TargetAngleOrigin origin = ivpf::TargetAngleOrigin::kArmPoint) {
  ivpf::Parameters p = params();
  p.theta_rob_tar_origin = origin;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  double worst = 0.0;
  for (int i = 0; i < trials * 10 && checked < trials; ++i) {
    const Vec3 o = Vec3(0.4, 0.0, 0.4) + 0.35 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 target = Vec3(0.4, 0.0, 0.4) + 0.5 * Vec3(u(rng), u(rng), u(rng));
    const ivpf::RepulsiveGeometry g = geometry_at(shape, o);
    const double rho0 = ivpf::range_of_action(p, v_obs.norm());
    if (!(g.rho_b > 0.01 && g.rho_b < rho0 - 0.01)) {
      continue;
    }
    const ivpf::RepulsiveTerms t = ivpf::repulsive_field(p, g, target, v_obs);
    if (t.exponent_clamped || std::sin(t.theta_rob_tar) < 0.05 ||
        (v_obs.norm() > 0 && std::sin(t.theta_rob_vobs) < 0.05)) {
      continue;
    }
    // Skip points too close to a box's feature boundaries (the field is only C0 there).
    const double h = 1e-6;
    Vec3 fd;
    for (int k = 0; k < 3; ++k) {
      Vec3 e = Vec3::Zero();
      e[k] = h;
      fd[k] = -(potential(p, shape, o + e, target, v_obs) - potential(p, shape, o - e, target, v_obs)) /
              (2.0 * h);
    }
    Vec3 fd_theta;
    for (int k = 0; k < 3; ++k) {
      Vec3 e = Vec3::Zero();
      e[k] = h;
      fd_theta[k] = (ivpf::repulsive_field(p, geometry_at(shape, o + e), target, v_obs).theta_rob_tar -
                     ivpf::repulsive_field(p, geometry_at(shape, o - e), target, v_obs).theta_rob_tar) /
                    (2.0 * h);
    }
    const double err = std::max(
        (fd - t.velocity).norm() / std::max(1e-12, t.velocity.norm()),
        (fd_theta - t.grad_theta_rob_tar).norm() / std::max(1e-12, t.grad_theta_rob_tar.norm()));
    if (err > 1e-4) {
      // A box feature boundary within h: not a failure of the derivation.
      const auto* box = std::get_if<geo::Box>(&shape);
      if (box != nullptr) {
        const Vec3 l = box->rotation.transpose() * (o - box->center);
        const Vec3 gap = (l.cwiseAbs() - box->half_extents).cwiseAbs();
        if (gap.minCoeff() < 1e-4) {
          continue;
        }
      }
    }
    worst = std::max(worst, err);
    ++checked;
  }
  CHECK(checked >= trials / 2);
  if (worst > 1e-5) {
    FAIL(("relative gradient error " + std::to_string(worst)).c_str());
  }
}

}  // namespace

TEST_GROUP(RepulsiveGradient){};

TEST(RepulsiveGradient, StaticSphereMatchesFiniteDifferences) {
  check_gradient(geo::Sphere{Vec3(0.45, 0.1, 0.4), 0.08}, Vec3::Zero(), 1, 300);
}

TEST(RepulsiveGradient, MovingSphereMatchesFiniteDifferences) {
  check_gradient(geo::Sphere{Vec3(0.45, 0.1, 0.4), 0.08}, Vec3(-0.05, 0.2, 0.05), 2, 300);
}

TEST(RepulsiveGradient, SlowSphereMatchesFiniteDifferences) {
  check_gradient(geo::Sphere{Vec3(0.4, 0.1, 0.4), 0.08}, Vec3(0.003, -0.002, 0.0), 3, 300);
}

TEST(RepulsiveGradient, StaticCapsuleMatchesFiniteDifferences) {
  check_gradient(geo::Capsule{Vec3(0.3, -0.1, 0.3), Vec3(0.5, 0.15, 0.5), 0.05}, Vec3::Zero(), 4,
                 300);
}

TEST(RepulsiveGradient, MovingCapsuleMatchesFiniteDifferences) {
  check_gradient(geo::Capsule{Vec3(0.3, -0.1, 0.3), Vec3(0.5, 0.15, 0.5), 0.05},
                 Vec3(-0.1, 0.1, 0.0), 5, 300);
}

TEST(RepulsiveGradient, StaticBoxMatchesFiniteDifferences) {
  const Mat3 r = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  check_gradient(geo::Box{Vec3(0.36, 0.0, 0.4), r, Vec3(0.005, 0.18, 0.18)}, Vec3::Zero(), 6, 300);
}

TEST(RepulsiveGradient, MovingBoxMatchesFiniteDifferences) {
  const Mat3 r = Eigen::AngleAxisd(-0.7, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  check_gradient(geo::Box{Vec3(0.36, 0.0, 0.4), r, Vec3(0.05, 0.1, 0.08)}, Vec3(0.1, 0.0, -0.05), 7,
                 300);
}

// theta_rob_tar read from the obstacle's point P_j (docs/ivpf.md, "The angles"): the target
// direction P_j -> T turns as P_j slides over the obstacle, dP/dO = I - n n^T - rho_b dn/dO.
constexpr auto kFromObstacle = ivpf::TargetAngleOrigin::kObstaclePoint;

TEST(RepulsiveGradient, ObstaclePointReadingStaticSphereMatchesFiniteDifferences) {
  check_gradient(geo::Sphere{Vec3(0.45, 0.1, 0.4), 0.08}, Vec3::Zero(), 11, 300, kFromObstacle);
}

TEST(RepulsiveGradient, ObstaclePointReadingMovingSphereMatchesFiniteDifferences) {
  check_gradient(geo::Sphere{Vec3(0.45, 0.1, 0.4), 0.08}, Vec3(-0.05, 0.2, 0.05), 12, 300,
                 kFromObstacle);
}

TEST(RepulsiveGradient, ObstaclePointReadingStaticCapsuleMatchesFiniteDifferences) {
  check_gradient(geo::Capsule{Vec3(0.3, -0.1, 0.3), Vec3(0.5, 0.15, 0.5), 0.05}, Vec3::Zero(), 14,
                 300, kFromObstacle);
}

TEST(RepulsiveGradient, ObstaclePointReadingMovingCapsuleMatchesFiniteDifferences) {
  check_gradient(geo::Capsule{Vec3(0.3, -0.1, 0.3), Vec3(0.5, 0.15, 0.5), 0.05},
                 Vec3(-0.1, 0.1, 0.0), 15, 300, kFromObstacle);
}

TEST(RepulsiveGradient, ObstaclePointReadingStaticBoxMatchesFiniteDifferences) {
  const Mat3 r = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  check_gradient(geo::Box{Vec3(0.36, 0.0, 0.4), r, Vec3(0.005, 0.18, 0.18)}, Vec3::Zero(), 16, 300,
                 kFromObstacle);
}

TEST(RepulsiveGradient, ObstaclePointReadingMovingBoxMatchesFiniteDifferences) {
  const Mat3 r = Eigen::AngleAxisd(-0.7, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  check_gradient(geo::Box{Vec3(0.36, 0.0, 0.4), r, Vec3(0.05, 0.1, 0.08)}, Vec3(0.1, 0.0, -0.05), 17,
                 300, kFromObstacle);
}

TEST(RepulsiveGradient, VelocityPointsAwayFromObstacleWhenAnglesAreNeutral) {
  // Given only the distance term (a = b = 0), v_rep is w1 along n_hat: eqs. (4) and (18).
  ivpf::Parameters p = params();
  p.a = 0.0;
  p.b = 0.0;
  const geo::Sphere s{Vec3(0.0, 0.0, 0.0), 0.1};
  const ivpf::RepulsiveGeometry g = geometry_at(s, Vec3(0.15, 0.0, 0.0));
  const ivpf::RepulsiveTerms t = ivpf::repulsive_field(p, g, Vec3(1, 1, 1), Vec3::Zero());
  const double f = 1.0 / 0.05 - 1.0 / p.rho_01;
  DOUBLES_EQUAL(p.k * f / (0.05 * 0.05), t.velocity.x(), 1e-12);
  DOUBLES_EQUAL(0.0, t.velocity.y(), 1e-15);
  DOUBLES_EQUAL(0.0, t.velocity.z(), 1e-15);
}
