#pragma once
// hal::DriveLimits: one joint's limits as a drive's configuration gives them (the bus file's
// nodes.joint_N keys, can/bus_file.hpp), laid over the robot's table before the controller model
// is made (firmware::apply_joint_limits). Unset: the table's value stays.
namespace hal {

struct DriveLimits {
  bool has_max_speed = false;
  double max_speed = 0.0;      // rad/s
  bool has_position = false;
  double lower = 0.0;          // rad
  double upper = 0.0;
};

}  // namespace hal
