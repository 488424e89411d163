// Software in the loop: the firmware's own executive (firmware::executive::Executive) and cycle
// (firmware::cycle::ControlCycle), the objects ivpf-fw runs, driven in process on a
// hal::ManualClock over sim::SimPort: simulated CiA 402 drives around the same plant as the CAN
// drive emulator, a simulated sensor publishing lists at the scenario's sensor rate and latency
// as `ivpf-sim sensor` does on the bus, and the route planner service between cycles. What
// differs from `ivpf-sim e2e` is only the bus.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "firmware/cycle/config.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "firmware/executive/executive.hpp"
#include "firmware/executive/route_service.hpp"
#include "hal/memory.hpp"
#include "run_recorder.hpp"
#include "sim/sitl/simulation.hpp"
#include "sim_port.hpp"

namespace sim::sitl {
namespace {

// The executive's clock at its first cycle (the simulated sensor's first measurement).
constexpr std::uint64_t kFirstCycleUs = 1'000'000;

}  // namespace

RunResult run_firmware(const Scenario& s, Planner planner, const RunOptions& opt) {
  namespace fwc = firmware::cycle;
  namespace fwe = firmware::executive;
  RunRecorder rec(s, opt, planner);
  const fwc::Config cfg = firmware_config(s, planner, opt.layers);
  if (const hal::Result<> valid = fwc::validate(cfg); !valid) {
    RunResult r = rec.take();
    r.metrics.note = "firmware configuration rejected: " + valid.message();
    return r;
  }
  ivpf::Model model;
  if (const hal::Result<> made = ivpf::make_model(rec.robot(), cfg.params, model); !made) {
    RunResult r = rec.take();
    r.metrics.note = "invalid parameters: " + made.message();
    return r;
  }
  model.cell = s.cell;
  if (s.obstacles.size() > static_cast<std::size_t>(hal::kMaxObstacles)) {
    RunResult r = rec.take();
    r.metrics.note = "more obstacles than the sensor's list holds (" + std::to_string(hal::kMaxObstacles) + ")";
    return r;
  }
  auto bus = std::make_unique<hal::MemoryJointBus>();
  auto feed = std::make_unique<hal::MemoryObstacleFeed>();
  // A task: its goals are handed to the cycle as an operator's queue (ids 1..n), none from the
  // configuration.
  fwc::Config cycle_cfg = cfg;
  cycle_cfg.has_target = s.targets.empty();
  auto cycle = std::make_unique<fwc::ControlCycle>(cycle_cfg, model, *bus, *feed);
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    fwc::GoalCommand c;
    c.kind = fwc::GoalCommandKind::kQueue;
    c.goal.id = static_cast<std::uint32_t>(i + 1);
    c.goal.target = s.targets[i].target;
    c.goal.tolerance = s.targets[i].tolerance;
    c.goal.dwell_s = s.targets[i].dwell_s;
    c.goal.speed_scale = s.targets[i].speed_scale;
    c.goal.moving = !s.targets[i].waypoints.empty();
    cycle->submit(c);
  }
  auto planner_service = std::make_unique<fwe::RouteService>(cfg.route, model, s.rrt_seed);
  fwe::OperatorCommands commands;
  SimPort port(s, cfg, rec, *cycle, *bus, *feed, *planner_service, commands, kFirstCycleUs);
  const fwe::ExecutiveTiming timing = fwe::executive_timing(cfg);
  // The executive starts one period before its first cycle.
  hal::ManualClock clock(kFirstCycleUs - timing.period_us);
  auto ring = std::make_unique<fwc::TelemetryRing>();
  auto stats = std::make_unique<fwe::Timing>();
  fwe::NullServiceLink service;
  fwe::WatchdogSchedule watchdog{0};
  fwe::Executive exec(clock, port, *cycle, *ring, *stats, commands, service, watchdog);
  exec.set_log(nullptr);
  // No exit rule: the port ends the run (the recorder's end, the duration, a start that lasts too
  // long) or the firmware refuses to start.
  exec.run(fwe::ExitPolicy{}, timing);

  RunResult res = rec.take();
  if (!port.running_seen()) {
    res.metrics.note = std::string("the firmware never started: ") + fwc::to_string(cycle->cause());
    res.metrics.layer_counts.faults = 1;
    res.metrics.layer_counts.first_fault = fwc::to_string(cycle->cause());
  } else if (res.metrics.layer_counts.faults > 0 && res.metrics.note.empty()) {
    res.metrics.note = "firmware stopped: " + res.metrics.layer_counts.first_fault;
  }
  res.metrics.layer_counts.faults = static_cast<int>(cycle->counters().faults);
  res.metrics.layer_counts.route_plans = static_cast<int>(cycle->counters().route_requests);  // each is planned
  res.metrics.layer_counts.routes_found = static_cast<int>(cycle->counters().routes_found);
  res.metrics.layer_counts.routes_abandoned = static_cast<int>(cycle->counters().routes_abandoned);
  return res;
}

}  // namespace sim::sitl
