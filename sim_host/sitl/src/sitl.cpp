// Software in the loop: firmware::ControlCycle, the object ivpf-fw runs, driven in process over
// hal's in-memory joint bus and obstacle feed, on a simulated clock. The joint bus is backed by
// simulated CiA 402 drives around the same plant as the CAN drive emulator (sim::JointPlant); the
// obstacle feed by a simulated sensor publishing lists at the scenario's sensor rate and latency,
// as `ivpf-sim sensor` does on the bus. What differs from `ivpf-sim e2e` is only the bus.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "firmware/config.hpp"
#include "firmware/control_cycle.hpp"
#include "hal/memory.hpp"
#include "run_recorder.hpp"
#include "ivpf/route/route.hpp"
#include "sim/sensor.hpp"
#include "sim/sitl/simulation.hpp"

namespace sim::sitl {
namespace {

using kinematics::JointVector;

// Six drives' CiA 402 power state as the firmware's requests move it (the CAN emulator's
// behaviour without the bus): enable -> Operation enabled in the next cycle; quick stop -> Quick
// stop active, velocity ramped to zero by the plant; fault reset / disable -> Switch on disabled.
struct SimDrives {
  hal::DriveState state = hal::DriveState::kSwitchOnDisabled;

  void take_requests(hal::MemoryJointBus& bus) {
    for (int i = 0; i < bus.request_count; ++i) {
      switch (bus.requests[static_cast<std::size_t>(i)].what) {
        case hal::DriveRequest::kEnable:
          state = hal::DriveState::kOperationEnabled;
          break;
        case hal::DriveRequest::kQuickStop:
          state = hal::DriveState::kQuickStopActive;
          break;
        case hal::DriveRequest::kFaultReset:
        case hal::DriveRequest::kDisable:
          state = hal::DriveState::kSwitchOnDisabled;
          break;
      }
    }
    bus.request_count = 0;
  }
  [[nodiscard]] bool driving() const { return state == hal::DriveState::kOperationEnabled; }
};

firmware::Config firmware_config(const Scenario& s, Planner planner, Layers layers) {
  firmware::Config c;
  c.rate_hz = s.control_rate;
  c.tolerance = s.tolerance;
  c.has_target = true;
  c.target = s.target;
  c.hand = s.hand;
  c.params = planner == Planner::kVpf ? s.vpf_params : s.params;
  c.safety = s.safety;
  c.safety.enabled = layers == Layers::kFull;
  c.route = s.route;
  return c;
}

}  // namespace

RunResult run_firmware(const Scenario& s, Planner planner, const RunOptions& opt) {
  RunRecorder rec(s, opt, planner);
  const firmware::Config cfg = firmware_config(s, planner, opt.layers);
  if (const hal::Result<> valid = firmware::validate(cfg); !valid) {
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
  if (s.obstacles.size() > static_cast<std::size_t>(hal::kMaxObstacles)) {
    RunResult r = rec.take();
    r.metrics.note = "more obstacles than the sensor's list holds (" + std::to_string(hal::kMaxObstacles) + ")";
    return r;
  }
  auto bus = std::make_unique<hal::MemoryJointBus>();
  auto feed = std::make_unique<hal::MemoryObstacleFeed>();
  auto cycle = std::make_unique<firmware::ControlCycle>(cfg, model, *bus, *feed);
  SimDrives drives;
  cycle->start(1'000'000);
  // The firmware's planner thread, run between cycles: a request is planned at once and its
  // answer delivered planner_latency_s later (scene time), so a run is the same on every machine.
  std::unique_ptr<ivpf::route::RoutePlanner> planner_obj;
  auto reply = std::make_unique<ivpf::route::Route>();
  auto request = std::make_unique<ivpf::route::PlanRequest>();
  bool reply_pending = false;
  std::uint64_t reply_at_us = 0;

  const std::uint64_t period_us = cycle->period_us();
  const std::uint64_t t_base_us = 1'000'000;  // the monotonic clock's reading at the first cycle
  const auto sensor_period_us = static_cast<std::uint64_t>(std::llround(1e6 / s.sensor_rate));
  const auto latency_us = static_cast<std::uint64_t>(std::llround(1e6 * s.sensor_latency));
  std::uint64_t next_list_us = t_base_us;  // the sensor's next measurement
  std::uint64_t control_t0_us = 0;         // first running cycle: scene time 0
  std::uint32_t sequence = 0;
  // Lists in flight: measured at next_list_us, delivered latency_us later. One pending list is
  // enough while the latency is below a sensor period; a longer latency keeps the newest.
  bool pending = false;
  hal::ObstacleList in_flight{};
  std::uint64_t in_flight_arrival_us = 0;

  auto scene_time = [&](std::uint64_t t_us) {
    return control_t0_us == 0 || t_us <= control_t0_us ? 0.0 : static_cast<double>(t_us - control_t0_us) * 1e-6;
  };

  LayerCounts& lc = rec.metrics().layer_counts;
  const int max_startup_cycles = static_cast<int>(std::ceil(cfg.watchdog.startup_timeout_s * s.control_rate)) + 10;
  const int n = rec.cycles();
  int startup_cycles = 0;
  bool running_seen = false;
  for (int k = 0; running_seen ? true : startup_cycles <= max_startup_cycles; ++k) {
    const std::uint64_t now = t_base_us + static_cast<std::uint64_t>(k) * period_us;
    // The sensor: measure, and deliver what has arrived by now.
    while (next_list_us <= now) {
      hal::ObstacleList l{};
      const double t_meas = scene_time(next_list_us);
      for (const ScenarioObstacle& o : s.obstacles) {
        // The sensor sees the workspace only: an obstacle that has flown beyond the radius the
        // firmware accepts is not in the list (the CAN sensor emulator drops what its frames
        // cannot carry); the tracker keeps its last track.
        if (obstacle_position_at(o, t_meas).norm() > cfg.watchdog.workspace_radius) continue;
        l.items[static_cast<std::size_t>(l.count)] = sensor_obstacle(o, t_meas);
        l.items[static_cast<std::size_t>(l.count)].stamp_us = next_list_us + latency_us;
        ++l.count;
      }
      l.stamp_us = next_list_us + latency_us;
      in_flight = l;
      in_flight_arrival_us = l.stamp_us;
      pending = true;
      next_list_us += sensor_period_us;
    }
    if (pending && in_flight_arrival_us <= now) {
      in_flight.sequence = ++sequence;
      feed->list = in_flight;
      pending = false;
    }
    // The drives: their state, and feedback sampled at this cycle's SYNC.
    drives.take_requests(*bus);
    const JointVector q = rec.q();
    const JointVector v = rec.v();
    for (int j = 0; j < hal::kJoints; ++j) {
      hal::JointFeedback& f = bus->feedback.joints[static_cast<std::size_t>(j)];
      f.position_rad = q[j];
      f.velocity_rad_s = v[j];
      f.state = drives.state;
      f.stamp_us = now;
      f.fresh = true;
    }
    bus->feedback.stamp_us = now;

    if (reply_pending && reply_at_us <= now) {
      cycle->deliver_route(*reply);
      reply_pending = false;
    }
    const firmware::CycleRecord& r = cycle->cycle(now);
    const auto state = static_cast<firmware::State>(r.state);
    if (cycle->pop_plan_request(*request)) {
      if (!planner_obj) planner_obj = std::make_unique<ivpf::route::RoutePlanner>();
      const ivpf::route::PlanStats ps = planner_obj->plan(cfg.route, model, *request, s.rrt_seed, *reply);
      LayerCounts& lcr = rec.metrics().layer_counts;
      lcr.route_samples += ps.samples;
      if (ps.status != ivpf::route::RouteStatus::kFound && lcr.route_failure.empty()) lcr.route_failure = ivpf::route::to_string(ps.status);
      reply_pending = true;
      reply_at_us = now + static_cast<std::uint64_t>(std::llround(cfg.route.planner_latency_s * 1e6));
    }
    if (!running_seen) {
      if (state != firmware::State::kRunning) {
        ++startup_cycles;
        if (state == firmware::State::kStartFailed) break;
        rec.apply(JointVector::Zero());
        continue;
      }
      running_seen = true;
      control_t0_us = now;
    }
    const double t = scene_time(now);
    if (k - startup_cycles > n) break;
    JointVector cmd = JointVector::Zero();
    if (drives.driving()) {
      for (int j = 0; j < hal::kJoints; ++j) cmd[j] = bus->command.velocity_rad_s[static_cast<std::size_t>(j)];
    }
    Sample extra;
    if (state == firmware::State::kRunning) {
      const ivpf::StepOutput& out = cycle->step_output();
      ++lc.cycles;
      extra.tangential = out.tangential_active;
      extra.lambda = out.lambda_att;
      extra.v_att = out.v_att.norm();
      for (int j = 0; j < out.num_obstacles; ++j) {
        extra.repulsive_pairs += out.obstacles[static_cast<std::size_t>(j)].pairs_in_range;
      }
      if (out.limits_mask != 0) ++lc.limits;
      if (r.route == static_cast<std::uint8_t>(ivpf::route::FollowStatus::kFollowing)) ++lc.route_cycles;
      extra.safety_active = (r.safety & firmware::kSafetyActive) != 0;
      extra.safety_stop = (r.safety & (firmware::kSafetyStop | firmware::kSafetySolverFailure)) != 0;
      if (extra.safety_active) ++lc.safety_active;
      if (extra.safety_stop) ++lc.safety_stop;
      if ((r.safety & firmware::kSafetyEvade) != 0) ++lc.safety_evade;
      extra.monitor_limited = r.envelope_scale < 1.0;
      if (extra.monitor_limited) {
        ++lc.monitor_limited;
        lc.min_monitor_scale = std::min(lc.min_monitor_scale, r.envelope_scale);
      }
    } else if (lc.faults == 0) {
      lc.faults = 1;
      lc.first_fault = firmware::to_string(cycle->cause());
    }
    if (!rec.record(t, cmd, extra)) break;
    // The drives follow the command until the next SYNC (quick stop: ramp to zero).
    rec.apply(cmd);
  }
  RunResult res = rec.take();
  if (!running_seen) {
    res.metrics.note = std::string("the firmware never started: ") + firmware::to_string(cycle->cause());
    res.metrics.layer_counts.faults = 1;
    res.metrics.layer_counts.first_fault = firmware::to_string(cycle->cause());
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
