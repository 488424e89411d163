// The bus file's per-drive limits applied to the controller's model (see firmware/cycle/config.hpp).
#include <cstdio>
#include <string>

#include "firmware/cycle/config.hpp"

namespace firmware::cycle {

hal::Result<> apply_joint_limits(const std::array<hal::DriveLimits, kinematics::kDof>& drive_limits,
                                 kinematics::Model& robot) {
  std::array<kinematics::JointLimit, kinematics::kDof> limits = robot.limits;
  char b[192];
  for (int j = 0; j < kinematics::kDof; ++j) {
    const hal::DriveLimits& v = drive_limits[static_cast<std::size_t>(j)];
    kinematics::JointLimit& lim = limits[static_cast<std::size_t>(j)];
    const std::string key = "nodes.joint_" + std::to_string(j + 1) + ".";
    if (v.has_max_speed) {
      if (!(v.max_speed > 0.0) || v.max_speed > lim.max_speed) {
        std::snprintf(b, sizeof b, "%g rad/s: not in (0, %g], the table's speed limit of joint %d (a limit may only be tightened)",
                      v.max_speed, lim.max_speed, j + 1);
        return hal::Error{"", key + "max_speed", b};
      }
      lim.max_speed = v.max_speed;
    }
    if (v.has_position) {
      if (!(v.lower < v.upper)) {
        std::snprintf(b, sizeof b, "%g rad is not above position_lower %g rad", v.upper, v.lower);
        return hal::Error{"", key + "position_upper", b};
      }
      if (!lim.continuous && v.lower < lim.lower) {
        std::snprintf(b, sizeof b, "%g rad is below the table's %g rad for joint %d (a limit may only be tightened)",
                      v.lower, lim.lower, j + 1);
        return hal::Error{"", key + "position_lower", b};
      }
      if (!lim.continuous && v.upper > lim.upper) {
        std::snprintf(b, sizeof b, "%g rad is above the table's %g rad for joint %d (a limit may only be tightened)",
                      v.upper, lim.upper, j + 1);
        return hal::Error{"", key + "position_upper", b};
      }
      lim.continuous = false;
      lim.lower = v.lower;
      lim.upper = v.upper;
    }
  }
  robot.limits = limits;
  return {};
}

}  // namespace firmware::cycle
