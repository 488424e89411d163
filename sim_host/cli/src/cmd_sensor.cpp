// ivpf-sim sensor: the obstacle-tracking sensor, publishing a scenario's obstacles as they move.
#include <memory>
#include <string>

#include "commands.hpp"
#include "sim/standins/sensor_loop.hpp"

namespace sim::cli {
namespace {

struct SensorOptions {
  std::string can = "vcan0";
  std::string scenario;
  double rate_hz = 0.0;     // 0: the scenario's simulation.sensor_rate (default 30)
  double duration_s = 0.0;  // 0: until stopped
  std::string log;
  bool once = false;
};

int run_sensor(const SensorOptions& o) {
  Scenario s;
  if (!standins::load_sensor_scenario("ivpf-sim sensor", o.scenario, s)) return kExitUsage;
  standins::SensorLoopOptions loop;
  loop.can = o.can;
  loop.log = o.log;
  loop.rate_hz = o.rate_hz > 0.0 ? o.rate_hz : s.sensor_rate;
  loop.duration_s = o.duration_s;
  loop.once = o.once;
  return standins::run_sensor_loop(s, loop);
}

}  // namespace

void add_sensor_command(CLI::App& app, int& exit_code) {
  const auto [c, o] = add_command<SensorOptions>(
      app, exit_code, "sensor", run_sensor,
      "The obstacle-tracking sensor: publishes the scenario's obstacles (moving as the scenario\n"
      "says: constant velocity or waypoints) in the frames of docs/can.md at the sensor's rate\n"
      "(the scenario's simulation.sensor_rate, default 30 Hz).");
  c->add_option("scenario", o->scenario, "Scenario YAML (the format of docs/scenarios.md; its obstacles)")->required();
  add_can_option(*c, o->can);
  c->add_option("--rate", o->rate_hz, "Publication rate in Hz (default: the scenario's simulation.sensor_rate, else 30)");
  c->add_option("--duration", o->duration_s, "Stop after this many seconds of scenario time");
  c->add_option("--log", o->log, "Write a candump log of every frame sent");
  c->add_flag("--once", o->once, "Publish one list and exit");
}

}  // namespace sim::cli
