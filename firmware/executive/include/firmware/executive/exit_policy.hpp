#pragma once
// When the executive's loop ends, as data: the policy (set at start-up from the configuration and
// the flags), what it looks at once per cycle, and ivpf-fw's exit status for how it ended. Times
// are scene seconds of the executive's clock. No heap, no exceptions.
#include <cstdint>

#include "firmware/cycle/control_cycle.hpp"

namespace firmware::executive {

// When the loop ends besides a refused start (always) and the operator's quit (always).
struct ExitPolicy {
  double duration_s = 0.0;           // > 0: after this much control time (since the first running cycle)
  double startup_limit_s = 0.0;      // > 0: still in start-up this long after the start
  double settle_s = 0.0;             // with on_arrival: this long after the target was reached
  double fault_stop_linger_s = -1.0; // >= 0: this long after a latched fault stop (unattended runs);
                                     // < 0: a stop waits for the operator's recover or quit
  bool on_arrival = false;
};

enum class ExitReason : std::uint8_t {
  kNone = 0,      // go on
  kStartFailed,   // the cycle refused to start
  kOperatorQuit,  // quit on stdin, SIGTERM or SIGINT
  kDuration,      // ExitPolicy::duration_s of control
  kStartupLimit,  // ExitPolicy::startup_limit_s in start-up
  kArrived,       // arrived and settled
  kFaultStop,     // ExitPolicy::fault_stop_linger_s after a latched stop
};
const char* to_string(ExitReason r) noexcept;

// What the policy looks at, once per cycle.
struct ExitInputs {
  std::uint64_t now_us = 0;         // this cycle's SYNC time
  std::uint64_t started_us = 0;     // when the executive started the drives
  std::uint64_t fault_us = 0;       // the last fault's time
  double control_time_s = 0.0;      // ControlCycle::control_time_s
  cycle::State state = cycle::State::kStartup;
  bool arrived = false;
  bool quit = false;                // the operator asked to leave
};

// The exit policy with its one piece of memory (when the arrival was first seen).
class ExitWatch {
 public:
  explicit ExitWatch(const ExitPolicy& p) noexcept : policy_{p} {}
  ExitReason check(const ExitInputs& in) noexcept;

 private:
  ExitPolicy policy_;
  std::uint64_t arrived_at_us_ = 0;
};

// ivpf-fw's exit status for how the loop ended and the state the cycle was left in:
// 1 refused to start, 3 a latched fault stop, else 0.
int exit_status(ExitReason r, cycle::State s) noexcept;

}  // namespace firmware::executive
