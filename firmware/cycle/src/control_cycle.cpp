#include "firmware/cycle/control_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hal/base/enum_names.hpp"
#include "ivpf/cell_obstacles.hpp"

namespace firmware::cycle {

namespace {
constexpr std::uint64_t kFaultGraceCycles = 10;

// A lost drive's fault cause, from what the bus backend knows of the loss.
FaultCause lost_cause(hal::LinkLoss l) noexcept {
  switch (l) {
    case hal::LinkLoss::kPreOperational: return FaultCause::kDrivePreOperational;
    case hal::LinkLoss::kStopped: return FaultCause::kDriveNmtStopped;
    case hal::LinkLoss::kNotRemote: return FaultCause::kDriveNotRemote;
    case hal::LinkLoss::kSecondMaster: return FaultCause::kSecondMaster;
    case hal::LinkLoss::kNone:
    case hal::LinkLoss::kHeartbeatTimeout: break;
  }
  return FaultCause::kHeartbeatLost;
}
// What a safety outcome other than kPassed adds to kSafetyActive in the cycle's record, and the
// counter it adds one to (none for kProjected).
struct SafetyMark {
  std::uint8_t flag;
  std::uint64_t CycleCounters::*counter;
};
SafetyMark safety_mark(ivpf::safety::SafetyOutcome o) noexcept {
  using O = ivpf::safety::SafetyOutcome;
  switch (o) {
    case O::kAccelRelaxed: return {kSafetyAccelRelaxed, &CycleCounters::safety_relaxed_cycles};
    case O::kEvade: return {kSafetyEvade, &CycleCounters::safety_evade_cycles};
    case O::kStop: return {kSafetyStop, &CycleCounters::safety_stop_cycles};
    case O::kSolverFailure: return {kSafetySolverFailure, &CycleCounters::safety_solver_failures};
    case O::kPassed:
    case O::kProjected: break;
  }
  return {0, nullptr};
}
}  // namespace

const char* to_string(State s) noexcept {
  static constexpr hal::EnumNames<State::kStartFailed> kNames{"startup", "running", "stopping", "stopped",
                                                              "start-failed"};
  return kNames.name(s);
}

const char* to_string(FaultCause c) noexcept {
  static constexpr hal::EnumNames<FaultCause::kBringUpFailed> kNames{
      "none",                                          // kNone
      "drive feedback missing",                        // kFeedbackMissing
      "drive heartbeat lost",                          // kHeartbeatLost
      "EMCY received",                                 // kEmcy
      "drive in Fault",                                // kDriveFault
      "drive left Operation enabled",                  // kDriveNotEnabled
      "CAN bus-off",                                   // kBusOff
      "CAN error-passive",                             // kErrorPassive
      "invalid joint feedback (NaN or out of range)",  // kInvalidFeedback
      "invalid obstacle data (NaN or out of range)",   // kInvalidObstacle
      "obstacle sensor silent",                        // kSensorSilent
      "cycle overrun",                                 // kCycleOverrun
      "IVPF step rejected its input",                  // kStepFailure
      "start-up timed out",                            // kStartupTimeout
      "joint outside its limits at start-up",          // kStartupLimits
      "operator stop",                                 // kOperatorStop
      "drive dropped to NMT pre-operational",          // kDrivePreOperational
      "drive dropped to NMT stopped",                  // kDriveNmtStopped
      "drive not remote (statusword bit 9 clear)",     // kDriveNotRemote
      "second master on the bus",                      // kSecondMaster
      "drive bring-up failed"};                        // kBringUpFailed
  return kNames.name(c);
}

bool refuses_start(FaultCause c) noexcept {
  return c == FaultCause::kStartupTimeout || c == FaultCause::kStartupLimits || c == FaultCause::kDriveFault ||
         c == FaultCause::kBringUpFailed;
}

ControlCycle::ControlCycle(const Config& cfg, const ivpf::Model& model, hal::JointBus& bus,
                           hal::ObstacleFeed& feed) noexcept
    : cfg_{cfg},
      model_{model},
      bus_{bus},
      feed_{feed},
      period_us_{static_cast<std::uint64_t>(std::llround(1e6 / cfg.rate_hz))} {
  in_.target = cfg.target;
  goal_.target = cfg.target;
  goal_.tolerance = cfg.tolerance;
  if (cfg.has_target) queue_.push(goal_);  // the configuration's target: the first goal (id 0)
}

void ControlCycle::start(std::uint64_t now_us) noexcept {
  state_ = State::kStartup;
  startup_since_us_ = now_us;
  stop_cycles_ = 0;
  consecutive_overruns_ = 0;
  missing_.fill(0);
  last_stamp_.fill(0);
  data_.reset();
  route_reset(now_us);
  plan_pending_ = false;
  bus_.request(hal::DriveRequest::kEnable, -1);
}

bool ControlCycle::request_recovery(std::uint64_t now_us) noexcept {
  if (state_ != State::kStopped && state_ != State::kStartFailed) return false;
  bus_.request(hal::DriveRequest::kFaultReset, -1);
  FaultEvent e;
  e.cycle = counters_.cycles;
  e.t_us = now_us;
  e.state_before = state_;
  e.recovery = true;
  events_.push(e);
  ++counters_.recoveries;
  start(now_us);
  return true;
}

void ControlCycle::refuse_start(std::uint64_t now_us, int joint) noexcept {
  if (state_ == State::kStartup) fault(now_us, FaultCause::kBringUpFailed, joint, 0);
}

void ControlCycle::operator_stop(std::uint64_t now_us) noexcept {
  if (state_ == State::kRunning || state_ == State::kStartup) fault(now_us, FaultCause::kOperatorStop, -1, 0);
}

// A list that arrives older than the stale bound: its tracks are stale from the start, which the
// sensor's declaration (sensor.latency_s, sensor.rate_hz) says should not happen. Counted, and
// reported at most once a second.
void ControlCycle::note_list_age(std::uint64_t now_us, std::uint64_t bound_us) noexcept {
  const std::uint64_t age = tracker_.last_list_age_us();
  counters_.max_list_age_us = std::max(counters_.max_list_age_us, age);
  if (age <= bound_us) return;
  ++counters_.late_lists;
  if (late_notice_us_ != 0 && now_us - late_notice_us_ < 1000000U) return;
  late_notice_us_ = now_us;
  FaultEvent e;
  e.cycle = counters_.cycles;
  e.t_us = now_us;
  e.late_list = true;
  e.detail = static_cast<std::uint32_t>(std::min<std::uint64_t>(age, 0xFFFFFFFFU));
  e.bound_us = static_cast<std::uint32_t>(std::min<std::uint64_t>(bound_us, 0xFFFFFFFFU));
  e.count = static_cast<std::uint32_t>(std::min<std::uint64_t>(counters_.late_lists, 0xFFFFFFFFU));
  e.state_before = state_;
  events_.push(e);
}

void ControlCycle::fault(std::uint64_t now_us, FaultCause c, int joint, std::uint32_t detail) noexcept {
  FaultEvent e;
  e.cycle = counters_.cycles;
  e.t_us = now_us;
  e.cause = c;
  e.joint = static_cast<std::int8_t>(joint);
  e.detail = detail;
  e.state_before = state_;
  last_fault_ = e;
  events_.push(e);
  ++counters_.faults;
  if (state_ == State::kStartup && refuses_start(c)) {
    state_ = State::kStartFailed;
    bus_.request(hal::DriveRequest::kQuickStop, -1);
    return;
  }
  state_ = State::kStopping;
  stop_cycles_ = 0;
  if (cfg_.watchdog.quick_stop_delay_cycles == 0) {
    bus_.request(hal::DriveRequest::kQuickStop, -1);
    state_ = State::kStopped;
  }
}

void ControlCycle::write_zero() noexcept {
  for (double& v : cmd_.velocity_rad_s) v = 0.0;
  bus_.write(cmd_);
}

bool ControlCycle::feedback_sane(int& bad) const noexcept {
  const double tol = cfg_.watchdog.joint_limit_tolerance;
  for (int j = 0; j < hal::kJoints; ++j) {
    const hal::JointFeedback& f = fb_.joints[static_cast<std::size_t>(j)];
    const kinematics::JointLimit& lim = model_.robot.limits[static_cast<std::size_t>(j)];
    bad = j;
    if (!std::isfinite(f.position_rad) || !std::isfinite(f.velocity_rad_s)) return false;
    if (std::abs(f.velocity_rad_s) > cfg_.watchdog.velocity_tolerance * lim.max_speed + 0.05) return false;
    if (!lim.continuous && (f.position_rad < lim.lower - tol || f.position_rad > lim.upper + tol)) return false;
    if (std::abs(f.position_rad) > 1000.0) return false;  // multi-turn beyond any plausible count
  }
  bad = -1;
  return true;
}

bool ControlCycle::check_drives(std::uint64_t now_us, const BusHealth& health) noexcept {
  if (health.bus_off) {
    fault(now_us, FaultCause::kBusOff, -1, 0);
    return false;
  }
  if (health.error_passive) {
    fault(now_us, FaultCause::kErrorPassive, -1, 0);
    return false;
  }
  for (int j = 0; j < hal::kJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const hal::JointFeedback& f = fb_.joints[k];
    if (f.state == hal::DriveState::kLost) {
      fault(now_us, lost_cause(f.link), j, 0);
      return false;
    }
    if (f.state == hal::DriveState::kFault || f.state == hal::DriveState::kFaultReactionActive) {
      fault(now_us, FaultCause::kDriveFault, j, f.last_emcy != 0 ? f.last_emcy : f.statusword);
      return false;
    }
    if (f.last_emcy != emcy_baseline_[k]) {
      fault(now_us, FaultCause::kEmcy, j, f.last_emcy);
      return false;
    }
    const bool new_sample = f.fresh && f.stamp_us != last_stamp_[k];
    last_stamp_[k] = f.stamp_us;
    missing_[k] = new_sample ? 0 : missing_[k] + 1;
    if (missing_[k] >= cfg_.watchdog.feedback_missing_cycles) {
      fault(now_us, FaultCause::kFeedbackMissing, j, static_cast<std::uint32_t>(missing_[k]));
      return false;
    }
    if (f.state != hal::DriveState::kOperationEnabled && f.state != hal::DriveState::kUnknown) {
      fault(now_us, FaultCause::kDriveNotEnabled, j, f.statusword);
      return false;
    }
  }
  int bad = -1;
  if (!feedback_sane(bad)) {
    fault(now_us, FaultCause::kInvalidFeedback, bad, 0);
    return false;
  }
  return true;
}

void ControlCycle::startup(std::uint64_t now_us) noexcept {
  write_zero();
  bool all_enabled = true;
  for (int j = 0; j < hal::kJoints; ++j) {
    const hal::JointFeedback& f = fb_.joints[static_cast<std::size_t>(j)];
    if (f.state == hal::DriveState::kFault && now_us - startup_since_us_ > kFaultGraceCycles * period_us_) {
      // A drive in Fault at start-up: refuse (after a recovery's fault reset had a few cycles).
      fault(now_us, FaultCause::kDriveFault, j, f.last_emcy != 0 ? f.last_emcy : f.statusword);
      return;
    }
    all_enabled = all_enabled && f.state == hal::DriveState::kOperationEnabled && f.fresh;
  }
  const bool sensor_ok = !cfg_.watchdog.require_sensor || tracker_.lists() > 0;
  if (all_enabled) {
    int bad = -1;
    if (!feedback_sane(bad)) {
      fault(now_us, FaultCause::kStartupLimits, bad, 0);
      return;
    }
  }
  if (all_enabled && sensor_ok) {
    state_ = State::kRunning;
    if (t0_us_ == 0) t0_us_ = now_us;
    for (int j = 0; j < hal::kJoints; ++j) {
      const auto k = static_cast<std::size_t>(j);
      emcy_baseline_[k] = fb_.joints[k].last_emcy;
      last_stamp_[k] = fb_.joints[k].stamp_us;
      missing_[k] = 0;
    }
    consecutive_overruns_ = 0;
    return;
  }
  if (now_us - startup_since_us_ > static_cast<std::uint64_t>(cfg_.watchdog.startup_timeout_s * 1e6)) {
    std::uint32_t not_enabled = 0;
    for (int j = 0; j < hal::kJoints; ++j) {
      const hal::JointFeedback& f = fb_.joints[static_cast<std::size_t>(j)];
      if (!(f.state == hal::DriveState::kOperationEnabled && f.fresh)) not_enabled |= 1U << j;
    }
    // detail: bit j = drive j not enabled, bit 8 = no sensor data
    fault(now_us, FaultCause::kStartupTimeout, -1, not_enabled | (sensor_ok ? 0U : 0x100U));
  }
}

void ControlCycle::run(std::uint64_t now_us) noexcept {
  // Sensor watchdog.
  // A list received after this cycle's SYNC time (frames collected within the cycle) has age 0.
  const std::uint64_t last_list = tracker_.last_list_us();
  const std::uint64_t silent_us = now_us > last_list ? now_us - last_list : 0;
  if (cfg_.watchdog.require_sensor && (last_list == 0 || silent_us > sensor_timeout_us_)) {
    fault(now_us, FaultCause::kSensorSilent, -1, static_cast<std::uint32_t>(silent_us / 1000U));
    write_zero();
    return;
  }
  for (int j = 0; j < hal::kJoints; ++j) in_.q[j] = fb_.joints[static_cast<std::size_t>(j)].position_rad;
  const int stale = tracker_.build(now_us, policy_, in_);
  if (stale > 0) ++counters_.stale_obstacle_cycles;
  record_.stale = static_cast<std::uint8_t>(stale);
  ivpf::append_cell_shapes(model_.cell, in_);  // the cell's fixed shapes after the tracks, static
  goals_before_step(now_us);
  ivpf::step(model_, data_, in_, out_);
  const kinematics::Quat tool(data_.kin.frames[kinematics::kToolFrame].rotation());
  tool_orientation_ = {tool.w(), tool.x(), tool.y(), tool.z()};
  record_.step_status = static_cast<std::uint8_t>(out_.status);
  if (out_.status == ivpf::StepStatus::kInvalidInput || out_.status == ivpf::StepStatus::kInvalidParameters) {
    fault(now_us, FaultCause::kStepFailure, -1, static_cast<std::uint32_t>(out_.status));
    write_zero();
    return;
  }
  if (out_.status == ivpf::StepStatus::kDistanceFailure) ++counters_.distance_failures;
  // The way round a stall: while a route is followed, its command is the nominal one.
  // Without a goal the field's command is zero: the arm holds where it is (the safety layer below
  // still keeps it clear of movers). With one, the goal's speed scale and the override apply.
  kinematics::JointVector nominal = kinematics::JointVector::Zero();
  if (phase_ != GoalPhase::kIdle) {
    nominal = out_.qdot;
    const double scale = goal_.speed_scale * speed_override_;
    if (!(scale > 0.0)) best_d0_us_ = now_us;  // held by the override: no stall
    record_.route = static_cast<std::uint8_t>(route_update(now_us, nominal));
    nominal *= scale;
  }
  // The safety layer: the nearest command that keeps every pair able to stop (docs/safety.md).
  kinematics::JointVector qdot = nominal;
  if (cfg_.safety.enabled) {
    kinematics::JointVector previous;
    for (int j = 0; j < hal::kJoints; ++j) previous[j] = cmd_.velocity_rad_s[static_cast<std::size_t>(j)];
    safety_result_ = safety_.filter(cfg_.safety, model_, data_, in_, nominal, previous, 1.0 / cfg_.rate_hz, qdot);
    record_.safety_constraints = static_cast<std::uint8_t>(safety_result_.pairs > 255 ? 255 : safety_result_.pairs);
    if (safety_result_.outcome != ivpf::safety::SafetyOutcome::kPassed) {
      const SafetyMark mark = safety_mark(safety_result_.outcome);
      record_.safety = static_cast<std::uint8_t>(kSafetyActive | mark.flag);
      if (mark.counter != nullptr) ++(counters_.*mark.counter);
    }
    if (record_.safety != 0) ++counters_.safety_active_cycles;
  } else {
    safety_result_ = ivpf::safety::SafetyResult{};
  }
  // The separation monitor, last line: scales what the layers above let through.
  const EnvelopeResult env = monitor_.evaluate(cfg_.envelope, data_, in_, out_, qdot);
  if (env.scale < 1.0) {
    ++counters_.envelope_limited_cycles;
    if (env.scale < counters_.min_envelope_scale) counters_.min_envelope_scale = env.scale;
  }
  for (int j = 0; j < hal::kJoints; ++j) {
    const double v = qdot[j] * env.scale;
    cmd_.velocity_rad_s[static_cast<std::size_t>(j)] = std::isfinite(v) ? v : 0.0;
    record_.qdot_ivpf[static_cast<std::size_t>(j)] = out_.qdot[j];
  }
  bus_.write(cmd_);
  record_.envelope_scale = env.scale;
  record_.envelope_margin_m = env.min_margin_m;
  record_.min_distance_m = out_.min_distance;
  record_.d0_m = out_.d0;
  record_.obstacles = static_cast<std::uint8_t>(in_.num_obstacles);
  goals_after_step(now_us);
}

const CycleRecord& ControlCycle::cycle(std::uint64_t now_us, const BusHealth& health) noexcept {
  record_ = CycleRecord{};
  record_.cycle = counters_.cycles;
  record_.t_us = now_us;
  ++counters_.cycles;
  policy_ = track_policy(cfg_);
  sensor_timeout_us_ = static_cast<std::uint64_t>(std::llround(sensor_timing(cfg_).timeout_s * 1e6));

  // Cycle overrun: this cycle started too long after the previous one.
  if (prev_now_us_ != 0 && now_us > prev_now_us_) {
    const std::uint64_t gap = now_us - prev_now_us_;
    if (gap > counters_.max_gap_us) counters_.max_gap_us = gap;
    const auto late = static_cast<double>(gap) > static_cast<double>(period_us_) * (1.0 + cfg_.watchdog.overrun_tolerance);
    if (late) {
      ++counters_.overruns;
      ++consecutive_overruns_;
    } else {
      consecutive_overruns_ = 0;
    }
    if (state_ == State::kRunning &&
        (consecutive_overruns_ >= cfg_.watchdog.overrun_fault_cycles ||
         static_cast<double>(gap) > static_cast<double>(period_us_) * cfg_.watchdog.overrun_max_gap_periods)) {
      fault(now_us, FaultCause::kCycleOverrun, -1, static_cast<std::uint32_t>(gap));
    }
  }
  prev_now_us_ = now_us;

  bus_.read(fb_);
  take_goal_commands(now_us);
  if (feed_.read(list_) || list_.stamp_us != 0) {
    const std::uint32_t lists_before = tracker_.lists();
    const ObstacleCheck oc = tracker_.update(list_, cfg_.watchdog, policy_);
    if (oc != ObstacleCheck::kOk && state_ == State::kRunning) {
      fault(now_us, FaultCause::kInvalidObstacle, -1, static_cast<std::uint32_t>(oc));
    }
    if (tracker_.lists() != lists_before) note_list_age(now_us, policy_.stale_us);
  }
  counters_.obstacle_lists = tracker_.lists();

  switch (state_) {
    case State::kStartup:
      startup(now_us);
      break;
    case State::kRunning:
      if (check_drives(now_us, health)) {
        ++counters_.running_cycles;
        run(now_us);
      } else {
        write_zero();
      }
      break;
    case State::kStopping:
    case State::kStopped:
    case State::kStartFailed:
      write_zero();
      break;
  }
  if (state_ == State::kStopping) {
    if (stop_cycles_ >= cfg_.watchdog.quick_stop_delay_cycles) {
      bus_.request(hal::DriveRequest::kQuickStop, -1);
      state_ = State::kStopped;
    }
    ++stop_cycles_;
  }
  if (state_ != State::kRunning) {
    for (double& v : record_.qdot_ivpf) v = 0.0;
  }
  record_.state = static_cast<std::uint8_t>(state_);
  record_.cause = static_cast<std::uint8_t>(last_fault_.cause);
  record_.t_s = t0_us_ != 0 && now_us >= t0_us_ ? static_cast<double>(now_us - t0_us_) * 1e-6 : 0.0;
  for (int j = 0; j < hal::kJoints; ++j) {
    const auto k = static_cast<std::size_t>(j);
    record_.q[k] = fb_.joints[k].position_rad;
    record_.v[k] = fb_.joints[k].velocity_rad_s;
    record_.qdot_cmd[k] = cmd_.velocity_rad_s[k];
  }
  publish_status();
  return record_;
}

}  // namespace firmware::cycle
