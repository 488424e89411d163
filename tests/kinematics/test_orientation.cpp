// Orientation helpers: Euler XYZ (Kinova, R = Rx(a) Ry(b) Rz(c)) <-> matrix <-> quaternion,
// rotation_between and rotation_vector.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "kinematics/orientation.hpp"
#include "random_config.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;
using namespace kinematics::test;

namespace {

constexpr double kPi = std::numbers::pi;

// Elementary rotations written out by hand, independent of Eigen's AngleAxis.
Mat3 rx(double t) {
  Mat3 m;
  m << 1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t);
  return m;
}
Mat3 ry(double t) {
  Mat3 m;
  m << std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t);
  return m;
}
Mat3 rz(double t) {
  Mat3 m;
  m << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return m;
}

double max_abs(const Mat3& m) { return m.cwiseAbs().maxCoeff(); }

double angle_diff(double x, double y) { return std::abs(wrap_angle(x - y)); }

bool angles_in_range(const Vec3& abc) {
  return std::abs(abc.x()) <= kPi && std::abs(abc.y()) <= kPi / 2.0 && std::abs(abc.z()) <= kPi;
}

}  // namespace

TEST_GROUP(EulerXyz) {
  Model model = j2n6s200();
};

// Given random angles, matrix_from_euler_xyz is Rx(a) Ry(b) Rz(c), multiplied in that order.
TEST(EulerXyz, MatrixIsRxRyRz) {
  RandomConfigs gen(model, 31);
  for (int s = 0; s < 1000; ++s) {
    const Vec3 abc(gen.uniform(-kPi, kPi), gen.uniform(-kPi, kPi), gen.uniform(-kPi, kPi));
    CHECK_TRUE(max_abs(matrix_from_euler_xyz(abc) - rx(abc.x()) * ry(abc.y()) * rz(abc.z())) < 1e-14);
  }
}

// Given angles away from gimbal lock, matrix -> angles returns the same angles.
TEST(EulerXyz, RoundTripAwayFromLock) {
  RandomConfigs gen(model, 32);
  double max_err = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Vec3 abc(gen.uniform(-kPi, kPi), gen.uniform(-kPi / 2 + 1e-3, kPi / 2 - 1e-3),
                   gen.uniform(-kPi, kPi));
    const Vec3 back = euler_xyz_from_matrix(matrix_from_euler_xyz(abc));
    max_err = std::max({max_err, angle_diff(back.x(), abc.x()), std::abs(back.y() - abc.y()),
                        angle_diff(back.z(), abc.z())});
  }
  std::printf("\n  Euler XYZ round trip (|b| < pi/2 - 1e-3): max angle error %.3e\n", max_err);
  CHECK_TRUE(max_err < 1e-9);
}

// Given any rotation (random quaternions), the extracted angles are in range and rebuild it.
TEST(EulerXyz, EveryRotationRebuilds) {
  RandomConfigs gen(model, 33);
  double max_err = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Quat q(gen.uniform(-1, 1), gen.uniform(-1, 1), gen.uniform(-1, 1), gen.uniform(-1, 1));
    const Mat3 r = q.normalized().toRotationMatrix();
    const Vec3 abc = euler_xyz_from_matrix(r);
    CHECK_TRUE(angles_in_range(abc));
    max_err = std::max(max_err, max_abs(matrix_from_euler_xyz(abc) - r));
  }
  CHECK_TRUE(max_err < 1e-12);
}

// Given b = +-pi/2 +- 10^-k (k = 1..15) and exactly +-pi/2, with random a and c, the extracted
// angles rebuild R: near the lock a and c are individually ill-conditioned, but R must not be.
TEST(EulerXyz, GimbalLockNeighbourhoods) {
  RandomConfigs gen(model, 34);
  double max_err = 0.0;
  for (int side = -1; side <= 1; side += 2) {
    for (int k = 1; k <= 16; ++k) {
      for (int dir = -1; dir <= 1; dir += 2) {
        const double eps = k == 16 ? 0.0 : std::pow(10.0, -k);
        for (int s = 0; s < 50; ++s) {
          const Vec3 abc(gen.uniform(-kPi, kPi), side * kPi / 2.0 + dir * eps, gen.uniform(-kPi, kPi));
          const Mat3 r = matrix_from_euler_xyz(abc);
          const Vec3 back = euler_xyz_from_matrix(r);
          CHECK_TRUE(angles_in_range(back));
          max_err = std::max(max_err, max_abs(matrix_from_euler_xyz(back) - r));
          const Quat q = quaternion_from_euler_xyz(abc);
          const Vec3 from_q = euler_xyz_from_quaternion(q);
          max_err = std::max(max_err, max_abs(matrix_from_euler_xyz(from_q) - r));
        }
      }
    }
  }
  std::printf("\n  Euler XYZ near gimbal lock: max rebuild error %.3e\n", max_err);
  CHECK_TRUE(max_err < 1e-9);
}

// Given exact gimbal lock, c is 0 and a carries the whole remaining rotation:
// Ry(+pi/2) Rz(c) = Rx(c) Ry(+pi/2) and Ry(-pi/2) Rz(c) = Rx(-c) Ry(-pi/2).
TEST(EulerXyz, ExactLockPutsEverythingInA) {
  const double a = 0.4;
  const double c = -1.1;
  const Vec3 up = euler_xyz_from_matrix(rx(a) * ry(kPi / 2.0) * rz(c));
  DOUBLES_EQUAL(kPi / 2.0, up.y(), 1e-15);
  DOUBLES_EQUAL(0.0, up.z(), 0.0);
  DOUBLES_EQUAL(0.0, angle_diff(up.x(), a + c), 1e-12);
  const Vec3 down = euler_xyz_from_matrix(rx(a) * ry(-kPi / 2.0) * rz(c));
  DOUBLES_EQUAL(-kPi / 2.0, down.y(), 1e-15);
  DOUBLES_EQUAL(0.0, down.z(), 0.0);
  DOUBLES_EQUAL(0.0, angle_diff(down.x(), a - c), 1e-12);
}

TEST_GROUP(Quaternion) {
  Model model = j2n6s200();
};

// Given random angles, the quaternion is the same rotation as the matrix, and quaternion ->
// angles -> quaternion returns +-q; the sign and the scale of q do not change the angles.
TEST(Quaternion, RoundTrips) {
  RandomConfigs gen(model, 41);
  double max_err = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Vec3 abc(gen.uniform(-kPi, kPi), gen.uniform(-kPi / 2, kPi / 2), gen.uniform(-kPi, kPi));
    const Quat q = quaternion_from_euler_xyz(abc);
    DOUBLES_EQUAL(1.0, q.norm(), 1e-14);
    max_err = std::max(max_err, max_abs(q.toRotationMatrix() - matrix_from_euler_xyz(abc)));
    const Quat back = quaternion_from_euler_xyz(euler_xyz_from_quaternion(q));
    max_err = std::max(max_err, 1.0 - std::abs(back.dot(q)));
    const Quat neg(-q.w(), -q.x(), -q.y(), -q.z());
    const Quat scaled(2.5 * q.w(), 2.5 * q.x(), 2.5 * q.y(), 2.5 * q.z());
    const Vec3 e = euler_xyz_from_quaternion(q);
    max_err = std::max(max_err, (euler_xyz_from_quaternion(neg) - e).cwiseAbs().maxCoeff());
    max_err = std::max(max_err, (euler_xyz_from_quaternion(scaled) - e).cwiseAbs().maxCoeff());
  }
  CHECK_TRUE(max_err < 1e-9);
}

TEST_GROUP(RotationBetween) {
  Model model = j2n6s200();
};

// Given random directions of any length, the axis is unit, orthogonal to both, the angle is the
// angle between them, and rotating `from` by it gives `to`.
TEST(RotationBetween, RandomDirections) {
  RandomConfigs gen(model, 51);
  double max_err = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Vec3 from = gen.unit_vector() * gen.uniform(0.01, 10.0);
    const Vec3 to = gen.unit_vector() * gen.uniform(0.01, 10.0);
    const AxisAngle r = rotation_between(from, to);
    DOUBLES_EQUAL(1.0, r.axis.norm(), 1e-12);
    max_err = std::max({max_err, std::abs(r.axis.dot(from.normalized())),
                        std::abs(r.axis.dot(to.normalized()))});
    max_err = std::max(max_err, std::abs(r.angle - std::acos(std::clamp(
                                                       from.normalized().dot(to.normalized()), -1.0, 1.0))));
    const Vec3 moved = Eigen::AngleAxisd(r.angle, r.axis) * from.normalized();
    max_err = std::max(max_err, (moved - to.normalized()).norm());
  }
  CHECK_TRUE(max_err < 1e-7);  // acos near 0 and pi loses digits; the rest is ~1e-15
}

// Given parallel directions (any lengths), the angle is 0.
TEST(RotationBetween, Parallel) {
  RandomConfigs gen(model, 52);
  for (int s = 0; s < 1000; ++s) {
    const Vec3 v = gen.unit_vector();
    const AxisAngle r = rotation_between(0.3 * v, 7.0 * v);
    DOUBLES_EQUAL(0.0, r.angle, 1e-12);
    DOUBLES_EQUAL(1.0, r.axis.norm(), 1e-12);
  }
}

// Given antiparallel directions, the angle is pi about a unit axis orthogonal to `from`, and the
// rotation maps from onto to; just off antiparallel the answer stays continuous enough to map.
TEST(RotationBetween, Antiparallel) {
  RandomConfigs gen(model, 53);
  const Vec3 axes[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (const Vec3& e : axes) {
    const AxisAngle r = rotation_between(e, -2.0 * e);
    DOUBLES_EQUAL(kPi, r.angle, 1e-15);
    DOUBLES_EQUAL(0.0, r.axis.dot(e), 1e-15);
  }
  for (int s = 0; s < 1000; ++s) {
    const Vec3 v = gen.unit_vector();
    const AxisAngle r = rotation_between(v, -3.0 * v);
    DOUBLES_EQUAL(kPi, r.angle, 1e-12);
    DOUBLES_EQUAL(1.0, r.axis.norm(), 1e-12);
    DOUBLES_EQUAL(0.0, r.axis.dot(v), 1e-12);
    CHECK_TRUE((Eigen::AngleAxisd(r.angle, r.axis) * v + v).norm() < 1e-12);
    // 1e-9 rad short of antiparallel.
    const Vec3 w = -(Eigen::AngleAxisd(1e-9, v.unitOrthogonal()) * v);
    const AxisAngle near = rotation_between(v, w);
    CHECK_TRUE((Eigen::AngleAxisd(near.angle, near.axis) * v - w).norm() < 1e-12);
  }
}

// Given a zero-length or non-finite direction, the rotation is the identity (angle 0).
TEST(RotationBetween, DegenerateInput) {
  DOUBLES_EQUAL(0.0, rotation_between(Vec3::Zero(), Vec3::UnitX()).angle, 0.0);
  DOUBLES_EQUAL(0.0, rotation_between(Vec3::UnitX(), Vec3::Zero()).angle, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DOUBLES_EQUAL(0.0, rotation_between(Vec3(nan, 0, 0), Vec3::UnitX()).angle, 0.0);
}

TEST_GROUP(RotationVector) {
  Model model = j2n6s200();
};

// Given axis * angle with the angle in (0, pi), rotation_vector returns it to relative precision
// (tiny angles included); close to pi, the matrix is rebuilt from its rotation vector.
TEST(RotationVector, LogOfExp) {
  RandomConfigs gen(model, 61);
  double max_err = 0.0;
  for (int s = 0; s < 10000; ++s) {
    const Vec3 axis = gen.unit_vector();
    const double angle = s < 100 ? std::pow(10.0, -gen.uniform(1.0, 12.0))
                                 : (s < 200 ? kPi - std::pow(10.0, -gen.uniform(1.0, 7.0))
                                            : gen.uniform(0.0, kPi));
    const Mat3 r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Vec3 v = rotation_vector(r);
    CHECK_TRUE(v.norm() <= kPi + 1e-15);
    // Near pi the axis direction is conditioned like 1 / (pi - angle); compare the matrix there.
    if (s >= 100 && s < 200) {
      const Mat3 back = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
      max_err = std::max(max_err, max_abs(back - r));
    } else {
      max_err = std::max(max_err, (v - angle * axis).norm() / angle);  // relative: tiny angles too
    }
  }
  std::printf("\n  rotation_vector: max error %.3e\n", max_err);
  CHECK_TRUE(max_err < 1e-9);
  CHECK_TRUE(rotation_vector(Mat3::Identity()).isZero(0.0));
  // Exactly pi: either sign of the axis is right; the norm is pi.
  const Vec3 half_turn = rotation_vector(rz(kPi));
  DOUBLES_EQUAL(kPi, half_turn.norm(), 1e-12);
  DOUBLES_EQUAL(1.0, std::abs(half_turn.normalized().z()), 1e-12);
}

TEST_GROUP(WrapAngle){};

// Given special values, wrap_angle maps to (-pi, pi] with -pi going to +pi.
TEST(WrapAngle, SpecialValues) {
  DOUBLES_EQUAL(0.0, wrap_angle(0.0), 0.0);
  DOUBLES_EQUAL(kPi, wrap_angle(kPi), 0.0);
  DOUBLES_EQUAL(kPi, wrap_angle(-kPi), 0.0);
  DOUBLES_EQUAL(kPi, wrap_angle(3.0 * kPi), 1e-15);
  DOUBLES_EQUAL(0.0, wrap_angle(2.0 * kPi), 1e-15);
  DOUBLES_EQUAL(0.1, wrap_angle(2.0 * kPi + 0.1), 1e-14);
  DOUBLES_EQUAL(-0.1, wrap_angle(-2.0 * kPi - 0.1), 1e-14);
  DOUBLES_EQUAL(-kPi + 1e-9, wrap_angle(kPi + 1e-9), 1e-14);
}

// Given random angles over many turns, the wrapped angle is in (-pi, pi] and differs from the
// input by a whole number of turns.
TEST(WrapAngle, RandomAngles) {
  const Model model = j2n6s200();
  RandomConfigs gen(model, 71);
  for (int s = 0; s < 10000; ++s) {
    const double x = gen.uniform(-100.0, 100.0);
    const double w = wrap_angle(x);
    CHECK_TRUE(w > -kPi && w <= kPi);
    const double turns = (x - w) / (2.0 * kPi);
    DOUBLES_EQUAL(std::round(turns), turns, 1e-12);
  }
}
