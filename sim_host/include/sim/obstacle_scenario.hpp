#pragma once
// The obstacles of a scenario file as the sensor emulator needs them. Minimal format for now (the
// simulator issue will define the full scenario format; this parser is kept apart to be merged):
//
//   rate_hz: 30                        # optional, the sensor's publication rate
//   obstacles:
//     - id: 1                          # optional, default: index + 1
//       type: sphere                   # sphere | capsule | box
//       position: [0.4, 0.1, 0.5]      # m, base frame, at t = 0
//       velocity: [0.0, -0.05, 0.0]    # m/s, optional (default 0)
//       size: [0.05]                   # sphere [r]; capsule [r, half length]; box [hx, hy, hz]
//       orientation: [1, 0, 0, 0]      # optional unit quaternion w x y z (capsule axis = z)
#include <string>
#include <vector>

#include "hal/obstacle_feed.hpp"

namespace sim {

struct ObstacleScenario {
  double rate_hz = 30.0;
  std::vector<hal::Obstacle> obstacles;  // at t = 0; at most hal::kMaxObstacles
};

// Returns false with a message naming the offending entry on any malformed input.
bool parse_obstacle_scenario(const std::string& yaml_text, ObstacleScenario& out, std::string& error);
bool load_obstacle_scenario(const std::string& path, ObstacleScenario& out, std::string& error);

// The obstacles at time t (constant velocity), for the sensor emulator.
hal::Obstacle obstacle_at(const hal::Obstacle& o0, double t_s) noexcept;

}  // namespace sim
