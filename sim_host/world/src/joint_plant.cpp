#include "sim/joint_plant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sim {

PlantStep JointPlant::step(double v_target, double dt) noexcept {
  PlantStep r;
  if (!std::isfinite(v_target)) {
    v_target = 0.0;
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    return r;
  }
  if (std::abs(v_target) > lim_.max_speed) {
    r.speed_limited = true;
    v_target = std::copysign(lim_.max_speed, v_target);
  }
  const double dv_max = lim_.max_accel * dt;
  const double v_next = v_ + std::clamp(v_target - v_, -dv_max, dv_max);
  double q_next = q_ + 0.5 * (v_ + v_next) * dt;  // trapezoidal
  v_ = v_next;
  if (!lim_.continuous) {
    if (q_next <= lim_.lower && v_ <= 0.0) {
      q_next = lim_.lower;
      r.position_limited = q_ > lim_.lower || v_ < 0.0;
      v_ = 0.0;
    } else if (q_next >= lim_.upper && v_ >= 0.0) {
      q_next = lim_.upper;
      r.position_limited = q_ < lim_.upper || v_ > 0.0;
      v_ = 0.0;
    }
  }
  q_ = q_next;
  return r;
}

std::array<JointPlantLimits, kinematics::kDof> j2n6s200_plant_limits(double max_accel) noexcept {
  const kinematics::Model m = kinematics::j2n6s200();
  std::array<JointPlantLimits, kinematics::kDof> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto& l = m.limits[i];
    out[i] = {l.continuous, l.lower, l.upper, l.max_speed, max_accel};
  }
  return out;
}

std::array<double, kinematics::kDof> default_start_pose() noexcept {
  constexpr double d = std::numbers::pi / 180.0;
  return {275.0 * d, 167.5 * d, 57.0 * d, 240.0 * d, 82.5 * d, 75.0 * d};
}

}  // namespace sim
