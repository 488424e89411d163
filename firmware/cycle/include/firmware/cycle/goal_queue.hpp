#pragma once
// The cycle's goals (docs/operate.md): what the arm is sent to after start-up. A fixed-size
// queue of goals owned by the control cycle, the commands that change it (handed in through a
// lock-free ring by one producer: ivpf-fw's command thread, the simulator between cycles) and
// the events it reports (arrival, stall, abandonment, a silent stream). Fixed size, no heap.
#include <array>
#include <cstdint>

#include "ivpf/fields.hpp"

namespace firmware::cycle {

inline constexpr int kGoalQueueCapacity = 32;

// One goal: a pose, its tolerance, how long to stay once there, how fast to go.
struct Goal {
  std::uint32_t id = 0;         // the sender's (0: none given)
  ivpf::Target target;          // position, optional orientation (unit)
  double tolerance = 0.01;      // [m] arrived when d0 < tolerance
  double dwell_s = 0.0;         // stay this long after the arrival before the next goal
  double speed_scale = 1.0;     // (0, 1]: the nominal command's scale while this goal is followed
  double timeout_s = 0.0;       // > 0: abandoned when not arrived this long after it started
  bool moving = false;          // a moving goal on its way (kMove): its arrival is not judged yet
};

// The queue itself: a ring of kGoalQueueCapacity goals, single-threaded (the cycle's).
class GoalQueue {
 public:
  bool push(const Goal& g) noexcept {
    if (count_ == kGoalQueueCapacity) return false;
    goals_[static_cast<std::size_t>((head_ + count_) % kGoalQueueCapacity)] = g;
    ++count_;
    return true;
  }
  bool pop(Goal& out) noexcept {
    if (count_ == 0) return false;
    out = goals_[static_cast<std::size_t>(head_)];
    head_ = (head_ + 1) % kGoalQueueCapacity;
    --count_;
    return true;
  }
  void clear() noexcept { head_ = count_ = 0; }
  [[nodiscard]] int size() const noexcept { return count_; }
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }
  [[nodiscard]] int free() const noexcept { return kGoalQueueCapacity - count_; }

 private:
  std::array<Goal, kGoalQueueCapacity> goals_{};
  int head_ = 0;
  int count_ = 0;
};

// What a command does to the goals. Every command is checked before it is handed in (the
// checks of ivpf/world/goal_check.hpp); the cycle applies it as it comes.
enum class GoalCommandKind : std::uint8_t {
  kQueue = 0,  // append the goal (a full queue refuses it: reported kRefused)
  kGoto,       // the current goal and the queue abandoned (kReplaced), this goal now
  kStream,     // the streamed goal: replaces the current one; a later kStream updates it
  kCancel,     // the current goal and the queue abandoned (kCancelled); the arm holds
  kSpeed,      // the speed override `value` in [0, 1] (scales every goal's command)
  kMove,       // the current goal (the same id) moved: its new pose and `moving` flag; a moving
               // goal of a task (the simulator's waypoints). Another id: ignored
};

struct GoalCommand {
  GoalCommandKind kind = GoalCommandKind::kQueue;
  Goal goal;
  double value = 0.0;  // kSpeed: the override; kStream: the stream's timeout [s]
};

// Why a goal ended without its arrival.
enum class AbandonReason : std::uint8_t {
  kNone = 0,
  kReplaced,   // a goto or a stream took its place
  kCancelled,  // cancel
  kStopped,    // the arm stopped (a fault, an operator stop)
  kTimeout,    // its timeout_s passed
  kRefused,    // never taken: the queue was full
};
const char* to_string(AbandonReason r) noexcept;

enum class GoalEventKind : std::uint8_t {
  kStarted = 0,    // the cycle follows this goal now
  kArrived,        // d0 < tolerance
  kDone,           // arrived and dwelled: the next goal follows
  kStalled,        // no progress for the route's stall time: a way round is asked for
  kAbandoned,      // ended without arriving (reason)
  kStreamTimeout,  // the stream went silent for its timeout: the arm holds
  kIdle,           // no goal left: the arm holds
};
const char* to_string(GoalEventKind k) noexcept;

struct GoalEvent {
  std::uint64_t cycle = 0;
  std::uint64_t t_us = 0;
  GoalEventKind kind = GoalEventKind::kStarted;
  AbandonReason reason = AbandonReason::kNone;
  std::uint32_t goal = 0;   // the goal's id
  double d0_m = 0.0;        // the tool's distance to the goal then
};

// What the cycle does with its goal now.
enum class GoalPhase : std::uint8_t {
  kIdle = 0,   // no goal: the field's command is zero, the safety layer still acts
  kMoving,     // towards the current goal
  kDwelling,   // arrived, staying dwell_s
  kHolding,    // the last goal arrived and the queue is empty: the field holds it
  kStreaming,  // following a streamed goal
};
const char* to_string(GoalPhase p) noexcept;

}  // namespace firmware::cycle
