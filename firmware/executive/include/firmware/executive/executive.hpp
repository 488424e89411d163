#pragma once
// firmware::executive::Executive: the firmware's cyclic loop (docs/firmware.md, "The cycle").
// Every period: sleep to the absolute deadline, drain the bus, SYNC, collect the drives' TPDOs
// and the obstacle frames until the in-cycle deadline, ControlCycle::cycle, RPDOs; the record to
// the telemetry ring, the service watchdog, the operator's commands. Time comes only from the
// hal::MonotonicClock it is given (scene time: a hal::ScaledClock in a slowed-down run, a
// hal::ManualClock in the tests and the simulator), the bus only through its CyclePort, so the
// whole loop runs without CAN and without waiting. When to leave is data (ExitPolicy), consulted
// once per cycle. No heap and no exceptions in the loop; log lines go to the stream set by
// set_log (stderr by default).
#include <atomic>
#include <cstdint>
#include <cstdio>

#include "firmware/cycle/control_cycle.hpp"
#include "firmware/cycle/telemetry.hpp"
#include "firmware/executive/cycle_port.hpp"
#include "firmware/executive/exit_policy.hpp"
#include "firmware/executive/report.hpp"
#include "firmware/executive/service_link.hpp"
#include "hal/clock.hpp"

namespace firmware::executive {

// The operator's commands, set by the stdin reader and the signal thread, taken by the loop.
struct OperatorCommands {
  std::atomic<int> quit{0};
  std::atomic<int> recover{0};
  std::atomic<int> stop{0};
};

struct ExecutiveTiming {
  std::uint64_t period_us = 4000;   // of the executive's clock
  std::uint64_t collect_us = 2400;  // in-cycle deadline for the TPDOs, after the cycle's deadline or its later SYNC
};
// The configuration's timing: the period of rate_hz, the collect deadline at collect_fraction of it.
ExecutiveTiming executive_timing(const cycle::Config& cfg) noexcept;

class Executive {
 public:
  // Every reference must outlive the executive.
  Executive(const hal::MonotonicClock& clock, CyclePort& port, cycle::ControlCycle& cc, cycle::TelemetryRing& ring,
            Timing& timing, OperatorCommands& commands, ServiceLink& service, WatchdogSchedule& watchdog) noexcept
      : clock_{clock}, port_{port}, cc_{cc}, ring_{ring}, timing_{timing}, commands_{commands}, service_{service},
        watchdog_{watchdog} {}

  // Where the loop's own lines go (running, a refused start and why, a recover with nothing to
  // recover from); nullptr: nowhere.
  void set_log(std::FILE* log) noexcept { log_ = log; }
  // Starts the drives and the cycle, loops until `policy` (or a refused start, or the operator)
  // ends it, then leaves the drives in quick stop with zero velocity. Returns why it ended.
  ExitReason run(const ExitPolicy& policy, const ExecutiveTiming& timing) noexcept;
  // The first running cycle's time (0: none yet); read by the telemetry thread.
  [[nodiscard]] std::uint64_t t0_us() const noexcept { return t0_us_.load(); }

 private:
  void account(cycle::CycleRecord& rec, std::uint64_t due, std::uint64_t wake, std::uint64_t t_sync, bool complete,
               std::uint64_t t_fb, std::uint64_t t_step0, std::uint64_t t_step1, std::uint64_t t_cmd) noexcept;
  void announce(cycle::State st) noexcept;

  const hal::MonotonicClock& clock_;
  CyclePort& port_;
  cycle::ControlCycle& cc_;
  cycle::TelemetryRing& ring_;
  Timing& timing_;
  OperatorCommands& commands_;
  ServiceLink& service_;
  WatchdogSchedule& watchdog_;
  std::FILE* log_ = stderr;
  std::atomic<std::uint64_t> t0_us_{0};
  std::uint64_t prev_wake_ = 0;
  cycle::State announced_ = cycle::State::kStartup;
  bool ready_sent_ = false;
};

}  // namespace firmware::executive
