// The last stage of the step: the sum of the attraction's and the repulsion's joint velocities,
// held to the joint speed and position limits of the robot (kinematics::Model::limits).
#include <algorithm>
#include <cmath>

#include "ivpf/controller.hpp"
#include "stages.hpp"

namespace ivpf::stages {
namespace {

// Scales the whole vector to the speed limits, keeping its direction, then cuts joint speeds
// that would carry a joint past its position limit (minus the margin).
void apply_limits(const Model& model, const kinematics::JointVector& q, kinematics::JointVector& qdot,
                  StepOutput& out) noexcept {
  const Parameters& p = model.params;
  // Speed limits first, on the whole vector (direction kept)...
  double scale = 1.0;
  for (int i = 0; i < kinematics::kDof; ++i) {
    double vmax = p.speed_scale * model.robot.limits[static_cast<std::size_t>(i)].max_speed;
    if (p.max_joint_speed > 0.0) {
      vmax = std::min(vmax, p.max_joint_speed);
    }
    const double mag = std::abs(qdot[i]);
    if (mag > vmax) {
      scale = std::min(scale, vmax / mag);
    }
  }
  if (scale < 1.0) {
    qdot *= scale;
    out.limits_mask |= kLimitSpeed;
  }
  out.speed_scale = scale;
  // ...then position limits, joint by joint: the speed towards a limit is at most limit_gain
  // times what is left to it, so a joint slows down exponentially and never passes it.
  out.position_limited_joints = 0;
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = model.robot.limits[static_cast<std::size_t>(i)];
    if (lim.continuous) {
      continue;
    }
    const double lo = lim.lower + p.joint_margin;
    const double hi = lim.upper - p.joint_margin;
    const double up = p.limit_gain * std::max(0.0, hi - q[i]);
    const double down = -p.limit_gain * std::max(0.0, q[i] - lo);
    const double clipped = std::clamp(qdot[i], down, up);
    if (clipped != qdot[i]) {
      qdot[i] = clipped;
      out.position_limited_joints =
          static_cast<std::uint8_t>(out.position_limited_joints | (1U << i));
      out.limits_mask |= kLimitPosition;
    }
  }
}

}  // namespace

void limit_command(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  kinematics::JointVector qdot = out.qdot_att + out.qdot_rep;
  if (!qdot.allFinite()) {
    out.status = StepStatus::kInvalidInput;
    out.qdot.setZero();
    data.reset();
    return;
  }
  apply_limits(model, in.q, qdot, out);
  out.qdot = qdot;
}

}  // namespace ivpf::stages
