// firmware::executive::Executive and its exit policy, on a hal::ManualClock (sleeping is jumping to the
// deadline) and a port over hal's in-memory bus and feed: the loop, its absolute deadlines, the
// refused start of a bus without drives, and every exit rule, without CAN and without waiting.
#include <cstdio>
#include <memory>

#include "alloc_counter.hpp"
#include "firmware/executive/executive.hpp"
#include "hal/clock.hpp"
#include "hal/memory.hpp"
#include "rig.hpp"

#include <CppUTest/TestHarness.h>

using firmware::executive::ExitInputs;
using firmware::executive::ExitPolicy;
using firmware::executive::ExitReason;
using firmware::executive::ExitWatch;
using firmware::cycle::State;

namespace {

// The bus phases over fwtest::Rig's world: drives answer each SYNC 300 us later, the sensor
// publishes at ~30 Hz. failed_joint/fail_after: a bring-up that fails after that many cycles.
class MemoryPort final : public firmware::executive::CyclePort {
 public:
  MemoryPort(fwtest::Rig& rig, hal::ManualClock& clock) : rig_{rig}, clock_{clock} {}
  void start(std::uint64_t now_us) noexcept override { started_us = now_us; }
  void drain(std::uint64_t /*now_us*/) noexcept override {}
  bool send_sync(std::uint64_t now_us) noexcept override {
    ++syncs;
    clock_.advance(sync_delay_us);  // a cycle whose SYNC goes out late (the cycle's own lateness)
    rig_.now = now_us + 300;
    rig_.world();
    return rig_.drives_answer;
  }
  bool collect(std::uint64_t deadline_us) noexcept override {
    clock_.advance(300);  // the last TPDO
    last_deadline_us = deadline_us;
    return true;
  }
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept override { return clock_.now_us(); }
  void send_commands(std::uint64_t /*now_us*/) noexcept override { clock_.advance(100); }
  [[nodiscard]] firmware::cycle::BusHealth health() const noexcept override { return {}; }
  [[nodiscard]] int failed_bring_up() const noexcept override {
    return fail_after >= 0 && syncs >= fail_after ? failed_joint : -1;
  }
  void leave(std::uint64_t /*now_us*/) noexcept override { left = true; }
  void print_start_failure(std::FILE* /*out*/) const override { ++start_failures_printed; }
  void print_counters(std::FILE* /*out*/) const override {}
  void print_start_report(std::FILE* /*out*/) const override { ++start_reports_printed; }

  std::uint64_t started_us = 0;
  std::uint64_t last_deadline_us = 0;
  int syncs = 0;
  int fail_after = -1;
  int failed_joint = 0;
  std::uint64_t sync_delay_us = 0;
  bool left = false;
  mutable int start_failures_printed = 0;
  mutable int start_reports_printed = 0;

 private:
  fwtest::Rig& rig_;
  hal::ManualClock& clock_;
};

struct Loop {
  fwtest::Rig rig;
  hal::ManualClock clock{1000000};
  MemoryPort port{rig, clock};
  std::unique_ptr<firmware::cycle::TelemetryRing> ring = std::make_unique<firmware::cycle::TelemetryRing>();
  std::unique_ptr<firmware::executive::Timing> timing = std::make_unique<firmware::executive::Timing>();
  firmware::executive::OperatorCommands commands;
  firmware::executive::NullServiceLink service;  // not under systemd
  firmware::executive::WatchdogSchedule watchdog{0};
  firmware::executive::ExecutiveTiming t;

  firmware::cycle::ControlCycle& cc() { return rig.cc != nullptr ? *rig.cc : rig.make(); }
  std::FILE* log = stderr;
  ExitReason run(const ExitPolicy& p) {
    firmware::executive::Executive exec(clock, port, cc(), *ring, *timing, commands, service, watchdog);
    exec.set_log(log);
    return exec.run(p, t);
  }
};

}  // namespace

TEST_GROUP(ExitPolicy){};

TEST(ExitPolicy, GivenEachRuleThenItEndsTheLoopOnlyWhenItsConditionHolds) {
  ExitInputs in;
  in.now_us = 10000000;
  in.started_us = 1000000;
  in.state = State::kRunning;
  {
    ExitWatch w{ExitPolicy{}};  // no rule set: only a refused start and the operator end it
    CHECK(w.check(in) == ExitReason::kNone);
    in.state = State::kStopped;
    CHECK(w.check(in) == ExitReason::kNone);  // a stop waits for the operator
    in.quit = true;
    CHECK(w.check(in) == ExitReason::kOperatorQuit);
    in.state = State::kStartFailed;
    CHECK(w.check(in) == ExitReason::kStartFailed);  // before everything else
    in.quit = false;
  }
  in.state = State::kRunning;
  ExitPolicy p;
  p.duration_s = 2.0;
  in.control_time_s = 1.999;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kNone);
  in.control_time_s = 2.0;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kDuration);
  in.control_time_s = 0.0;
  p.startup_limit_s = 8.0;  // 9 s since the start
  CHECK(ExitWatch{p}.check(in) == ExitReason::kNone);  // running: the start-up limit is not about it
  in.state = State::kStartup;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kStartupLimit);
  p.startup_limit_s = 9.5;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kNone);
  in.state = State::kRunning;
  // Arrival: settle_s after the cycle that first saw it, on the policy's own memory.
  p.on_arrival = true;
  p.settle_s = 0.5;
  ExitWatch arrival{p};
  in.arrived = true;
  CHECK(arrival.check(in) == ExitReason::kNone);
  in.now_us += 499999;
  CHECK(arrival.check(in) == ExitReason::kNone);
  in.now_us += 1;
  CHECK(arrival.check(in) == ExitReason::kArrived);
  in.arrived = false;
  // A latched stop ends an unattended run fault_stop_linger_s after the fault.
  p.on_arrival = false;
  p.fault_stop_linger_s = 0.5;
  in.state = State::kStopped;
  in.fault_us = in.now_us - 500000;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kNone);
  in.fault_us -= 1;
  CHECK(ExitWatch{p}.check(in) == ExitReason::kFaultStop);
  in.state = State::kStopping;  // not latched yet
  CHECK(ExitWatch{p}.check(in) == ExitReason::kNone);
}

TEST(ExitPolicy, ExitStatusFollowsHowTheLoopEndedAndTheStateLeft) {
  CHECK_EQUAL(1, firmware::executive::exit_status(ExitReason::kStartFailed, State::kStartFailed));
  CHECK_EQUAL(3, firmware::executive::exit_status(ExitReason::kFaultStop, State::kStopped));
  CHECK_EQUAL(3, firmware::executive::exit_status(ExitReason::kOperatorQuit, State::kStopping));
  CHECK_EQUAL(0, firmware::executive::exit_status(ExitReason::kOperatorQuit, State::kRunning));
  CHECK_EQUAL(0, firmware::executive::exit_status(ExitReason::kArrived, State::kRunning));
  STRCMP_EQUAL("arrived and settled", firmware::executive::to_string(ExitReason::kArrived));
}

TEST_GROUP(Executive){};

// The loop sleeps to absolute deadlines: on a clock that only moves by sleeping and by the port's
// latencies, every running period is exactly the configured one and the run lasts its duration.
TEST(Executive, GivenADurationThenItRunsThatMuchControlTimeOnAbsoluteDeadlines) {
  Loop l;
  ExitPolicy p;
  p.duration_s = 0.2;
  const ExitReason why = l.run(p);
  CHECK(why == ExitReason::kDuration);
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(l.cc().state()));
  CHECK_EQUAL(0, firmware::executive::exit_status(why, l.cc().state()));
  // The first cycle whose control time reaches 0.2 s (50 periods of 4 ms, in floating point).
  CHECK(l.cc().control_time_s() >= 0.2);
  CHECK(l.cc().control_time_s() <= 0.2 + 0.004 + 1e-9);
  const firmware::executive::Timing& t = *l.timing;
  // Timed: every cycle that ended running, the one that found the drives ready included.
  CHECK_EQUAL(l.cc().counters().running_cycles + 1, t.step.count());
  CHECK_EQUAL(t.step.count() - 1, t.period.count());
  CHECK_EQUAL(4000, t.period.min());
  CHECK_EQUAL(4000, t.period.max());
  CHECK_EQUAL(0, t.wake_late.max());          // woken at the deadline itself
  CHECK_EQUAL(300, t.feedback.max());         // SYNC to the last TPDO, as the port took
  CHECK_EQUAL(400, t.sync_to_command.max());  // ... and to the RPDOs
  CHECK_EQUAL(0U, t.feedback_incomplete);
  // The in-cycle deadline: the cycle's own deadline plus collect_us.
  CHECK_EQUAL(l.t.collect_us, l.port.last_deadline_us - (l.port.started_us + l.t.period_us * static_cast<std::uint64_t>(l.port.syncs)));
  CHECK(l.port.left);  // drives left in quick stop
  CHECK_EQUAL(0, l.port.start_failures_printed);
}

// No drive on the bus (the master's bring-up fails: no boot-up), stdin at its end: the start is
// refused at the failure, exit status 1, never an operator stop that waits forever.
TEST(Executive, GivenNoDrivesThenTheStartIsRefusedWhenTheBringUpFailsNotStoppedForever) {
  Loop l;
  l.rig.drives_answer = false;
  for (auto& j : l.rig.bus.feedback.joints) {
    j.state = hal::DriveState::kUnknown;
    j.fresh = false;
  }
  l.port.fail_after = 500;  // 2 s at 250 Hz: four boot-up waits of 0.5 s
  l.port.failed_joint = 0;
  ExitPolicy p;  // as ivpf-fw without --duration: nothing but the start's refusal ends it,
  p.fault_stop_linger_s = 10.0;  // but for this bound, which makes a regression fail, not hang
  const ExitReason why = l.run(p);
  CHECK(why == ExitReason::kStartFailed);
  CHECK_EQUAL(1, firmware::executive::exit_status(why, l.cc().state()));
  CHECK_EQUAL(static_cast<int>(State::kStartFailed), static_cast<int>(l.cc().state()));
  CHECK_EQUAL(static_cast<int>(firmware::cycle::FaultCause::kBringUpFailed), static_cast<int>(l.cc().cause()));
  STRCMP_EQUAL("drive bring-up failed", firmware::cycle::to_string(l.cc().cause()));
  CHECK_EQUAL(0, l.cc().last_fault().joint);
  CHECK_EQUAL(500, l.port.syncs);  // in the cycle of the failure, not at the start-up timeout (5 s)
  CHECK_EQUAL(1, l.port.start_failures_printed);
  CHECK(l.port.left);
  CHECK_EQUAL(0, l.timing->step.count());  // no running cycle
}

// A SYNC sent late (3 ms after the deadline of a 4 ms cycle): the drives still get the whole
// collect window after it, so the cycle's own lateness is not counted as their missing feedback.
TEST(Executive, GivenALateSyncThenTheCollectWindowRunsFromTheSyncSent) {
  Loop l;
  l.port.sync_delay_us = 3000;
  ExitPolicy p;
  p.duration_s = 0.02;
  l.run(p);
  const std::uint64_t due = l.port.started_us + l.t.period_us * static_cast<std::uint64_t>(l.port.syncs);
  CHECK_EQUAL(due + 3000 + l.t.collect_us, l.port.last_deadline_us);
}

// The start line counts the tracks the cycle holds (the sensor's one obstacle, received during
// start-up), and the port's start report comes once, with it.
TEST(Executive, GivenOneObstacleThenTheRunningLineCountsOneTrack) {
  Loop l;
  l.log = std::tmpfile();
  CHECK(l.log != nullptr);
  ExitPolicy p;
  p.duration_s = 0.02;
  CHECK(l.run(p) == ExitReason::kDuration);
  std::rewind(l.log);
  char text[4096] = {};
  const std::size_t n = std::fread(text, 1, sizeof text - 1, l.log);
  std::fclose(l.log);
  text[n] = '\0';
  STRCMP_CONTAINS("ivpf-fw: running: six drives in Operation enabled, feedback inside the limits, 1 obstacle tracks", text);
  CHECK_EQUAL(1, l.port.start_reports_printed);
}

TEST(Executive, GivenTheOperatorsQuitThenTheLoopEndsAfterOneCycleWithExit0) {
  Loop l;
  l.commands.quit = 1;
  const ExitReason why = l.run(ExitPolicy{});
  CHECK(why == ExitReason::kOperatorQuit);
  CHECK_EQUAL(1, l.port.syncs);
  CHECK_EQUAL(0, firmware::executive::exit_status(why, l.cc().state()));
}

// An operator stop in an unattended run (fault_stop_linger_s): latched after the quick-stop
// delay, the run ends half a second of the clock after it, with exit status 3.
TEST(Executive, GivenAStopInAnUnattendedRunThenItEndsLingerSecondsLaterWithExit3) {
  Loop l;
  l.commands.stop = 1;
  ExitPolicy p;
  p.fault_stop_linger_s = 0.5;
  const ExitReason why = l.run(p);
  CHECK(why == ExitReason::kFaultStop);
  CHECK_EQUAL(static_cast<int>(firmware::cycle::FaultCause::kOperatorStop), static_cast<int>(l.cc().cause()));
  CHECK_EQUAL(3, firmware::executive::exit_status(why, l.cc().state()));
  const std::uint64_t fault_us = l.cc().last_fault().t_us;
  const std::uint64_t end_us = l.port.started_us + l.t.period_us * static_cast<std::uint64_t>(l.port.syncs);
  CHECK(end_us - fault_us > 500000);
  CHECK(end_us - fault_us <= 500000 + l.t.period_us);  // the first cycle after the half second
}

TEST(Executive, GivenArrivalWithSettleThenItLeavesSettleSecondsAfterTheArrival) {
  Loop l;
  l.rig.cfg.tolerance = 10.0;  // arrived from the first running cycle
  ExitPolicy p;
  p.on_arrival = true;
  p.settle_s = 0.1;
  const ExitReason why = l.run(p);
  CHECK(why == ExitReason::kArrived);
  CHECK_TRUE(l.cc().arrived());
  // Seen in the first field step (the cycle after the one that found the drives ready).
  DOUBLES_EQUAL(0.004, l.cc().arrival_time_s(), 1e-9);
  // Left at the first cycle settle_s after that one: 25 cycles of settling.
  // (in floating point: 0.1 s of microseconds may read a hair short, one more cycle then).
  CHECK(l.cc().control_time_s() >= 0.104 - 1e-9);
  CHECK(l.cc().control_time_s() <= 0.108 + 1e-9);
}

// The loop itself allocates nothing: start-up made everything.
TEST(Executive, TheLoopAllocatesNothing) {
  Loop l;
  l.cc();
  ExitPolicy p;
  p.duration_s = 1.0;
  ivpf::test::AllocScope scope;
  const ExitReason why = l.run(p);
  const ivpf::test::AllocStats st = scope.stats();
  CHECK(why == ExitReason::kDuration);
  if (ivpf::test::alloc_counting_available()) CHECK_EQUAL(0U, st.allocations);
}
