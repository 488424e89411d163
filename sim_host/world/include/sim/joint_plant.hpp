#pragma once
// sim::JointPlant / sim::ArmPlant: the joints' motion as the drives produce it: the commanded
// velocity followed with acceleration and speed limits, position stopped at the joint's limits.
// Shared by the CAN drive emulator and the in-process simulator so both give the same arm motion.
#include <array>
#include <cstdint>

#include "kinematics/model.hpp"

namespace sim {

struct JointPlantLimits {
  bool continuous = true;
  double lower = 0.0;        // rad
  double upper = 0.0;        // rad
  double max_speed = 0.6;    // rad/s
  double max_accel = 2.0;    // rad/s^2
};

struct PlantStep {
  bool speed_limited = false;     // the command exceeded max_speed and was clamped
  bool position_limited = false;  // the joint reached a position limit and was stopped there
};

class JointPlant {
 public:
  JointPlant() noexcept = default;
  explicit JointPlant(const JointPlantLimits& l, double q0 = 0.0) noexcept : lim_{l}, q_{q0} {}

  // Advances by dt seconds toward target velocity `v_target` (rad/s). Non-finite targets are 0.
  PlantStep step(double v_target, double dt) noexcept;
  void reset(double q, double v = 0.0) noexcept {
    q_ = q;
    v_ = v;
  }
  [[nodiscard]] double position() const noexcept { return q_; }
  [[nodiscard]] double velocity() const noexcept { return v_; }
  [[nodiscard]] const JointPlantLimits& limits() const noexcept { return lim_; }

 private:
  JointPlantLimits lim_{};
  double q_ = 0.0;
  double v_ = 0.0;
};

// The J2N6S200's six joints with the kinematics model's limits.
std::array<JointPlantLimits, kinematics::kDof> j2n6s200_plant_limits(double max_accel = 2.0) noexcept;

// A start pose inside every limit (the Kinova "home"-like pose, radians).
std::array<double, kinematics::kDof> default_start_pose() noexcept;

}  // namespace sim
