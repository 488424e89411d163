#pragma once
// firmware::Executive: ivpf-fw's cyclic loop (docs/firmware.md, "The cycle"). Every period: sleep
// to the absolute deadline, drain the bus, SYNC, collect the drives' TPDOs and the obstacle
// frames until the in-cycle deadline, ControlCycle::cycle, RPDOs; the record to the telemetry
// ring, the service watchdog, the operator's commands. Time comes only from the
// hal::MonotonicClock it is given (scene time: a hal::ScaledClock in a slowed-down simulation),
// so with a hal::ManualClock and an in-memory port the whole loop runs in a test without waiting.
// When to leave is data (ExitPolicy), consulted once per cycle. No heap in the loop.
#include <atomic>
#include <cstdint>
#include <cstdio>

#include "firmware/control_cycle.hpp"
#include "firmware/report.hpp"
#include "firmware/service.hpp"
#include "firmware/telemetry.hpp"
#include "hal/clock.hpp"

namespace firmware {

// When the loop ends besides a refused start (always) and the operator's quit (always). Scene
// seconds (the executive's clock). Set at start-up from the configuration and the flags.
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
  State state = State::kStartup;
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
int exit_status(ExitReason r, State s) noexcept;

// The operator's commands, set by the stdin reader and the signal thread, taken by the loop.
struct OperatorCommands {
  std::atomic<int> quit{0};
  std::atomic<int> recover{0};
  std::atomic<int> stop{0};
};

// The executive's view of the bus: the CiA 402 master's phases in the cycle's order
// (can::SocketBus in ivpf-fw), each at the time given.
class CyclePort {
 public:
  virtual ~CyclePort() = default;
  virtual void start(std::uint64_t now_us) noexcept = 0;  // every drive's bring-up begins
  virtual void drain(std::uint64_t now_us) noexcept = 0;
  virtual bool send_sync(std::uint64_t now_us) noexcept = 0;  // true: SYNC sent (a drive runs)
  // Frames until every running drive answered the SYNC (true) or deadline_us (false).
  virtual bool collect(std::uint64_t deadline_us) noexcept = 0;
  [[nodiscard]] virtual std::uint64_t last_feedback_us() const noexcept = 0;
  virtual void send_commands(std::uint64_t now_us) noexcept = 0;
  [[nodiscard]] virtual BusHealth health() const noexcept = 0;
  // The first joint whose bring-up failed (no boot-up, an SDO abort, ...), or -1.
  [[nodiscard]] virtual int failed_bring_up() const noexcept = 0;
  // Leaving: zero velocity and quick stop to every drive, sent at once.
  virtual void leave(std::uint64_t now_us) noexcept = 0;
  // After a refused start: one line per drive that is not running, and why.
  virtual void print_start_failure(std::FILE* out) const = 0;
  // On exit: the bus's counters (frames, errors, per drive).
  virtual void print_counters(std::FILE* out) const = 0;
};

struct ExecutiveTiming {
  std::uint64_t period_us = 4000;   // of the executive's clock
  std::uint64_t collect_us = 2400;  // in-cycle deadline for the TPDOs, after the cycle's deadline
};

class Executive {
 public:
  // Every reference must outlive the executive.
  Executive(const hal::MonotonicClock& clock, CyclePort& port, ControlCycle& cc, TelemetryRing& ring, Timing& timing,
            OperatorCommands& commands, Notifier& notifier, WatchdogSchedule& watchdog) noexcept
      : clock_{clock}, port_{port}, cc_{cc}, ring_{ring}, timing_{timing}, commands_{commands}, notifier_{notifier},
        watchdog_{watchdog} {}

  // Starts the drives and the cycle, loops until `policy` (or a refused start, or the operator)
  // ends it, then leaves the drives in quick stop with zero velocity. Returns why it ended.
  ExitReason run(const ExitPolicy& policy, const ExecutiveTiming& timing) noexcept;
  // The first running cycle's time (0: none yet); read by the telemetry thread.
  [[nodiscard]] std::uint64_t t0_us() const noexcept { return t0_us_.load(); }

 private:
  void account(CycleRecord& rec, std::uint64_t due, std::uint64_t wake, std::uint64_t t_sync, bool complete,
               std::uint64_t t_fb, std::uint64_t t_step0, std::uint64_t t_step1, std::uint64_t t_cmd) noexcept;
  void announce(State st) noexcept;

  const hal::MonotonicClock& clock_;
  CyclePort& port_;
  ControlCycle& cc_;
  TelemetryRing& ring_;
  Timing& timing_;
  OperatorCommands& commands_;
  Notifier& notifier_;
  WatchdogSchedule& watchdog_;
  std::atomic<std::uint64_t> t0_us_{0};
  std::uint64_t prev_wake_ = 0;
  State announced_ = State::kStartup;
  bool ready_sent_ = false;
};

}  // namespace firmware
