#pragma once
// firmware::cycle::ControlCycle: the firmware's cycle logic over the hal interfaces. Time comes
// in as an argument (the cycle's SYNC time, in the executive's clock: scene time), so every
// watchdog and fault reaction is tested with hal's in-memory bus and feed without sleeping. One
// call per cycle: read feedback and obstacles, run the watchdogs, build the step input (tracks
// extrapolated), ivpf::step (the field), the safety layer (ivpf::safety::SafetyFilter), the separation
// monitor, write the command. No heap, no exceptions, no I/O (docs/firmware.md). The goals come
// from a fixed-size queue (goal_queue.hpp): the configuration's target is its first goal, later
// ones are handed in through submit() (docs/operate.md).
#include <array>
#include <cstdint>

#include "firmware/cycle/config.hpp"
#include "firmware/cycle/goal_queue.hpp"
#include "firmware/cycle/obstacle_tracker.hpp"
#include "firmware/cycle/safety_envelope.hpp"
#include "firmware/cycle/status.hpp"
#include "firmware/cycle/telemetry.hpp"
#include "hal/joint_bus.hpp"
#include "hal/obstacle_feed.hpp"
#include "ivpf/controller.hpp"
#include "ivpf/route/route.hpp"

namespace firmware::cycle {

enum class State : std::uint8_t {
  kStartup = 0,   // waiting for six drives in Operation enabled, sane feedback, the sensor
  kRunning,       // the IVPF commands the arm
  kStopping,      // fault latched: zero velocity, quick stop after quick_stop_delay_cycles
  kStopped,       // quick stop requested; stays here until request_recovery()
  kStartFailed,   // refused to start (timeout, joint outside its limits, drive in Fault)
};
const char* to_string(State s) noexcept;

enum class FaultCause : std::uint8_t {
  kNone = 0,
  kFeedbackMissing,   // a drive's feedback missing for feedback_missing_cycles
  kHeartbeatLost,     // the master's heartbeat consumer timed out (DriveState::kLost)
  kEmcy,              // a drive sent an EMCY
  kDriveFault,        // a drive is in Fault / Fault reaction active
  kDriveNotEnabled,   // a drive left Operation enabled on its own
  kBusOff,
  kErrorPassive,
  kInvalidFeedback,   // NaN or out-of-range joint position / velocity
  kInvalidObstacle,   // NaN or out-of-range obstacle data
  kSensorSilent,      // no obstacle list for sensor_timeout_s
  kCycleOverrun,
  kStepFailure,       // the IVPF step rejected its input
  kStartupTimeout,
  kStartupLimits,     // a joint outside its limits at start-up
  kOperatorStop,
  kDrivePreOperational,  // a drive's heartbeat says NMT pre-operational (DriveState::kLost)
  kDriveNmtStopped,      // a drive's heartbeat says NMT stopped
  kDriveNotRemote,       // a drive's statusword bit 9 is clear: it ignores the bus
  kSecondMaster,         // another master on the bus (every joint lost)
  kBringUpFailed,        // the bus master could not bring a drive up (refuse_start)
};
const char* to_string(FaultCause c) noexcept;
// The causes that, in start-up, refuse the start (state start-failed, exit 1) instead of a stop.
bool refuses_start(FaultCause c) noexcept;

// Bus conditions the executive learns from the CAN controller (error frames).
struct BusHealth {
  bool bus_off = false;
  bool error_passive = false;
};

struct FaultEvent {
  std::uint64_t cycle = 0;
  std::uint64_t t_us = 0;
  FaultCause cause = FaultCause::kNone;
  std::int8_t joint = -1;       // 0..5, or -1
  std::uint32_t detail = 0;     // EMCY code, gap in us, statusword, obstacle id, ...
  State state_before = State::kStartup;
  bool recovery = false;        // true: this event records an operator recovery, not a fault
  // true: a report, not a fault: an obstacle list arrived older than the stale bound (detail its
  // age, bound_us the bound, count the late lists so far); at most one a second.
  bool late_list = false;
  std::uint32_t bound_us = 0;
  std::uint32_t count = 0;
};

struct CycleCounters {
  std::uint64_t cycles = 0;
  std::uint64_t running_cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t stale_obstacle_cycles = 0;   // cycles with at least one stale track
  std::uint64_t late_lists = 0;              // obstacle lists older than the stale bound on arrival
  std::uint64_t max_list_age_us = 0;         // the oldest list on arrival (capture to arrival)
  std::uint64_t safety_active_cycles = 0;    // cycles the safety layer changed the field's command
  std::uint64_t safety_relaxed_cycles = 0;   // ... solved without the acceleration limits
  std::uint64_t safety_evade_cycles = 0;     // ... movers faster than the arm: retreat, static rows kept
  std::uint64_t safety_stop_cycles = 0;      // ... found no safe command: controlled stop
  std::uint64_t safety_solver_failures = 0;  // ... the QP failed: controlled stop
  std::uint64_t envelope_limited_cycles = 0; // cycles the separation monitor scaled down
  double min_envelope_scale = 1.0;
  std::uint64_t distance_failures = 0;       // steps reporting kDistanceFailure
  std::uint64_t obstacle_lists = 0;
  std::uint32_t faults = 0;
  std::uint32_t recoveries = 0;
  std::uint64_t max_gap_us = 0;
  // The way round (docs/route.md).
  std::uint32_t route_requests = 0;   // stalls handed to the planner
  std::uint32_t routes_found = 0;     // routes started
  std::uint32_t routes_failed = 0;    // the planner found none (or answered too late)
  std::uint32_t routes_finished = 0;  // followed to their end
  std::uint32_t routes_abandoned = 0; // pushed off (moving obstacles, the safety layer)
  std::uint64_t route_cycles = 0;     // cycles a route, not the field, gave the nominal command
  // The goals (docs/operate.md).
  std::uint32_t goal_commands = 0;    // commands taken from the ring
  std::uint32_t goals_started = 0;
  std::uint32_t goals_arrived = 0;
  std::uint32_t goals_abandoned = 0;  // replaced, cancelled, timed out, refused (queue full)
  std::uint32_t goal_stalls = 0;      // stalls reported (each asks the planner for a way round)
  std::uint32_t stream_timeouts = 0;
};

class ControlCycle {
 public:
  // `model` must come from ivpf::make_model; the references must outlive this object.
  ControlCycle(const Config& cfg, const ivpf::Model& model, hal::JointBus& bus, hal::ObstacleFeed& feed) noexcept;

  // Starts (or restarts) the start-up: requests Operation enabled on every drive.
  void start(std::uint64_t now_us) noexcept;
  // One control cycle at now_us. The returned record stays valid until the next call.
  const CycleRecord& cycle(std::uint64_t now_us, const BusHealth& health = {}) noexcept;
  // The explicit recovery: from kStopped (or kStartFailed) back to start-up, with a fault reset
  // and an enable request to every drive. Returns false in any other state.
  bool request_recovery(std::uint64_t now_us) noexcept;
  // In start-up: the bus master could not bring `joint` up (no boot-up, an SDO abort): the start
  // is refused (kStartFailed, cause kBringUpFailed). Nothing in any other state.
  void refuse_start(std::uint64_t now_us, int joint) noexcept;
  // Operator stop: the same controlled stop as a fault.
  void operator_stop(std::uint64_t now_us) noexcept;

  [[nodiscard]] State state() const noexcept { return state_; }
  [[nodiscard]] FaultCause cause() const noexcept { return last_fault_.cause; }
  [[nodiscard]] const FaultEvent& last_fault() const noexcept { return last_fault_; }
  // The obstacle tracks the cycle holds now (every id the sensor has sent, docs/firmware.md).
  [[nodiscard]] int tracks() const noexcept { return tracker_.tracks(); }
  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const CycleRecord& record() const noexcept { return record_; }
  [[nodiscard]] const ivpf::StepOutput& step_output() const noexcept { return out_; }
  [[nodiscard]] const ivpf::safety::SafetyResult& safety_result() const noexcept { return safety_result_; }
  // True from the cycle in which a goal arrived with no goal queued behind it (the task's end; a
  // single target: its arrival).
  [[nodiscard]] bool arrived() const noexcept { return arrived_; }
  [[nodiscard]] double arrival_time_s() const noexcept { return arrival_s_; }
  [[nodiscard]] double control_time_s() const noexcept { return record_.t_s; }
  [[nodiscard]] std::uint64_t period_us() const noexcept { return period_us_; }
  // The planner's side of the way round (another thread, or the simulator between cycles): a
  // stall's request, and the answer (a Route with count 0: none found). Both lock-free SPSC.
  bool pop_plan_request(ivpf::route::PlanRequest& r) noexcept { return plan_requests_.pop(r); }
  bool deliver_route(const ivpf::route::Route& r) noexcept { return routes_.push(r); }
  [[nodiscard]] bool following_route() const noexcept { return follower_.active(); }
  [[nodiscard]] const ivpf::route::RouteFollower& follower() const noexcept { return follower_; }
  // Events (faults, recoveries) for the logger, drained off the hot path.
  bool pop_event(FaultEvent& e) noexcept { return events_.pop(e); }

  // The goals (docs/operate.md). One producer (a command thread, or the simulator between
  // cycles) hands in checked commands; the cycle applies them at its start, in order. False: the
  // ring is full (nothing taken; the sender says so).
  bool submit(const GoalCommand& c) noexcept { return goal_commands_.push(c); }
  // Commands handed in and not yet taken (at most kGoalCommandRing; the producer's view).
  [[nodiscard]] std::size_t pending_goal_commands() const noexcept { return goal_commands_.size(); }
  static constexpr std::size_t kGoalCommandRing = 64;
  // Goal events (arrival, stall, abandonment, ...) for one consumer, off the hot path; a full
  // ring drops the newest (counted).
  bool pop_goal_event(GoalEvent& e) noexcept { return goal_events_.pop(e); }
  [[nodiscard]] std::uint64_t goal_events_dropped() const noexcept { return goal_events_.dropped(); }
  [[nodiscard]] GoalPhase goal_phase() const noexcept { return phase_; }
  [[nodiscard]] const Goal& goal() const noexcept { return goal_; }  // current (or last) goal
  [[nodiscard]] int queued() const noexcept { return queue_.size(); }
  [[nodiscard]] double speed_override() const noexcept { return speed_override_; }
  // The newest snapshot of the cycle for one reader thread (status.hpp); false before the first
  // cycle.
  bool read_status(CycleStatus& out) noexcept { return status_.read(out); }

 private:
  void fault(std::uint64_t now_us, FaultCause c, int joint, std::uint32_t detail) noexcept;
  void note_list_age(std::uint64_t now_us, std::uint64_t bound_us) noexcept;
  bool check_drives(std::uint64_t now_us, const BusHealth& health) noexcept;  // false: fault raised
  bool feedback_sane(int& bad_joint) const noexcept;
  void write_zero() noexcept;
  void startup(std::uint64_t now_us) noexcept;
  void run(std::uint64_t now_us) noexcept;
  ivpf::route::FollowStatus route_update(std::uint64_t now_us, kinematics::JointVector& nominal) noexcept;
  void route_reset(std::uint64_t now_us) noexcept;
  // The goals (control_cycle_goals.cpp).
  void take_goal_commands(std::uint64_t now_us) noexcept;
  void goals_before_step(std::uint64_t now_us) noexcept;
  void goals_after_step(std::uint64_t now_us) noexcept;
  void start_goal(std::uint64_t now_us, const Goal& g, GoalPhase phase) noexcept;
  void finish_goal(std::uint64_t now_us) noexcept;
  void abandon_goals(std::uint64_t now_us, AbandonReason why) noexcept;
  void publish_status() noexcept;
  void goal_event(std::uint64_t now_us, GoalEventKind kind, std::uint32_t id,
                  AbandonReason why = AbandonReason::kNone) noexcept;
  [[nodiscard]] double goal_tolerance() const noexcept { return goal_.tolerance; }

  // Ordered by size and alignment (clang-analyzer's optimal order: no excess padding).
  ivpf::route::Route reply_{};
  // The way round (route follower).
  ivpf::route::RouteFollower follower_;
  ivpf::StepOutput out_;
  SpscRing<ivpf::route::Route, 2> routes_;
  ivpf::StepInput in_;
  ivpf::route::PlanRequest request_{};
  SpscRing<ivpf::route::PlanRequest, 2> plan_requests_;
  ivpf::Data data_;
  ivpf::safety::SafetyFilter safety_;
  const Config& cfg_;
  const ivpf::Model& model_;
  hal::JointBus& bus_;
  hal::ObstacleFeed& feed_;
  std::uint64_t period_us_;
  std::uint64_t startup_since_us_ = 0;
  std::uint64_t t0_us_ = 0;        // control start (first running cycle)
  std::uint64_t prev_now_us_ = 0;
  double arrival_s_ = -1.0;
  std::uint64_t plan_sent_us_ = 0;
  std::uint64_t retry_at_us_ = 0;
  double best_d0_ = 0.0;
  std::uint64_t best_d0_us_ = 0;  // 0: no reference yet
  ivpf::safety::SafetyResult safety_result_{};
  FaultEvent last_fault_{};
  std::array<std::uint64_t, hal::kJoints> last_stamp_{};
  hal::JointCommand cmd_{};
  CycleCounters counters_{};
  hal::JointBusFeedback fb_{};
  CycleRecord record_{};
  SpscRing<FaultEvent, 32> events_;
  hal::ObstacleList list_{};
  ObstacleTracker tracker_;
  std::uint64_t late_notice_us_ = 0;  // the last late-list report (0: none yet)
  // The tracker's policy and the sensor timeout, from the configuration once per cycle.
  TrackPolicy policy_{};
  std::uint64_t sensor_timeout_us_ = 250000;
  int consecutive_overruns_ = 0;
  int stop_cycles_ = 0;
  std::uint32_t request_id_ = 0;
  std::array<int, hal::kJoints> missing_{};
  std::array<std::uint16_t, hal::kJoints> emcy_baseline_{};
  State state_ = State::kStartup;
  bool arrived_ = false;
  SeparationMonitor monitor_;
  bool plan_pending_ = false;
  // The goals.
  GoalPhase phase_ = GoalPhase::kIdle;
  GoalQueue queue_;
  Goal goal_{};
  GoalCommand command_{};
  SpscRing<GoalCommand, kGoalCommandRing> goal_commands_;
  SpscRing<GoalEvent, 128> goal_events_;
  LatestValue<CycleStatus> status_;
  std::array<double, 4> tool_orientation_{1.0, 0.0, 0.0, 0.0};  // w, x, y, z of the last step's tool
  double speed_override_ = 1.0;
  std::uint64_t goal_since_us_ = 0;
  std::uint64_t dwell_until_us_ = 0;
  std::uint64_t stream_deadline_us_ = 0;
};

}  // namespace firmware::cycle
