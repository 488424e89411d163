#pragma once
// Orientation helpers: rotation matrix <-> quaternion <-> Euler XYZ in Kinova's convention
// R = Rx(a) * Ry(b) * Rz(c), and the axis-angle rotation between two directions.
#include "kinematics/types.hpp"

namespace kinematics {

// Euler XYZ angles (a, b, c) with R = Rx(a) Ry(b) Rz(c). b in [-pi/2, pi/2]; in gimbal lock
// (|b| = pi/2) the split between a and c is not unique and c is set to 0.
Vec3 euler_xyz_from_matrix(const Mat3& r) noexcept;
Mat3 matrix_from_euler_xyz(const Vec3& abc) noexcept;
Quat quaternion_from_euler_xyz(const Vec3& abc) noexcept;
Vec3 euler_xyz_from_quaternion(const Quat& q) noexcept;

// Axis k and angle theta in [0, pi] of the shortest rotation taking direction `from` to `to`
// (neither needs to be unit length). For antiparallel directions any axis orthogonal to `from`
// is correct; a deterministic one is chosen. Zero-length input gives theta = 0.
struct AxisAngle {
  Vec3 axis;
  double angle;
};
AxisAngle rotation_between(const Vec3& from, const Vec3& to) noexcept;

// Rotation vector (axis * angle, angle in [0, pi]) of R; the log map of SO(3).
Vec3 rotation_vector(const Mat3& r) noexcept;

}  // namespace kinematics
