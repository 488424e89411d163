#pragma once
// What the obstacle sensor reports of a scenario obstacle: its hal::Obstacle (the CAN sensor
// frames' contents) at scene time t (obstacles.cpp). Shared by the software-in-the-loop run's
// simulated sensor (sitl.cpp) and the CAN sensor loop of `ivpf-sim sensor` and `ivpf-sim e2e`.
#include "hal/obstacle_feed.hpp"
#include "sim/scenario.hpp"

namespace sim {

hal::Obstacle sensor_obstacle(const ScenarioObstacle& o, double t);

}  // namespace sim
