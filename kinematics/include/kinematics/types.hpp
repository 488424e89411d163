#pragma once
// Fixed-size Eigen types shared by the kinematics, the algorithm and the firmware.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kinematics {

inline constexpr int kDof = 6;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Iso3 = Eigen::Isometry3d;
using JointVector = Eigen::Matrix<double, kDof, 1>;
using Twist = Eigen::Matrix<double, 6, 1>;  // [v; w]: linear first, then angular (KDL/Pinocchio order)
// Geometric Jacobian: rows 0-2 map qdot to linear velocity, rows 3-5 to angular velocity.
// (The paper writes V = [w v]^T, eqs. (5)-(6); this project keeps linear first throughout.)
using Jacobian = Eigen::Matrix<double, 6, kDof>;

}  // namespace kinematics
