// The executive's port over the simulated drives, sensor and planner (sim_port.hpp).
#include "sim_port.hpp"

#include <algorithm>
#include <cmath>

#include "ivpf/route/route.hpp"
#include "sim/sensor.hpp"

namespace sim::sitl {

using firmware::cycle::State;
using kinematics::JointVector;

firmware::cycle::Config firmware_config(const Scenario& s, Planner planner, Layers layers) {
  firmware::cycle::Config c;
  c.rate_hz = s.control_rate;
  c.tolerance = s.tolerance;
  c.has_target = true;
  c.target = s.target;
  c.hand = s.hand;
  c.fingers = s.fingers;
  c.cell = s.cell;
  c.params = planner == Planner::kVpf ? s.vpf_params : s.params;
  c.safety = s.safety;
  c.safety.enabled = layers == Layers::kFull;
  c.route = s.route;
  // The firmware is told the sensor as it is.
  const SensorDeclaration d = sensor_declaration(s);
  c.sensor.rate_hz = d.rate_hz;
  c.sensor.latency_s = d.latency_s;
  c.sensor.latency_jitter_s = d.latency_jitter_s;
  c.sensor.noise_m = d.noise_m;
  c.sensor.velocity_noise_m_s = d.velocity_noise_m_s;
  c.sensor.max_accel_m_s2 = d.max_accel_m_s2;
  c.sensor.lost_lists = d.lost_lists;
  return c;
}

void SimDrives::take_requests(hal::MemoryJointBus& bus) noexcept {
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

SimPort::SimPort(const Scenario& s, const firmware::cycle::Config& cfg, RunRecorder& rec,
                 firmware::cycle::ControlCycle& cc, hal::MemoryJointBus& bus, hal::MemoryObstacleFeed& feed,
                 firmware::executive::RouteService& planner, firmware::executive::OperatorCommands& commands,
                 std::uint64_t first_cycle_us) noexcept
    : s_{s},
      cfg_{cfg},
      rec_{rec},
      cc_{cc},
      bus_{bus},
      feed_{feed},
      planner_{planner},
      commands_{commands},
      sensor_period_us_{static_cast<std::uint64_t>(std::llround(1e6 / s.sensor_rate))},
      planner_latency_us_{static_cast<std::uint64_t>(std::llround(cfg.route.planner_latency_s * 1e6))},
      next_list_us_{first_cycle_us},
      sensor_{s, cfg.watchdog.workspace_radius},
      cycles_{rec.cycles()},
      max_startup_cycles_{static_cast<int>(std::ceil(cfg.watchdog.startup_timeout_s * s.control_rate)) + 10} {}

double SimPort::scene_time(std::uint64_t t_us) const noexcept {
  return control_t0_us_ == 0 || t_us <= control_t0_us_ ? 0.0 : static_cast<double>(t_us - control_t0_us_) * 1e-6;
}

// The sensor: capture, and deliver what has arrived by now (the newest arrived list is what the
// in-memory feed holds; an older one arrived in the same cycle is overwritten, as on the bus).
void SimPort::sense(std::uint64_t now) noexcept {
  while (next_list_us_ <= now) {
    sensor_.capture(scene_time(next_list_us_), next_list_us_);
    next_list_us_ += sensor_period_us_;
  }
  hal::ObstacleList l;
  while (sensor_.deliver(now, l)) {
    l.sequence = ++sequence_;
    feed_.list = l;
  }
}

// Goal id k is the task's leg k - 1 (run_firmware submits them so).
void SimPort::move_goal(std::uint64_t now) noexcept {
  const std::uint32_t id = cc_.goal().id;
  if (s_.targets.empty() || id == 0 || id > s_.targets.size() || cc_.goal_phase() != firmware::cycle::GoalPhase::kMoving) return;
  const ScenarioGoal& g = s_.targets[id - 1];
  if (g.waypoints.empty() || !cc_.goal().moving) {
    if (g.waypoints.empty() || cc_.goal().target.position == g.waypoints.back().position) return;
  }
  const double t = scene_time(now);
  firmware::cycle::GoalCommand c;
  c.kind = firmware::cycle::GoalCommandKind::kMove;
  c.goal = cc_.goal();
  c.goal.target.position = goal_position_at(g, t);
  c.goal.moving = t < g.waypoints.back().t;
  cc_.submit(c);
}

void SimPort::take_goal_events(double t) noexcept {
  firmware::cycle::GoalEvent e;
  while (cc_.pop_goal_event(e)) {
    const int leg = static_cast<int>(e.goal) - 1;
    if (e.kind == firmware::cycle::GoalEventKind::kStarted) rec_.start_leg(leg, t);
    if (e.kind == firmware::cycle::GoalEventKind::kArrived) rec_.arrive_leg(leg, t);
  }
}

bool SimPort::send_sync(std::uint64_t now) noexcept {
  sync_us_ = now;
  sense(now);
  move_goal(now);
  // The drives: their state, and feedback sampled at this cycle's SYNC.
  drives_.take_requests(bus_);
  const JointVector q = rec_.q();
  const JointVector v = rec_.v();
  for (int j = 0; j < hal::kJoints; ++j) {
    hal::JointFeedback& f = bus_.feedback.joints[static_cast<std::size_t>(j)];
    f.position_rad = q[j];
    f.velocity_rad_s = v[j];
    f.state = drives_.state;
    f.stamp_us = now;
    f.fresh = true;
  }
  bus_.feedback.stamp_us = now;
  if (reply_pending_ && reply_at_us_ <= now) {
    planner_.deliver(cc_);
    reply_pending_ = false;
  }
  return true;
}

void SimPort::send_commands(std::uint64_t /*now_us*/) noexcept {
  const std::uint64_t now = sync_us_;
  const firmware::cycle::CycleRecord& r = cc_.record();
  const auto state = static_cast<State>(r.state);
  if (planner_.plan_next(cc_)) {
    const ivpf::route::PlanStats& ps = planner_.stats();
    LayerCounts& lc = rec_.metrics().layer_counts;
    lc.route_samples += ps.samples;
    if (ps.status != ivpf::route::RouteStatus::kFound && lc.route_failure.empty()) {
      lc.route_failure = ivpf::route::to_string(ps.status);
    }
    reply_pending_ = true;
    reply_at_us_ = now + planner_latency_us_;
  }
  const int k = cycle_++;
  if (!running_seen_) {
    if (state != State::kRunning) {
      ++startup_cycles_;
      if (state == State::kStartFailed) {
        end_run();
        return;
      }
      rec_.apply(JointVector::Zero());
      if (startup_cycles_ > max_startup_cycles_) end_run();
      return;
    }
    running_seen_ = true;
    control_t0_us_ = now;
  }
  if (k - startup_cycles_ > cycles_) {
    end_run();
    return;
  }
  record(now, r, state);
}

// The sample of a cycle after the start, and the plant's period.
void SimPort::record(std::uint64_t now, const firmware::cycle::CycleRecord& r, State state) noexcept {
  const double t = scene_time(now);
  LayerCounts& lc = rec_.metrics().layer_counts;
  JointVector cmd = JointVector::Zero();
  if (drives_.driving()) {
    for (int j = 0; j < hal::kJoints; ++j) cmd[j] = bus_.command.velocity_rad_s[static_cast<std::size_t>(j)];
  }
  Sample extra;
  if (state == State::kRunning) {
    const ivpf::StepOutput& out = cc_.step_output();
    ++lc.cycles;
    extra.tangential = out.tangential_active;
    extra.lambda = out.lambda_att;
    extra.v_att = out.v_att.norm();
    for (int j = 0; j < out.num_obstacles; ++j) {
      extra.repulsive_pairs += out.obstacles[static_cast<std::size_t>(j)].pairs_in_range;
    }
    if (out.limits_mask != 0) ++lc.limits;
    if (r.route == static_cast<std::uint8_t>(ivpf::route::FollowStatus::kFollowing)) ++lc.route_cycles;
    extra.safety_active = (r.safety & firmware::cycle::kSafetyActive) != 0;
    extra.safety_stop = (r.safety & (firmware::cycle::kSafetyStop | firmware::cycle::kSafetySolverFailure)) != 0;
    if (extra.safety_active) ++lc.safety_active;
    if (extra.safety_stop) ++lc.safety_stop;
    if ((r.safety & firmware::cycle::kSafetyEvade) != 0) ++lc.safety_evade;
    extra.monitor_limited = r.envelope_scale < 1.0;
    if (extra.monitor_limited) {
      ++lc.monitor_limited;
      lc.min_monitor_scale = std::min(lc.min_monitor_scale, r.envelope_scale);
    }
  } else if (lc.faults == 0) {
    lc.faults = 1;
    lc.first_fault = firmware::cycle::to_string(cc_.cause());
  }
  take_goal_events(t);
  if (!rec_.record(t, cmd, extra)) {
    end_run();
    return;
  }
  // The drives follow the command until the next SYNC (quick stop: ramp to zero).
  rec_.apply(cmd);
}

}  // namespace sim::sitl
