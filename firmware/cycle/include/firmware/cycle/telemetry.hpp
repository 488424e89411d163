#pragma once
// Telemetry: a fixed-size record per control cycle, a single-producer single-consumer ring that
// the cycle pushes into without blocking or allocating (full: the record is dropped and counted),
// and the CSV writer that drains it off the hot path.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "hal/joint_bus.hpp"

namespace firmware::cycle {

// Bits of CycleRecord::safety (docs/safety.md).
enum SafetyFlag : std::uint8_t {
  kSafetyActive = 1U << 0,        // the safety layer changed the field's command
  kSafetyAccelRelaxed = 1U << 1,  // no command met the acceleration limits: solved without them
  kSafetyStop = 1U << 2,          // no safe command existed: controlled stop at the braking limit
  kSafetySolverFailure = 1U << 3, // the QP solver failed (iterations, bad input): controlled stop
  kSafetyEvade = 1U << 4,         // movers faster than the arm: retreat at the speed limits
};

struct CycleRecord {
  std::uint64_t cycle = 0;
  std::uint64_t t_us = 0;          // cycle start (the deadline it woke for), monotonic
  double t_s = 0.0;                // since the control started (0 until then)
  std::uint8_t state = 0;          // firmware::State
  std::uint8_t cause = 0;          // firmware::FaultCause of the latched fault (0: none)
  std::array<double, hal::kJoints> q{};
  std::array<double, hal::kJoints> v{};          // feedback velocity
  std::array<double, hal::kJoints> qdot_ivpf{};  // the potential field's command
  std::array<double, hal::kJoints> qdot_cmd{};   // after the envelope / the stop
  double envelope_scale = 1.0;
  double envelope_margin_m = 0.0;
  double min_distance_m = 0.0;
  double d0_m = 0.0;
  std::uint8_t obstacles = 0;
  std::uint8_t stale = 0;
  std::uint8_t step_status = 0;
  std::uint8_t safety = 0;             // bits of SafetyFlag: what the safety layer did
  std::uint8_t safety_constraints = 0; // link-obstacle pairs the safety layer constrained
  std::uint8_t route = 0;              // ivpf::route::FollowStatus: 1 while a route (not the field) commands
  // Timing, filled by the executive (0 in unit tests).
  std::int32_t wake_late_us = 0;       // actual wake-up minus the deadline
  std::int32_t feedback_us = 0;        // SYNC to the last TPDO of this cycle (-1: not all came)
  std::int32_t step_us = 0;            // duration of ControlCycle::cycle
  std::int32_t sync_to_command_us = 0; // SYNC to the last RPDO sent
};

// Lock-free SPSC ring of N (a power of two) records.
template <typename T, std::size_t N>
class SpscRing {
  static_assert((N & (N - 1)) == 0, "N must be a power of two");

 public:
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    const std::size_t t = tail_.load(std::memory_order_acquire);
    if (h - t >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    buf_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    const std::size_t h = head_.load(std::memory_order_acquire);
    if (t == h) return false;
    out = buf_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }

 private:
  std::array<T, N> buf_{};
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

inline constexpr std::size_t kTelemetryRing = 4096;  // 16 s at 250 Hz
using TelemetryRing = SpscRing<CycleRecord, kTelemetryRing>;

// CSV: header and one line per record.
void write_csv_header(std::FILE* f) noexcept;
void write_csv_record(std::FILE* f, const CycleRecord& r) noexcept;

}  // namespace firmware::cycle
