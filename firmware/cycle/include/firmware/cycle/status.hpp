#pragma once
// What the cycle shows of itself to an operator's thread (the command socket's `status`,
// docs/operate.md): a fixed-size snapshot written at the end of every cycle into a lock-free
// triple buffer, read by one other thread whenever it likes. The writer never waits and never
// allocates; the reader always gets the newest complete snapshot.
#include <array>
#include <atomic>
#include <cstdint>

#include "firmware/cycle/goal_queue.hpp"
#include "hal/joint_bus.hpp"
#include "hal/obstacle_feed.hpp"

namespace firmware::cycle {

struct CycleStatus {
  std::uint64_t cycle = 0;
  std::uint64_t t_us = 0;
  std::uint8_t state = 0;              // firmware::cycle::State
  std::uint8_t cause = 0;              // FaultCause of the latched fault
  std::array<double, hal::kJoints> q{};
  std::array<double, 3> tool_position{};
  std::array<double, 4> tool_orientation{1.0, 0.0, 0.0, 0.0};  // w, x, y, z
  Goal goal{};                         // the current (or last) goal
  GoalPhase phase = GoalPhase::kIdle;
  int queued = 0;
  double speed_override = 1.0;
  double d0_m = 0.0;
  double min_distance_m = 0.0;         // to the closest obstacle (inf: none)
  int closest_obstacle = -1;           // its sensor id (-1: none)
  std::uint8_t safety = 0;             // bits of SafetyFlag this cycle
  std::uint8_t route = 0;              // ivpf::route::FollowStatus
  double envelope_scale = 1.0;
  std::uint32_t goal_commands = 0;     // taken from the ring so far
  hal::ObstacleList obstacles{};       // the sensor's last list (what goals are checked against)
};

// One writer, one reader, three slots: the writer fills back(), publish() swaps it with the
// middle slot; read() takes the middle slot when it is newer than the reader's.
template <typename T>
class LatestValue {
 public:
  T& back() noexcept { return slots_[back_]; }
  void publish() noexcept {
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }
  // The newest published value into `out`; false before the first publish.
  bool read(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0U) {
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
      seen_ = true;
    }
    if (!seen_) return false;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr unsigned kIndex = 3U;
  static constexpr unsigned kFresh = 4U;
  std::array<T, 3> slots_{};
  std::atomic<unsigned> middle_{1U};
  unsigned back_ = 0;
  unsigned front_ = 2;
  bool seen_ = false;
};

}  // namespace firmware::cycle
