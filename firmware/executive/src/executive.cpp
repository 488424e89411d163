// The firmware's cyclic executive (firmware/executive/executive.hpp, docs/firmware.md "The cycle").
#include "firmware/executive/executive.hpp"

#include <cmath>

#include "firmware/executive/log.hpp"

namespace firmware::executive {

using cycle::CycleRecord;
using cycle::State;

ExecutiveTiming executive_timing(const cycle::Config& cfg) noexcept {
  ExecutiveTiming t;
  t.period_us = static_cast<std::uint64_t>(std::llround(1e6 / cfg.rate_hz));
  t.collect_us = static_cast<std::uint64_t>(cfg.collect_fraction * static_cast<double>(t.period_us));
  return t;
}

ExitReason Executive::run(const ExitPolicy& policy, const ExecutiveTiming& t) noexcept {
  ExitWatch watch{policy};
  const std::uint64_t started = clock_.now_us();
  port_.start(started);
  cc_.start(started);
  std::uint64_t due = clock_.now_us();
  ExitReason reason = ExitReason::kNone;
  while (reason == ExitReason::kNone) {
    due += t.period_us;
    clock_.sleep_until_us(due);
    const std::uint64_t wake = clock_.now_us();
    port_.drain(wake);
    const bool synced = port_.send_sync(wake);
    const std::uint64_t t_sync = clock_.now_us();
    bool complete = true;
    std::uint64_t t_fb = t_sync;
    if (synced) {
      // The drives' window runs from the SYNC this cycle sent: a late wake-up (measured: wake - due)
      // is the cycle's own lateness, which the overrun watchdog judges; it must not shorten the
      // drives' time to answer and be counted as their feedback missing.
      complete = port_.collect((t_sync > due ? t_sync : due) + t.collect_us);
      t_fb = port_.last_feedback_us();
    } else {
      port_.drain(t_sync);
    }
    if (commands_.recover.exchange(0) != 0 && !cc_.request_recovery(t_sync) && log_ != nullptr) {
      std::fprintf(log_, "ivpf-fw: recover: nothing to recover from (state %s)\n", to_string(cc_.state()));
    }
    if (commands_.stop.exchange(0) != 0) cc_.operator_stop(t_sync);
    const std::uint64_t t_step0 = clock_.now_us();
    CycleRecord rec = cc_.cycle(t_sync, port_.health());
    const std::uint64_t t_step1 = clock_.now_us();
    port_.send_commands(t_step1);
    const std::uint64_t t_cmd = clock_.now_us();
    account(rec, due, wake, t_sync, complete, t_fb, t_step0, t_step1, t_cmd);
    ring_.push(rec);
    // The service watchdog: one non-blocking datagram every half interval, from the cycle itself,
    // so a stuck executive (not a stuck logger) is what systemd kills and restarts.
    if (watchdog_.due(t_cmd)) service_.send("WATCHDOG=1", 10);
    // A drive the master could not bring up (none on the bus, an SDO abort): the start is refused
    // now, with the drive's error, rather than at the start-up timeout.
    if (cc_.state() == State::kStartup) {
      const int failed = port_.failed_bring_up();
      if (failed >= 0) cc_.refuse_start(t_sync, failed);
    }
    const State st = cc_.state();
    announce(st);
    ExitInputs in;
    in.now_us = t_sync;
    in.started_us = started;
    in.fault_us = cc_.last_fault().t_us;
    in.control_time_s = cc_.control_time_s();
    in.state = st;
    in.arrived = cc_.arrived();
    in.quit = commands_.quit.load() != 0;
    reason = watch.check(in);
  }
  if (reason == ExitReason::kStartFailed && log_ != nullptr) {
    std::fprintf(log_, "%sivpf-fw: refusing to start: %s (joint %d, detail 0x%X)\n", prio(Priority::kErr),
                 to_string(cc_.cause()), cc_.last_fault().joint + 1, cc_.last_fault().detail);
    port_.print_start_failure(log_);
  }
  service_.send("STOPPING=1\nSTATUS=leaving: drives to quick stop");
  port_.leave(clock_.now_us());
  return reason;
}

void Executive::account(CycleRecord& rec, std::uint64_t due, std::uint64_t wake, std::uint64_t t_sync, bool complete,
                        std::uint64_t t_fb, std::uint64_t t_step0, std::uint64_t t_step1, std::uint64_t t_cmd) noexcept {
  rec.wake_late_us = static_cast<std::int32_t>(static_cast<std::int64_t>(wake) - static_cast<std::int64_t>(due));
  rec.feedback_us = complete ? static_cast<std::int32_t>(t_fb > t_sync ? t_fb - t_sync : 0) : -1;
  rec.step_us = static_cast<std::int32_t>(t_step1 - t_step0);
  rec.sync_to_command_us = static_cast<std::int32_t>(t_cmd - t_sync);
  if (cc_.state() != State::kRunning) {
    prev_wake_ = 0;
    return;
  }
  if (t0_us_.load() == 0) t0_us_ = t_sync;
  if (prev_wake_ != 0) timing_.period.add(static_cast<std::int64_t>(wake - prev_wake_));
  timing_.wake_late.add(rec.wake_late_us);
  timing_.step.add(rec.step_us);
  timing_.sync_to_command.add(rec.sync_to_command_us);
  if (complete) {
    timing_.feedback.add(rec.feedback_us);
  } else {
    ++timing_.feedback_incomplete;
  }
  prev_wake_ = wake;
}

void Executive::announce(State st) noexcept {
  if (st == announced_) return;
  if (st == State::kRunning) {
    if (log_ != nullptr) {
      if (!ready_sent_) port_.print_start_report(log_);
      std::fprintf(log_, "%sivpf-fw: running: six drives in Operation enabled, feedback inside the limits, %d obstacle tracks\n",
                   prio(Priority::kNotice), cc_.tracks());
    }
    // Once (the first time): the service is up. After a recovery only the status changes.
    service_.send(ready_sent_ ? "STATUS=running" : "READY=1\nSTATUS=running");
    ready_sent_ = true;
  }
  announced_ = st;
}

}  // namespace firmware::executive
