// The firmware's ControlCycle over the CAN master and six emulated drives on an in-memory bus: each
// bus fault, injected while running, ends in a controlled stop with its cause within a stated number
// of 4 ms cycles. The figures printed here are the ones quoted in docs/can.md.
#include <cstdio>
#include <deque>
#include <memory>

#include "can/master/master.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "kinematics/model.hpp"
#include "sim/standins/drive_emulator.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
using firmware::cycle::FaultCause;
using firmware::cycle::State;

namespace {

struct Queue final : can::co::FrameSink {
  std::deque<Frame> q;
  bool send(const Frame& f) noexcept override {
    q.push_back(f);
    return true;
  }
};

struct Loop {
  firmware::cycle::Config cfg;
  ivpf::Model model;
  can::master::BusMaster master;
  sim::standins::DriveBank bank;
  Queue to_bank, to_master;
  std::unique_ptr<firmware::cycle::ControlCycle> cc;
  std::uint64_t t = 1000000;
  bool drop_to_master = false;

  Loop() {
    cfg.has_target = true;
    cfg.target.position = ivpf::Vec3(0.45, 0.0, 0.4);
    cfg.watchdog.require_sensor = false;
    CHECK_TRUE(ivpf::make_model(kinematics::j2n6s200(kinematics::HandModel::kFine), cfg.params, model).ok());
    cc = std::make_unique<firmware::cycle::ControlCycle>(cfg, model, master, master);
    bank.power_on(t, to_master);
    to_master.q.clear();
    master.start(t);
    cc->start(t);
  }
  void deliver() {
    while (!to_bank.q.empty()) {
      const Frame f = to_bank.q.front();
      to_bank.q.pop_front();
      bank.on_frame(f, t, to_master);
    }
    bank.process(t, to_master);
    while (!to_master.q.empty()) {
      const Frame f = to_master.q.front();
      to_master.q.pop_front();
      if (!drop_to_master) master.on_frame(f, t);
    }
  }
  void cycle() {
    master.cycle(t, to_bank);
    deliver();
    const can::master::BusStatus& s = master.bus_status();
    cc->cycle(t, firmware::cycle::BusHealth{s.bus_off, s.error_passive});
    t += 4000;
  }
  int run_until(State want, int max) {
    for (int i = 1; i <= max; ++i) {
      cycle();
      if (cc->state() == want) return i;
    }
    return -1;
  }
  void running() { CHECK_EQUAL_TEXT(true, run_until(State::kRunning, 200) > 0, "firmware never ran"); }
};

// Cycles from the injection to the controlled stop (kStopping), with its cause.
struct Outcome {
  int to_stopping;
  int to_stopped;
  FaultCause cause;
  int joint;
};
template <typename Inject>
Outcome fault_run(const char* name, Inject inject) {
  Loop loop;
  loop.running();
  for (int i = 0; i < 25; ++i) loop.cycle();  // moving
  inject(loop);
  Outcome o{loop.run_until(State::kStopping, 400), 0, loop.cc->cause(), loop.cc->last_fault().joint};
  o.to_stopped = loop.run_until(State::kStopped, 50);
  std::printf("\n  %-22s -> %-18s joint %d after %d cycles, stopped %d cycles later", name, firmware::cycle::to_string(o.cause),
              o.joint + 1, o.to_stopping, o.to_stopped);
  CHECK_EQUAL(2, o.to_stopped);  // docs/can.md: quick stop, then 2 more cycles to kStopped in every case
  return o;
}

}  // namespace

TEST_GROUP(FirmwareOverCan){};

TEST(FirmwareOverCan, GivenSixEmulatedDrivesThenTheFirmwareStartsThroughTheFullBringUp) {
  Loop loop;
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  start-up: running after %d cycles", n);
  // docs/can.md: 1 reset, 41 SDO transfers, NMT start, 3 controlwords, the TPDO that reports the state
  CHECK_EQUAL(47, n);
  CHECK_EQUAL(1U, loop.master.drive(0).counters().bring_ups);
}

TEST(FirmwareOverCan, GivenDriveFaultThenStopWithEmcy) {
  const Outcome o = fault_run("drive fault (EMCY)", [](Loop& l) { l.bank.inject(3, can::device::DriveFault::kFault, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveFault);  // the TPDO with Fault and the EMCY arrive in one cycle
  CHECK_EQUAL(2, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveDropsToPreOperationalThenStopWithLostDrive) {
  const Outcome o = fault_run("NMT pre-operational", [](Loop& l) { l.bank.inject(2, can::device::DriveFault::kPreOperational, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDrivePreOperational);
  CHECK_EQUAL(1, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveDropsToStoppedThenStopWithLostDrive) {
  const Outcome o = fault_run("NMT stopped", [](Loop& l) { l.bank.inject(6, can::device::DriveFault::kStopped, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveNmtStopped);
  CHECK_EQUAL(5, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveInLocalModeThenStopWithLostDrive) {
  const Outcome o = fault_run("statusword bit 9 clear", [](Loop& l) { l.bank.inject(1, can::device::DriveFault::kLocal, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveNotRemote);
  CHECK_EQUAL(0, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenSilentDriveThenStopWithMissingFeedback) {
  const Outcome o = fault_run("silent drive", [](Loop& l) { l.bank.inject(4, can::device::DriveFault::kSilent, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kFeedbackMissing);
  CHECK_EQUAL(3, o.joint);
  CHECK_EQUAL(3, o.to_stopping);  // feedback_missing_cycles
}

TEST(FirmwareOverCan, GivenCorruptPdoThenStopWithMissingFeedback) {
  const Outcome o = fault_run("corrupt TPDO1", [](Loop& l) { l.bank.inject(5, can::device::DriveFault::kCorruptPdo, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kFeedbackMissing);
  CHECK_EQUAL(4, o.joint);
  CHECK_EQUAL(3, o.to_stopping);
}

TEST(FirmwareOverCan, GivenBusOffThenStopWithBusOff) {
  const Outcome o = fault_run("bus-off", [](Loop& l) { l.master.on_bus_event(can::master::BusEvent::kBusOff, l.t); });
  CHECK_TRUE(o.cause == FaultCause::kBusOff);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenErrorPassiveThenStopAndErrorActiveClearsTheBusState) {
  Loop loop;
  loop.running();
  loop.master.on_bus_event(can::master::BusEvent::kErrorPassive, loop.t);
  CHECK_EQUAL(1, loop.run_until(State::kStopping, 10));
  CHECK_TRUE(loop.cc->cause() == FaultCause::kErrorPassive);
  loop.master.on_bus_event(can::master::BusEvent::kErrorActive, loop.t);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  error passive -> active: running again %d cycles after the recovery", n);
  CHECK_EQUAL(1, n);
}

TEST(FirmwareOverCan, GivenSecondMasterSyncThenStopWithLostDrives) {
  const Outcome o = fault_run("second master (SYNC)", [](Loop& l) { l.to_master.q.push_back(can::co::encode_sync()); });
  CHECK_TRUE(o.cause == FaultCause::kSecondMaster);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenPreOperationalDriveWhenRecoveredThenFullReBringUpAndRunningAgain) {
  Loop loop;
  loop.running();
  loop.bank.inject(2, can::device::DriveFault::kPreOperational, loop.t, loop.to_master);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  pre-operational drive recovered: running again after %d cycles (re-bring-up)", n);
  CHECK_EQUAL(43, n);  // docs/can.md
  CHECK_EQUAL(2U, loop.master.drive(1).counters().bring_ups);
}

TEST(FirmwareOverCan, GivenBusOffRestartThenEveryDriveIsBroughtUpAgainAndRecoveryRuns) {
  Loop loop;
  loop.running();
  loop.master.on_bus_event(can::master::BusEvent::kBusOff, loop.t);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  loop.master.on_bus_event(can::master::BusEvent::kRestarted, loop.t);
  for (int j = 0; j < 6; ++j) CHECK_EQUAL(2U, loop.master.drive(j).counters().bring_ups);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  bus-off restart: running again after %d cycles (six drives brought up again)", n);
  CHECK_EQUAL(47, n);  // docs/can.md
}
