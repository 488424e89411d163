// ControlCycle's goals (docs/operate.md): the commands handed in, the queue, arrival and dwell,
// the streamed goal and its timeout, the events. Apart from control_cycle.cpp for its size; the
// same class, the same rules: no heap, no exceptions, no I/O.
#include <cmath>

#include "firmware/cycle/control_cycle.hpp"
#include "hal/base/enum_names.hpp"

namespace firmware::cycle {

const char* to_string(AbandonReason r) noexcept {
  static constexpr hal::EnumNames<AbandonReason::kRefused> kNames{"none",    "replaced", "cancelled",
                                                                  "stopped", "timeout",  "queue-full"};
  return kNames.name(r);
}

const char* to_string(GoalEventKind k) noexcept {
  static constexpr hal::EnumNames<GoalEventKind::kIdle> kNames{"started",   "arrived",        "done", "stalled",
                                                               "abandoned", "stream-timeout", "idle"};
  return kNames.name(k);
}

const char* to_string(GoalPhase p) noexcept {
  static constexpr hal::EnumNames<GoalPhase::kStreaming> kNames{"idle", "moving", "dwelling", "holding", "streaming"};
  return kNames.name(p);
}

namespace {
std::uint64_t seconds_us(double s) noexcept { return s > 0.0 ? static_cast<std::uint64_t>(std::llround(s * 1e6)) : 0; }
}  // namespace

void ControlCycle::publish_status() noexcept {
  CycleStatus& s = status_.back();
  s.cycle = record_.cycle;
  s.t_us = record_.t_us;
  s.state = record_.state;
  s.cause = record_.cause;
  s.q = record_.q;
  s.tool_position = {out_.ee_position.x(), out_.ee_position.y(), out_.ee_position.z()};
  s.tool_orientation = tool_orientation_;  // of the last step (the kinematics hold nothing before it)
  s.goal = goal_;
  s.phase = phase_;
  s.queued = queue_.size();
  s.speed_override = speed_override_;
  s.d0_m = out_.d0;
  s.min_distance_m = out_.min_distance;
  s.closest_obstacle = -1;
  double closest = out_.min_distance;
  for (int j = 0; j < out_.num_obstacles; ++j) {
    const ivpf::ObstacleDiagnostics& o = out_.obstacles[static_cast<std::size_t>(j)];
    if (o.rho_b <= closest) {
      closest = o.rho_b;
      s.closest_obstacle = o.id;
    }
  }
  s.safety = record_.safety;
  s.route = record_.route;
  s.envelope_scale = record_.envelope_scale;
  s.goal_commands = counters_.goal_commands;
  s.obstacles = list_;
  status_.publish();
}

void ControlCycle::goal_event(std::uint64_t now_us, GoalEventKind kind, std::uint32_t id, AbandonReason why) noexcept {
  GoalEvent e;
  e.cycle = counters_.cycles;
  e.t_us = now_us;
  e.kind = kind;
  e.reason = why;
  e.goal = id;
  e.d0_m = out_.d0;
  goal_events_.push(e);
}

// The current goal (if one is followed) and every queued goal end without arriving.
void ControlCycle::abandon_goals(std::uint64_t now_us, AbandonReason why) noexcept {
  if (phase_ == GoalPhase::kMoving || phase_ == GoalPhase::kDwelling || phase_ == GoalPhase::kStreaming) {
    goal_event(now_us, GoalEventKind::kAbandoned, goal_.id, why);
    ++counters_.goals_abandoned;
  }
  Goal g;
  while (queue_.pop(g)) {
    goal_event(now_us, GoalEventKind::kAbandoned, g.id, why);
    ++counters_.goals_abandoned;
  }
  phase_ = GoalPhase::kIdle;
}

void ControlCycle::start_goal(std::uint64_t now_us, const Goal& g, GoalPhase phase) noexcept {
  goal_ = g;
  phase_ = phase;
  goal_since_us_ = now_us;
  in_.target = g.target;
  // A new goal: the way round the last one is of no use (an answer still to come is dropped).
  route_reset(now_us);
  plan_pending_ = false;
  ++counters_.goals_started;
  goal_event(now_us, GoalEventKind::kStarted, g.id);
}

// Arrived and dwelled: the next goal, or hold this one.
void ControlCycle::finish_goal(std::uint64_t now_us) noexcept {
  goal_event(now_us, GoalEventKind::kDone, goal_.id);
  Goal next;
  if (queue_.pop(next)) {
    start_goal(now_us, next, GoalPhase::kMoving);
    return;
  }
  phase_ = GoalPhase::kHolding;
  goal_event(now_us, GoalEventKind::kIdle, goal_.id);
}

void ControlCycle::take_goal_commands(std::uint64_t now_us) noexcept {
  while (goal_commands_.pop(command_)) {
    ++counters_.goal_commands;
    switch (command_.kind) {
      case GoalCommandKind::kQueue:
        if (!queue_.push(command_.goal)) {
          goal_event(now_us, GoalEventKind::kAbandoned, command_.goal.id, AbandonReason::kRefused);
          ++counters_.goals_abandoned;
        }
        break;
      case GoalCommandKind::kGoto:
        abandon_goals(now_us, AbandonReason::kReplaced);
        queue_.push(command_.goal);
        break;
      case GoalCommandKind::kStream:
        if (phase_ == GoalPhase::kStreaming) {
          goal_ = command_.goal;  // an update: the same stream, no event
          in_.target = goal_.target;
        } else {
          abandon_goals(now_us, AbandonReason::kReplaced);
          start_goal(now_us, command_.goal, GoalPhase::kStreaming);
        }
        stream_deadline_us_ = now_us + seconds_us(command_.value);
        break;
      case GoalCommandKind::kCancel:
        if (phase_ != GoalPhase::kIdle || !queue_.empty()) {
          abandon_goals(now_us, AbandonReason::kCancelled);
          goal_event(now_us, GoalEventKind::kIdle, goal_.id);
        }
        break;
      case GoalCommandKind::kMove:
        if ((phase_ == GoalPhase::kMoving || phase_ == GoalPhase::kDwelling) && command_.goal.id == goal_.id) {
          goal_.target = command_.goal.target;
          goal_.moving = command_.goal.moving;
          in_.target = goal_.target;
        }
        break;
      case GoalCommandKind::kSpeed:
        if (std::isfinite(command_.value)) {
          speed_override_ = command_.value < 0.0 ? 0.0 : (command_.value > 1.0 ? 1.0 : command_.value);
        }
        break;
    }
  }
}

// In a running cycle, before the step: the next goal when there is none, the timeouts.
void ControlCycle::goals_before_step(std::uint64_t now_us) noexcept {
  if (phase_ == GoalPhase::kStreaming && now_us > stream_deadline_us_) {
    goal_event(now_us, GoalEventKind::kStreamTimeout, goal_.id);
    ++counters_.stream_timeouts;
    phase_ = GoalPhase::kIdle;
  }
  if (phase_ == GoalPhase::kMoving && goal_.timeout_s > 0.0 && now_us - goal_since_us_ > seconds_us(goal_.timeout_s)) {
    goal_event(now_us, GoalEventKind::kAbandoned, goal_.id, AbandonReason::kTimeout);
    ++counters_.goals_abandoned;
    phase_ = GoalPhase::kIdle;
  }
  if (phase_ == GoalPhase::kIdle || phase_ == GoalPhase::kHolding) {
    Goal next;
    if (queue_.pop(next)) start_goal(now_us, next, GoalPhase::kMoving);
  }
}

// In a running cycle, after the step: arrival (d0 of this step), the dwell.
void ControlCycle::goals_after_step(std::uint64_t now_us) noexcept {
  if (phase_ == GoalPhase::kMoving && !goal_.moving && out_.d0 < goal_.tolerance) {
    goal_event(now_us, GoalEventKind::kArrived, goal_.id);
    ++counters_.goals_arrived;
    if (!arrived_ && queue_.empty()) {
      arrived_ = true;
      arrival_s_ = static_cast<double>(now_us - t0_us_) * 1e-6;
    }
    phase_ = GoalPhase::kDwelling;
    dwell_until_us_ = now_us + seconds_us(goal_.dwell_s);
  }
  if (phase_ == GoalPhase::kDwelling && now_us >= dwell_until_us_) finish_goal(now_us);
}

}  // namespace firmware::cycle
