#pragma once
// The one sensor loop of the CAN stand-ins: a scenario's obstacles (sim::SensorModel, as the
// software-in-the-loop run's sensor) published in the sensor frames of docs/can.md at a fixed rate until stopped or for a
// duration. `ivpf-sim sensor` starts the scene at once; `ivpf-sim e2e` (its e2e-sensor process)
// holds it at t = 0 until the firmware's first motion command.
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace sim::standins {

struct SensorLoopOptions {
  const char* who = "ivpf-sim sensor";  // the messages' prefix
  std::string can = "vcan0";
  std::string log;                      // candump log of every frame sent (empty: none)
  double rate_hz = 30.0;
  double duration_s = 0.0;              // wall-clock seconds of the moving scene; 0: until stopped
  double time_scale = 1.0;              // the sensor's clock: scene time, this many times slower (e2e in a VM)
  bool wait_for_motion = false;         // scene time starts at the first non-zero RPDO1 velocity
  bool once = false;                    // publish one list and stop
};

// Loads the scenario at `path` for the sensor: false, with the message prefixed by `who` on
// stderr, when it does not load or has more obstacles than the sensor frames carry.
bool load_sensor_scenario(const char* who, const std::string& path, Scenario& s);

// Runs the sensor on the bus: the scenario's obstacles through its sensor model
// (sim/sensor_model.hpp: latency, jitter, noise, dropout, misses, seed), each list sent when it
// arrives with its age at sending in the list end (protocol v2); returns EXIT_SUCCESS, or
// EXIT_FAILURE when the bus cannot be opened.
int run_sensor_loop(const Scenario& s, const SensorLoopOptions& o);

}  // namespace sim::standins
