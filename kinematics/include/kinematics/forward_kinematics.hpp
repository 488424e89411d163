#pragma once
// Forward kinematics and geometric Jacobians on fixed-size types; no heap, no exceptions.
#include <array>
#include <limits>

#include "kinematics/model.hpp"

namespace kinematics {

// Frame indices into Data::frames: 0 = base (DH frame 0), 1..6 = DH frames, kToolFrame = tool.
inline constexpr int kToolFrame = 7;
inline constexpr int kNumFrames = 8;

namespace detail {
constexpr std::array<double, kDof> nan_row() noexcept {
  std::array<double, kDof> r{};
  r.fill(std::numeric_limits<double>::quiet_NaN());
  return r;
}
}  // namespace detail

// Scratch computed once per cycle by forward_kinematics() (Pinocchio's Model/Data split).
struct Data {
  std::array<Iso3, kNumFrames> frames;  // pose of every frame in the base frame
  // Joint j (1..6) turns about z of DH frame j-1, through o_{j-1}; axis_world[j-1] is that z
  // multiplied by the sign of the Kinova angle mapping, so qdot_j * axis is the true spin.
  std::array<Vec3, kDof> axis_world;
  std::array<Vec3, kDof> axis_origin;
  JointVector q;
  // cos and sin of each row's alpha (constants of the model), computed when alpha changes: the
  // first call, or another model. NaN never equals an alpha, so the first call fills them.
  std::array<double, kDof> alpha = detail::nan_row();
  std::array<double, kDof> cos_alpha = detail::nan_row();
  std::array<double, kDof> sin_alpha = detail::nan_row();
};

// All frames in one pass.
void forward_kinematics(const Model& model, const JointVector& q, Data& data) noexcept;

// 6x6 geometric Jacobian of a point p (base coordinates) rigidly attached to link `link` (1..6):
// columns link+1..6 are zero. Rows: linear velocity of p, then angular velocity of the link.
void point_jacobian(const Data& data, int link, const Vec3& p, Jacobian& jac) noexcept;

// Jacobian of the tool frame origin (link 6).
void tool_jacobian(const Data& data, Jacobian& jac) noexcept;

// Pose of the tool frame (shorthand for data.frames[kToolFrame]).
inline const Iso3& tool_pose(const Data& data) noexcept { return data.frames[kToolFrame]; }

}  // namespace kinematics
